#include "io/draco_decode.h"

#include <draco/compression/decode.h>

#include <algorithm>
#include <cstring>
#include <exception>
#include <string>

namespace unfold {

Result<std::unique_ptr<draco::Mesh>> decode_draco_mesh(std::span<const std::uint8_t> bytes) {
  try {
    draco::DecoderBuffer buffer;
    buffer.Init(reinterpret_cast<const char*>(bytes.data()), bytes.size());
    auto type = draco::Decoder::GetEncodedGeometryType(&buffer);
    if (!type.ok())
      return fail(Errc::malformed_input, "not a Draco bitstream: " + type.status().error_msg_string());
    if (type.value() == draco::POINT_CLOUD)
      return fail(Errc::unprocessable, "the Draco file is a point cloud, not a triangle mesh");
    if (type.value() != draco::TRIANGULAR_MESH)
      return fail(Errc::malformed_input, "unknown Draco geometry type");
    draco::Decoder decoder;
    auto mesh = decoder.DecodeMeshFromBuffer(&buffer);
    if (!mesh.ok())
      return fail(Errc::malformed_input, "Draco decoding failed: " + mesh.status().error_msg_string());
    std::unique_ptr<draco::Mesh> out = std::move(mesh).value();
    if (!out) return fail(Errc::malformed_input, "Draco decoding produced no mesh");
    return out;
  } catch (const std::exception& e) {
    return fail(Errc::malformed_input, std::string("Draco decoding failed: ") + e.what());
  }
}

namespace {

template <class T>
bool convert_points(const draco::PointAttribute& attribute, AttributeData& data) {
  std::vector<T> element(static_cast<std::size_t>(data.components));
  for (std::uint32_t p = 0; p < data.count; ++p) {
    const draco::AttributeValueIndex avi = attribute.mapped_index(draco::PointIndex(p));
    if (avi.value() >= attribute.size()) return false;
    if (!attribute.ConvertValue<T>(avi, static_cast<std::int8_t>(data.components), element.data()))
      return false;
    std::memcpy(data.bytes.data() + std::size_t{p} * data.element_size(), element.data(),
                data.element_size());
  }
  return true;
}

}  // namespace

Result<AttributeData> draco_attribute(const draco::Mesh& mesh, const draco::PointAttribute& attribute,
                                      int component_type, const std::string& type, bool normalized) {
  AttributeData data;
  data.component_type = component_type;
  data.type = type;
  data.components = type_components(type);
  data.normalized = normalized;
  data.count = mesh.num_points();
  if (data.components == 0 || data.component_size() == 0)
    return fail(Errc::malformed_input, "invalid accessor type for a Draco attribute");
  // glTF has no boolean attributes, and converting Draco's bool values reads arbitrary bytes as `bool` (UB).
  if (attribute.data_type() == draco::DT_BOOL || attribute.data_type() == draco::DT_INVALID)
    return fail(Errc::malformed_input, "a Draco attribute has a data type glTF cannot hold (boolean or invalid)");
  data.bytes.assign(std::size_t{data.count} * data.element_size(), 0);
  bool ok = false;
  switch (component_type) {
    case kByte:
      ok = convert_points<std::int8_t>(attribute, data);
      break;
    case kUnsignedByte:
      ok = convert_points<std::uint8_t>(attribute, data);
      break;
    case kShort:
      ok = convert_points<std::int16_t>(attribute, data);
      break;
    case kUnsignedShort:
      ok = convert_points<std::uint16_t>(attribute, data);
      break;
    case kUnsignedInt:
      ok = convert_points<std::uint32_t>(attribute, data);
      break;
    default:
      ok = convert_points<float>(attribute, data);
      break;
  }
  if (!ok)
    return fail(Errc::malformed_input, "a Draco attribute could not be converted to its accessor type");
  return data;
}

std::vector<std::uint32_t> draco_corners(const draco::Mesh& mesh) {
  std::vector<std::uint32_t> corners;
  corners.reserve(std::size_t{mesh.num_faces()} * 3);
  for (draco::FaceIndex f(0); f < mesh.num_faces(); ++f) {
    const auto& face = mesh.face(f);
    for (int c = 0; c < 3; ++c) corners.push_back(face[c].value());
  }
  return corners;
}

Result<std::vector<NamedAttribute>> draco_gltf_attributes(const draco::Mesh& mesh) {
  std::vector<NamedAttribute> out;
  int texcoords = 0, colors = 0;
  bool have_position = false, have_normal = false;
  for (int i = 0; i < mesh.num_attributes(); ++i) {
    const draco::PointAttribute& attribute = *mesh.attribute(i);
    const int n = attribute.num_components();
    Result<AttributeData> data = fail(Errc::internal, "unset");
    std::string name;
    switch (attribute.attribute_type()) {
      case draco::GeometryAttribute::POSITION:
        if (have_position || n != 3) continue;
        have_position = true;
        name = "POSITION";
        data = draco_attribute(mesh, attribute, kFloat, "VEC3", false);
        break;
      case draco::GeometryAttribute::NORMAL:
        if (have_normal || n != 3) continue;
        have_normal = true;
        name = "NORMAL";
        data = draco_attribute(mesh, attribute, kFloat, "VEC3", false);
        break;
      case draco::GeometryAttribute::TEX_COORD:
        if (n != 2) continue;
        name = "TEXCOORD_" + std::to_string(texcoords++);
        data = draco_attribute(mesh, attribute, kFloat, "VEC2", false);
        break;
      case draco::GeometryAttribute::COLOR: {
        if (n != 3 && n != 4) continue;
        name = "COLOR_" + std::to_string(colors++);
        const auto dt = attribute.data_type();
        const int ct = dt == draco::DT_UINT8    ? kUnsignedByte
                       : dt == draco::DT_UINT16 ? kUnsignedShort
                                                : kFloat;
        data = draco_attribute(mesh, attribute, ct, n == 3 ? "VEC3" : "VEC4", ct != kFloat);
        break;
      }
      default:
        continue;
    }
    if (!data) return std::unexpected(data.error());
    out.push_back({std::move(name), std::move(*data)});
  }
  if (!have_position)
    return fail(Errc::unprocessable, "the Draco mesh has no 3-component POSITION attribute");
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  return out;
}

}  // namespace unfold
