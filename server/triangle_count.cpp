#include "triangle_count.h"

#include <nlohmann/json.hpp>

namespace unfold::server {
namespace {

std::uint32_t read_u32_le(std::string_view bytes, std::size_t offset) {
  std::uint32_t value = 0;
  for (int i = 3; i >= 0; --i) value = (value << 8) | static_cast<unsigned char>(bytes[offset + i]);
  return value;
}

//! The JSON chunk of a GLB (the first chunk, type "JSON"), or nullopt.
std::optional<std::string_view> glb_json_chunk(std::string_view body) {
  if (body.size() < 20) return std::nullopt;
  const std::uint32_t length = read_u32_le(body, 12);
  if (read_u32_le(body, 16) != 0x4E4F534Au || length > body.size() - 20) return std::nullopt;
  return body.substr(20, length);
}

std::uint64_t accessor_count(const nlohmann::json& gltf, const nlohmann::json& index) {
  if (!index.is_number_unsigned()) return 0;
  const auto& accessors = gltf.value("accessors", nlohmann::json::array());
  const auto i = index.get<std::uint64_t>();
  if (!accessors.is_array() || i >= accessors.size() || !accessors[i].is_object()) return 0;
  const auto& count = accessors[i].value("count", nlohmann::json(0));
  return count.is_number_unsigned() ? count.get<std::uint64_t>() : 0;
}

std::uint64_t primitive_triangles(const nlohmann::json& gltf, const nlohmann::json& primitive) {
  if (!primitive.is_object()) return 0;
  const auto mode_value = primitive.value("mode", nlohmann::json(4));
  const int mode = mode_value.is_number_integer() ? mode_value.get<int>() : 4;
  std::uint64_t count = 0;
  if (primitive.contains("indices")) {
    count = accessor_count(gltf, primitive["indices"]);
  } else if (const auto attributes = primitive.value("attributes", nlohmann::json::object());
             attributes.is_object() && attributes.contains("POSITION")) {
    count = accessor_count(gltf, attributes["POSITION"]);
  }
  if (mode == 4) return count / 3;
  if (mode == 5 || mode == 6) return count >= 3 ? count - 2 : 0;
  return 0;
}

}  // namespace

std::optional<std::uint64_t> declared_triangles(std::string_view body) {
  std::string_view text = body;
  if (body.starts_with("glTF")) {
    auto chunk = glb_json_chunk(body);
    if (!chunk) return std::nullopt;
    text = *chunk;
  } else if (body.starts_with("DRACO")) {
    return std::nullopt;
  }
  const auto gltf = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!gltf.is_object()) return std::nullopt;
  const auto& meshes = gltf.value("meshes", nlohmann::json::array());
  if (!meshes.is_array()) return std::nullopt;
  std::uint64_t total = 0;
  for (const auto& mesh : meshes) {
    if (!mesh.is_object()) continue;
    const auto& primitives = mesh.value("primitives", nlohmann::json::array());
    if (!primitives.is_array()) continue;
    for (const auto& primitive : primitives) total += primitive_triangles(gltf, primitive);
  }
  return total;
}

}  // namespace unfold::server
