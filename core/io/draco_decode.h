#pragma once
//! Draco bitstreams (raw .drc files and KHR_draco_mesh_compression bufferViews) decoded into glTF-shaped
//! data.

#include <draco/mesh/mesh.h>

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "common/result.h"
#include "io/document.h"

namespace unfold {

//! Decodes a Draco triangle mesh. Point clouds are unprocessable; anything undecodable is malformed_input.
Result<std::unique_ptr<draco::Mesh>> decode_draco_mesh(std::span<const std::uint8_t> bytes);

//! The values of one Draco attribute, one element per point, converted to `component_type` x `components`
//! (as the glTF accessor that describes it declares) with the given normalized flag.
Result<AttributeData> draco_attribute(const draco::Mesh& mesh, const draco::PointAttribute& attribute,
                                      int component_type, const std::string& type, bool normalized);

//! The mesh's faces as point indices, 3 per face.
std::vector<std::uint32_t> draco_corners(const draco::Mesh& mesh);

//! The attributes of a raw .drc mesh under glTF names (POSITION, NORMAL, TEXCOORD_n, COLOR_n), sorted by
//! name. Draco GENERIC attributes are not kept.
Result<std::vector<NamedAttribute>> draco_gltf_attributes(const draco::Mesh& mesh);

}  // namespace unfold
