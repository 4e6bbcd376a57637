// Writes CAD-like closed test parts as GLB files (positions, split flat/auto-smooth normals, indices) into a
// folder, for comparing with xatlas on the kind of mesh the corpus lacks: flat faces meeting at hard edges,
// long thin cap triangles, bores and holes (genus 1 to 121).
//   node scripts/cad-meshes.mjs OUT_DIR
// Vertices are split where the faces around them turn by more than 30 degrees, as CAD exporters do.
import { mkdirSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';

import { glb } from './glb.mjs';

// A mesh under construction: points are shared by index, triangles counter-clockwise seen from outside.
class Builder {
  constructor() { this.points = []; this.triangles = []; }
  point(x, y, z) { this.points.push([x, y, z]); return this.points.length - 1; }
  tri(a, b, c) { this.triangles.push([a, b, c]); }
  quad(a, b, c, d) { this.tri(a, b, c); this.tri(a, c, d); }  // a b c d counter-clockwise
}

const sub = (p, q) => [p[0] - q[0], p[1] - q[1], p[2] - q[2]];
const cross = (u, v) => [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
const unit = (v) => { const n = Math.hypot(...v) || 1; return v.map((x) => x / n); };

// Per corner, the area-weighted normal of the faces around its point that turn from this face by at most
// `angle`; corners of one point with equal normals share a vertex.
function finish(b, angle = 30) {
  const cos = Math.cos((angle * Math.PI) / 180);
  const faceN = b.triangles.map(([a, c, d]) => cross(sub(b.points[c], b.points[a]), sub(b.points[d], b.points[a])));
  const around = b.points.map(() => []);
  b.triangles.forEach((t, f) => t.forEach((p) => around[p].push(f)));
  const positions = [], normals = [], indices = [], seen = new Map();
  b.triangles.forEach((t, f) => {
    const nf = unit(faceN[f]);
    for (const p of t) {
      let n = [0, 0, 0];
      for (const g of around[p]) {
        const ng = unit(faceN[g]);
        if (nf[0] * ng[0] + nf[1] * ng[1] + nf[2] * ng[2] >= cos) n = n.map((x, k) => x + faceN[g][k]);
      }
      n = unit(n);
      const key = `${p}:${n.map((x) => x.toFixed(5)).join(',')}`;
      if (!seen.has(key)) {
        seen.set(key, positions.length / 3);
        positions.push(...b.points[p]);
        normals.push(...n);
      }
      indices.push(seen.get(key));
    }
  });
  return glb('unfold cad-meshes.mjs', { POSITION: positions, NORMAL: normals }, indices);
}

// A closed profile (r, z) around the z axis, counter-clockwise in the (r, z) plane, swept by `segments`; rows
// of points with r = 0 become one pole point. `split`: each profile edge cut into this many rows.
function revolve(profile, segments, split = 1) {
  const b = new Builder();
  const rows = [];
  for (let k = 0; k < profile.length - 1; ++k)
    for (let s = 0; s < split; ++s) {
      const t = s / split, [r0, z0] = profile[k], [r1, z1] = profile[k + 1];
      rows.push([r0 + t * (r1 - r0), z0 + t * (z1 - z0)]);
    }
  rows.push(profile[profile.length - 1]);
  const closed = profile[0][0] > 0;  // a loop off the axis: a ring (genus 1)
  if (closed) rows.pop();
  const ids = rows.map(([r, z]) => r === 0 ? [b.point(0, 0, z)]
    : Array.from({ length: segments }, (_, i) => b.point(r * Math.cos((2 * Math.PI * i) / segments), r * Math.sin((2 * Math.PI * i) / segments), z)));
  const at = (row, i) => row.length === 1 ? row[0] : row[i % segments];
  const n = closed ? rows.length : rows.length - 1;
  for (let k = 0; k < n; ++k) {
    const lo = ids[k], hi = ids[(k + 1) % rows.length];
    for (let i = 0; i < segments; ++i) {
      const a = at(lo, i), c = at(lo, i + 1), d = at(hi, i + 1), e = at(hi, i);
      if (lo.length === 1) b.tri(a, d, e);
      else if (hi.length === 1) b.tri(a, c, d);
      else b.quad(a, c, d, e);
    }
  }
  return b;
}

// A plate of `nx` x `ny` unit cells (scaled by `cell`) where solid(i, j) holds, `thickness` thick: top,
// bottom and walls wherever a solid cell meets a hole or the outside.
function plate(nx, ny, cell, thickness, solid) {
  const b = new Builder();
  const key = (i, j, z) => `${i},${j},${z}`, ids = new Map();
  const p = (i, j, z) => {
    const k = key(i, j, z);
    if (!ids.has(k)) ids.set(k, b.point(i * cell, j * cell, z * thickness));
    return ids.get(k);
  };
  const filled = (i, j) => i >= 0 && j >= 0 && i < nx && j < ny && solid(i, j);
  for (let j = 0; j < ny; ++j)
    for (let i = 0; i < nx; ++i) {
      if (!filled(i, j)) continue;
      b.quad(p(i, j, 1), p(i + 1, j, 1), p(i + 1, j + 1, 1), p(i, j + 1, 1));
      b.quad(p(i, j, 0), p(i, j + 1, 0), p(i + 1, j + 1, 0), p(i + 1, j, 0));
      if (!filled(i, j - 1)) b.quad(p(i, j, 0), p(i + 1, j, 0), p(i + 1, j, 1), p(i, j, 1));
      if (!filled(i, j + 1)) b.quad(p(i + 1, j + 1, 0), p(i, j + 1, 0), p(i, j + 1, 1), p(i + 1, j + 1, 1));
      if (!filled(i - 1, j)) b.quad(p(i, j + 1, 0), p(i, j, 0), p(i, j, 1), p(i, j + 1, 1));
      if (!filled(i + 1, j)) b.quad(p(i + 1, j, 0), p(i + 1, j + 1, 0), p(i + 1, j + 1, 1), p(i + 1, j, 1));
    }
  return b;
}

// An extruded ring between two closed outlines around the origin (each counter-clockwise, star-shaped from
// it): caps zipped by angle, outer walls facing out, the bore facing in; `layers` rows up each wall.
function ring(outer, inner, height, layers = 1) {
  const b = new Builder();
  const level = (loop, l) => loop.map(([x, y]) => b.point(x, y, (height * l) / layers));
  const out = [], inn = [];
  for (let l = 0; l <= layers; ++l) out.push(level(outer, l)), inn.push(level(inner, l));
  const angle = ([x, y]) => { const a = Math.atan2(y, x); return a < 0 ? a + 2 * Math.PI : a; };
  const zip = (o, i, up) => {  // triangles between the loops o (outer) and i (inner) of one cap
    let a = 0, c = 0;
    const no = outer.length, ni = inner.length;
    while (a < no || c < ni) {
      const nextO = a < no ? angle(outer[(a + 1) % no]) + (a + 1 >= no ? 2 * Math.PI : 0) : Infinity;
      const nextI = c < ni ? angle(inner[(c + 1) % ni]) + (c + 1 >= ni ? 2 * Math.PI : 0) : Infinity;
      if (nextO <= nextI) {
        up ? b.tri(o[a % no], o[(a + 1) % no], i[c % ni]) : b.tri(o[a % no], i[c % ni], o[(a + 1) % no]);
        ++a;
      } else {
        up ? b.tri(i[c % ni], o[a % no], i[(c + 1) % ni]) : b.tri(i[c % ni], i[(c + 1) % ni], o[a % no]);
        ++c;
      }
    }
  };
  zip(out[layers], inn[layers], true);
  zip(out[0], inn[0], false);
  for (let l = 0; l < layers; ++l) {
    for (let k = 0; k < outer.length; ++k) {
      const k1 = (k + 1) % outer.length;
      b.quad(out[l][k], out[l][k1], out[l + 1][k1], out[l + 1][k]);
    }
    for (let k = 0; k < inner.length; ++k) {
      const k1 = (k + 1) % inner.length;
      b.quad(inn[l][k1], inn[l][k], inn[l + 1][k], inn[l + 1][k1]);
    }
  }
  return b;
}

// Outlines start on the +x axis so that the zipper's angles start at 0.
const circle = (r, n) => Array.from({ length: n }, (_, k) => [r * Math.cos((2 * Math.PI * k) / n), r * Math.sin((2 * Math.PI * k) / n)]);
function polygon(r, sides, per) {  // a regular polygon, each side cut into `per` pieces
  const out = [];
  for (let s = 0; s < sides; ++s) {
    const a0 = (2 * Math.PI * s) / sides, a1 = (2 * Math.PI * (s + 1)) / sides;
    for (let k = 0; k < per; ++k) {
      const t = k / per;
      out.push([r * ((1 - t) * Math.cos(a0) + t * Math.cos(a1)), r * ((1 - t) * Math.sin(a0) + t * Math.sin(a1))]);
    }
  }
  return out;
}
function gear(teeth, root, tip) {  // trapezoidal teeth: root, flank up, tip, flank down per tooth
  const out = [];
  for (let t = 0; t < teeth; ++t) {
    const a = (2 * Math.PI * t) / teeth, w = (2 * Math.PI) / teeth;
    for (const [f, r] of [[0, root], [0.2, root], [0.35, tip], [0.65, tip], [0.8, root]]) out.push([r * Math.cos(a + f * w), r * Math.sin(a + f * w)]);
  }
  return out;
}

const holes = (i, j) => i % 4 === 2 && j % 4 === 2;  // a 1-cell hole every 4 cells
const meshes = {
  hex_nut: () => ring(polygon(1, 6, 32), circle(0.55, 192), 0.8, 6),
  spur_gear: () => ring(gear(40, 0.9, 1), circle(0.3, 160), 0.25, 4),
  bolt: () => revolve([[0, 0], [0.6, 0], [0.6, 0.35], [0.32, 0.35], [0.3, 0.4], [0.3, 2.2], [0.24, 2.26], [0, 2.26]], 160, 6),
  pipe_flange: () => revolve([[0.5, 0], [1, 0], [1, 0.15], [0.62, 0.15], [0.62, 1.35], [1, 1.35], [1, 1.5], [0.5, 1.5], [0.5, 0]], 160, 4),
  bracket_plate: () => plate(64, 32, 0.05, 0.1, (i, j) => !(j >= 4 && j < 28 && i >= 28 && i < 36) && !((i === 6 || i === 57) && (j === 6 || j === 25))),
  perforated_plate: () => plate(45, 45, 0.05, 0.05, (i, j) => !holes(i, j)),  // genus 121
};
const out = process.argv[2];
if (!out) { console.error('usage: node scripts/cad-meshes.mjs OUT_DIR'); process.exit(2); }
mkdirSync(out, { recursive: true });
for (const [name, make] of Object.entries(meshes)) {
  const b = make();
  writeFileSync(join(out, `${name}.glb`), finish(b));
  console.log(`${name}.glb ${b.triangles.length} triangles`);
}
