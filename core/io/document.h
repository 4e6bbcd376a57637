#pragma once
//! The private side of scene.h: what read_scene keeps so that write_scene can reproduce the input verbatim
//! (the original glTF JSON, its buffers) and re-emit every attribute of each triangle primitive.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "io/scene.h"

namespace unfold {

//! glTF componentType codes.
enum GltfComponent : int {
  kByte = 5120,
  kUnsignedByte = 5121,
  kShort = 5122,
  kUnsignedShort = 5123,
  kUnsignedInt = 5125,
  kFloat = 5126,
};

//! One accessor's values, densified (bufferView stride and sparse substitution applied), tightly packed.
struct AttributeData {
  int component_type = kFloat;      //!< glTF componentType, kept so re-written values are bit-identical
  std::string type = "SCALAR";      //!< glTF accessor type ("SCALAR", "VEC2", ..., "MAT4")
  int components = 1;               //!< number of components of `type`
  bool normalized = false;          //!< glTF accessor.normalized
  std::uint32_t count = 0;          //!< number of elements
  std::vector<std::uint8_t> bytes;  //!< count * element_size() bytes

  std::size_t component_size() const;
  std::size_t element_size() const { return component_size() * static_cast<std::size_t>(components); }
  //! Component `c` of element `i` as a number (normalized integers mapped to [-1, 1] / [0, 1]).
  double value(std::size_t i, int c) const;
  //! The raw component (no normalization), as glTF accessor min/max want it.
  double raw(std::size_t i, int c) const;
};

struct NamedAttribute {
  std::string name;  //!< glTF semantic, e.g. "NORMAL", "TEXCOORD_1", "_CUSTOM"
  AttributeData data;
};

//! Everything a triangle primitive needs to be re-written: each attribute (and morph-target attribute).
struct PrimitiveData {
  std::vector<NamedAttribute> attributes;            //!< sorted by name; POSITION included
  std::vector<std::vector<NamedAttribute>> targets;  //!< per morph target, sorted by name
  bool draco = false;                                //!< decoded from KHR_draco_mesh_compression
};

struct Document {
  InputFormat format = InputFormat::glb;
  //! The original glTF JSON (for .drc: a synthesized minimal document with one primitive).
  nlohmann::json json;
  std::vector<std::vector<std::uint8_t>> buffers;  //!< bytes of each glTF buffer, in buffer order
  //! Per image: its bytes when it was an external URI resolved at read time (embedded by the writer).
  std::vector<std::optional<std::vector<std::uint8_t>>> external_images;
  std::vector<PrimitiveData> primitives;  //!< parallel to Scene::primitives
};

//! Size in bytes of a glTF componentType, 0 when unknown.
std::size_t component_size(int component_type);
//! Number of components of a glTF accessor type, 0 when unknown.
int type_components(const std::string& type);

}  // namespace unfold
