// Writes disc-topology test meshes as GLB files (positions + indices only) into a folder, for the method
// sweep (scripts/method-sweep.sh): smooth patches (hemisphere, Gaussian bump, saddle, noisy terrain, cone and
// cylinder patches) and a disc with tall spikes on which a free-boundary conformal map folds over itself.
//   node scripts/disc-meshes.mjs OUT_DIR [--million]   (--million: only bump_1m.glb, a 1,002,528-triangle
//                                                         smooth disc for timing every method)
import { mkdirSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';

import { glb } from './glb.mjs';

// A deterministic value in [-1, 1) from an integer.
function hash(i) {
  let x = (i * 2654435761) >>> 0;
  x ^= x >>> 16; x = Math.imul(x, 0x45d9f3b) >>> 0; x ^= x >>> 16;
  return (x / 4294967296) * 2 - 1;
}

// An n x n grid over [-1, 1]^2 whose vertex (x, y) goes to f(x, y, i) = [X, Y, Z].
function grid(n, f) {
  const positions = [], indices = [];
  for (let j = 0; j <= n; ++j)
    for (let i = 0; i <= n; ++i) positions.push(...f(-1 + (2 * i) / n, -1 + (2 * j) / n, j * (n + 1) + i, i, j, n));
  for (let j = 0; j < n; ++j)
    for (let i = 0; i < n; ++i) {
      const a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
      if ((i + j) % 2) indices.push(a, b, d, a, d, c); else indices.push(a, b, c, b, d, c);
    }
  return [positions, indices];
}

function hemisphere(rings, segments) {
  const positions = [0, 0, 1], indices = [];
  for (let j = 1; j <= rings; ++j)
    for (let i = 0; i < segments; ++i) {
      const t = (0.5 * Math.PI * j) / rings, p = (2 * Math.PI * i) / segments;
      positions.push(Math.sin(t) * Math.cos(p), Math.sin(t) * Math.sin(p), Math.cos(t));
    }
  const id = (j, i) => 1 + (j - 1) * segments + (i % segments);
  for (let i = 0; i < segments; ++i) indices.push(0, id(1, i), id(1, i + 1));
  for (let j = 1; j < rings; ++j)
    for (let i = 0; i < segments; ++i) indices.push(id(j, i), id(j + 1, i), id(j + 1, i + 1), id(j, i), id(j + 1, i + 1), id(j, i + 1));
  return [positions, indices];
}

const border = (i, j, n) => i === 0 || j === 0 || i === n || j === n;
const meshes = {
  hemisphere: hemisphere(24, 64),
  gaussian_bump: grid(60, (x, y) => [x, y, 0.8 * Math.exp(-3 * (x * x + y * y))]),
  saddle: grid(50, (x, y) => [x, y, 0.4 * (x * x - y * y)]),
  noisy_terrain: grid(70, (x, y, k, i, j, n) => [x + (border(i, j, n) ? 0 : 0.004 * hash(3 * k)), y + (border(i, j, n) ? 0 : 0.004 * hash(3 * k + 1)),
    0.15 * Math.sin(3 * x) * Math.cos(2 * y) + 0.01 * hash(3 * k + 2)]),
  cone_patch: grid(40, (x, y) => { const a = 0.6 * Math.PI * (x + 1) / 2, r = 1 + (y + 1); return [r * Math.cos(a), r * Math.sin(a), 0.8 * r]; }),
  cylinder_patch: grid(40, (x, y) => { const a = 0.75 * Math.PI * (x + 1) / 2; return [Math.cos(a), Math.sin(a), y]; }),
  tall_spikes: grid(48, (x, y, k, i, j) => [x, y, (i % 6 === 3 && j % 6 === 3) ? 1.5 : 0]),
};
const out = process.argv[2];
if (!out) { console.error('usage: node scripts/disc-meshes.mjs OUT_DIR [--million]'); process.exit(2); }
mkdirSync(out, { recursive: true });
const chosen = process.argv.includes('--million')
  ? { bump_1m: grid(708, (x, y) => [x, y, 0.5 * Math.exp(-2 * (x * x + y * y)) + 0.05 * Math.sin(4 * x) * Math.cos(3 * y)]) }
  : meshes;
for (const [name, [p, i]] of Object.entries(chosen)) {
  writeFileSync(join(out, `${name}.glb`), glb('unfold disc-meshes.mjs', { POSITION: p }, i));
  console.log(`${name}.glb ${i.length / 3} triangles`);
}
