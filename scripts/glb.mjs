// A minimal GLB writer for the test-mesh scripts: float VEC3 vertex attributes and uint32 indices in one
// buffer, one mesh, one node. glb('generator', { POSITION: [...], NORMAL: [...] }, indices) -> Buffer.
export function glb(generator, attributes, indices) {
  const views = [], accessors = [], chunks = [], semantic = {};
  let offset = 0;
  const add = (array, target, accessor) => {
    const bytes = Buffer.from(array.buffer);
    views.push({ buffer: 0, byteOffset: offset, byteLength: bytes.length, target });
    accessors.push({ bufferView: views.length - 1, ...accessor });
    chunks.push(bytes);
    offset += bytes.length;
    return accessors.length - 1;
  };
  for (const [name, values] of Object.entries(attributes)) {
    const data = new Float32Array(values);
    const accessor = { componentType: 5126, count: data.length / 3, type: 'VEC3' };
    if (name === 'POSITION') {  // glTF requires the bounds of positions
      accessor.min = [Infinity, Infinity, Infinity], accessor.max = [-Infinity, -Infinity, -Infinity];
      data.forEach((v, i) => { accessor.min[i % 3] = Math.min(accessor.min[i % 3], v); accessor.max[i % 3] = Math.max(accessor.max[i % 3], v); });
    }
    semantic[name] = add(data, 34962, accessor);
  }
  const idx = new Uint32Array(indices);
  const index = add(idx, 34963, { componentType: 5125, count: idx.length, type: 'SCALAR' });
  const bin = Buffer.concat(chunks);
  const json = {
    asset: { version: '2.0', generator },
    scene: 0, scenes: [{ nodes: [0] }], nodes: [{ mesh: 0 }],
    meshes: [{ primitives: [{ attributes: semantic, indices: index, mode: 4 }] }],
    buffers: [{ byteLength: bin.length }], bufferViews: views, accessors,
  };
  let text = Buffer.from(JSON.stringify(json));
  text = Buffer.concat([text, Buffer.alloc((4 - (text.length % 4)) % 4, 0x20)]);
  const header = Buffer.alloc(12), jh = Buffer.alloc(8), bh = Buffer.alloc(8);
  header.writeUInt32LE(0x46546c67, 0); header.writeUInt32LE(2, 4);
  header.writeUInt32LE(12 + 8 + text.length + 8 + bin.length, 8);
  jh.writeUInt32LE(text.length, 0); jh.writeUInt32LE(0x4e4f534a, 4);
  bh.writeUInt32LE(bin.length, 0); bh.writeUInt32LE(0x004e4942, 4);
  return Buffer.concat([header, jh, text, bh, bin]);
}
