// encode_draco: a draco::Mesh built point for point from the re-indexed attributes, then Edgebreaker.
#include "io/draco_encode.h"

#include "io/draco_decode.h"

#include <draco/compression/config/compression_shared.h>
#include <draco/compression/expert_encode.h>
#include <draco/mesh/mesh.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <optional>

namespace unfold {
namespace {

draco::GeometryAttribute::Type draco_type(const std::string& name) {
  if (name == "POSITION") return draco::GeometryAttribute::POSITION;
  if (name == "NORMAL") return draco::GeometryAttribute::NORMAL;
  if (name.starts_with("TEXCOORD_")) return draco::GeometryAttribute::TEX_COORD;
  if (name.starts_with("COLOR_")) return draco::GeometryAttribute::COLOR;
  return draco::GeometryAttribute::GENERIC;
}

std::optional<draco::DataType> draco_data_type(int component_type) {
  switch (component_type) {
    case kByte: return draco::DT_INT8;
    case kUnsignedByte: return draco::DT_UINT8;
    case kShort: return draco::DT_INT16;
    case kUnsignedShort: return draco::DT_UINT16;
    case kUnsignedInt: return draco::DT_UINT32;
    case kFloat: return draco::DT_FLOAT32;
    default: return std::nullopt;
  }
}

// Draco quantizes a float attribute on a grid: per-component origin at the minimum, one step for all
// components, (2^bits - 1) steps across the largest extent. Values decoded from a Draco file lie on such a
// grid already; the fewest bits whose grid holds every value, or nullopt. Re-encoding with those bits puts
// the grid in the same place, so a Draco input is re-encoded without further loss.
std::optional<int> grid_bits(const AttributeData& data) {
  if (data.component_type != kFloat || data.count < 2) return std::nullopt;
  std::vector<double> low(data.components, INFINITY), high(data.components, -INFINITY);
  for (std::uint32_t i = 0; i < data.count; ++i)
    for (int c = 0; c < data.components; ++c) {
      low[c] = std::min(low[c], data.raw(i, c));
      high[c] = std::max(high[c], data.raw(i, c));
    }
  double range = 0;
  for (int c = 0; c < data.components; ++c) range = std::max(range, high[c] - low[c]);
  if (!(range > 0) || !std::isfinite(range)) return std::nullopt;
  for (int bits = 4; bits <= 20; ++bits) {
    const double steps = double((1u << bits) - 1) / range;
    bool on_grid = true;
    for (std::uint32_t i = 0; i < data.count && on_grid; ++i)
      for (int c = 0; c < data.components && on_grid; ++c) {
        const double q = (data.raw(i, c) - low[c]) * steps;
        on_grid = std::abs(q - std::round(q)) < 0.02;
      }
    if (on_grid) return bits;
  }
  return std::nullopt;
}

// The quantization bits of an attribute, or 0 to keep it lossless.
int quantization_bits(const NamedAttribute& attribute, const DracoOptions& options) {
  if (attribute.data.component_type != kFloat) return 0;
  switch (draco_type(attribute.name)) {
    case draco::GeometryAttribute::POSITION: return grid_bits(attribute.data).value_or(options.position_bits);
    case draco::GeometryAttribute::NORMAL: return options.normal_bits;
    case draco::GeometryAttribute::TEX_COORD: return grid_bits(attribute.data).value_or(options.uv_bits);
    case draco::GeometryAttribute::COLOR: return grid_bits(attribute.data).value_or(options.color_bits);
    default: return 0;
  }
}

Result<int> add_attribute(draco::Mesh& mesh, const NamedAttribute& attribute, std::uint32_t points) {
  const auto type = draco_data_type(attribute.data.component_type);
  if (!type) return fail(Errc::unsupported, "attribute " + attribute.name + " has a type Draco cannot hold");
  if (attribute.data.count != points)
    return fail(Errc::internal, "attribute " + attribute.name + " does not have one value per vertex");
  draco::GeometryAttribute geometry;
  geometry.Init(draco_type(attribute.name), nullptr, static_cast<std::uint8_t>(attribute.data.components), *type,
                attribute.data.normalized, static_cast<std::int64_t>(attribute.data.element_size()), 0);
  const int id = mesh.AddAttribute(geometry, true, points);
  if (id < 0) return fail(Errc::internal, "Draco refused attribute " + attribute.name);
  draco::PointAttribute* added = mesh.attribute(id);
  for (std::uint32_t p = 0; p < points; ++p)
    added->SetAttributeValue(draco::AttributeValueIndex(p),
                             attribute.data.bytes.data() + std::size_t{p} * attribute.data.element_size());
  return id;
}

}  // namespace

Result<DracoEncoded> encode_draco(const std::vector<NamedAttribute>& attributes,
                                  const std::vector<std::uint32_t>& indices, const DracoOptions& options) {
  if (attributes.empty() || indices.empty() || indices.size() % 3 != 0)
    return fail(Errc::internal, "nothing to Draco-encode");
  const std::uint32_t points = attributes.front().data.count;
  try {
    draco::Mesh mesh;
    mesh.set_num_points(points);
    mesh.SetNumFaces(indices.size() / 3);
    for (std::size_t f = 0; f < indices.size() / 3; ++f)
      mesh.SetFace(draco::FaceIndex(static_cast<std::uint32_t>(f)),
                   {draco::PointIndex(indices[3 * f]), draco::PointIndex(indices[3 * f + 1]),
                    draco::PointIndex(indices[3 * f + 2])});
    DracoEncoded out;
    std::vector<std::pair<int, int>> quantized;  // attribute id, bits
    for (const NamedAttribute& attribute : attributes) {
      auto id = add_attribute(mesh, attribute, points);
      if (!id) return std::unexpected(id.error());
      out.attribute_ids[attribute.name] = int(mesh.attribute(*id)->unique_id());
      if (const int bits = quantization_bits(attribute, options); bits > 0) quantized.emplace_back(*id, bits);
    }
    draco::ExpertEncoder encoder(mesh);
    for (const auto& [id, bits] : quantized) encoder.SetAttributeQuantization(id, bits);
    encoder.SetSpeedOptions(options.speed, options.speed);
    encoder.SetEncodingMethod(draco::MESH_EDGEBREAKER_ENCODING);
    draco::EncoderBuffer buffer;
    const draco::Status status = encoder.EncodeToBuffer(&buffer);
    if (!status.ok()) return fail(Errc::internal, "Draco encoding failed: " + status.error_msg_string());
    out.bytes.assign(buffer.data(), buffer.data() + buffer.size());
    // The accessors must give the decoded counts, which Edgebreaker may change (it splits non-manifold
    // vertices); decoding once is also the check that the stream is readable.
    auto decoded = decode_draco_mesh(out.bytes);
    if (!decoded) return fail(Errc::internal, "the Draco output does not decode: " + decoded.error().message);
    out.points = (*decoded)->num_points();
    out.faces = static_cast<std::uint32_t>((*decoded)->num_faces());
    return out;
  } catch (const std::bad_alloc&) {
    return fail(Errc::too_large, "out of memory while Draco-encoding");
  } catch (const std::exception& e) {
    return fail(Errc::internal, std::string("Draco encoding failed: ") + e.what());
  }
}

}  // namespace unfold
