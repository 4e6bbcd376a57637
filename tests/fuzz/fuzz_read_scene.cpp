//! libFuzzer target: read_scene on arbitrary bytes (GLB, glTF JSON or Draco, sniffed from the bytes).
//! Any outcome is fine except a crash, a sanitizer report or a hang; the vertex cap keeps memory bounded.

#include <cstddef>
#include <cstdint>
#include <span>

#include "io/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  unfold::ReadOptions options;
  options.max_vertices = 1'000'000;
  auto scene = unfold::read_scene(std::span<const std::uint8_t>(data, size), options);
  if (scene) {
    // Touch what the importer promised: every triangle indexes an existing position.
    for (const auto& p : scene->primitives)
      for (const auto& t : p.mesh_data.triangles)
        for (int c = 0; c < 3; ++c)
          if (static_cast<std::size_t>(t[c]) >= p.mesh_data.positions.size()) __builtin_trap();
  }
  return 0;
}
