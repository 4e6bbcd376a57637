#pragma once
//! glTF (.gltf JSON) and GLB input: the JSON is kept verbatim in the Document for the writer.

#include <cstdint>
#include <span>

#include "io/scene.h"

namespace unfold {

//! Reads a .gltf (format gltf) or .glb (format glb) file.
Result<Scene> read_gltf(std::span<const std::uint8_t> bytes, InputFormat format, const ReadOptions& options);

}  // namespace unfold
