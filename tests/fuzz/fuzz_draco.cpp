//! libFuzzer target: the Draco paths. The input (given a "DRACO" magic if it lacks one) is read both as a raw
//! .drc file and as the bufferView of a KHR_draco_mesh_compression primitive inside a synthesized GLB.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "io/scene.h"

namespace {

void put_u32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}

//! A GLB whose only primitive is Draco-compressed, its bitstream being `draco` (padded to 4 bytes).
std::vector<std::uint8_t> wrap_in_glb(std::span<const std::uint8_t> draco) {
  const std::string n = std::to_string(draco.size());
  std::string json =
      R"({"asset":{"version":"2.0"},"extensionsUsed":["KHR_draco_mesh_compression"],)"
      R"("extensionsRequired":["KHR_draco_mesh_compression"],"buffers":[{"byteLength":)" + n +
      R"(}],"bufferViews":[{"buffer":0,"byteLength":)" + n +
      R"(}],"accessors":[{"componentType":5126,"count":8,"type":"VEC3","min":[-1,-1,-1],"max":[1,1,1]},)"
      R"({"componentType":5125,"count":36,"type":"SCALAR"},{"componentType":5126,"count":8,"type":"VEC3"}],)"
      R"("meshes":[{"primitives":[{"attributes":{"POSITION":0,"NORMAL":2},"indices":1,"mode":4,"extensions":)"
      R"({"KHR_draco_mesh_compression":{"bufferView":0,"attributes":{"POSITION":0,"NORMAL":1}}}}]}],)"
      R"("nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}],"scene":0})";
  while (json.size() % 4) json += ' ';
  const std::size_t bin = (draco.size() + 3) / 4 * 4;
  std::vector<std::uint8_t> out;
  out.insert(out.end(), {'g', 'l', 'T', 'F'});
  put_u32(out, 2);
  put_u32(out, static_cast<std::uint32_t>(12 + 8 + json.size() + 8 + bin));
  put_u32(out, static_cast<std::uint32_t>(json.size()));
  put_u32(out, 0x4E4F534A);  // JSON
  out.insert(out.end(), json.begin(), json.end());
  put_u32(out, static_cast<std::uint32_t>(bin));
  put_u32(out, 0x004E4942);  // BIN
  out.insert(out.end(), draco.begin(), draco.end());
  out.resize(out.size() + (bin - draco.size()), 0);
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::uint8_t> draco(data, data + size);
  if (size < 5 || std::string_view(reinterpret_cast<const char*>(data), 5) != "DRACO")
    draco.insert(draco.begin(), {'D', 'R', 'A', 'C', 'O'});
  unfold::ReadOptions options;
  options.max_vertices = 1'000'000;
  (void)unfold::read_scene(draco, options);
  (void)unfold::read_scene(wrap_in_glb(draco), options);
  return 0;
}
