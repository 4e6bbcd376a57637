//! write_scene: the original JSON with its buffers merged into one, each triangle primitive re-indexed with
//! seam-split vertices and fresh accessors, everything else kept as it was.

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <exception>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/bucket_sort.h"
#include "io/document.h"
#include "io/draco_encode.h"
#include "io/glb.h"

namespace unfold {

namespace {

using json = nlohmann::json;

constexpr int kArrayBuffer = 34962;
constexpr int kElementArrayBuffer = 34963;

//! A stretch of the output buffer: bytes of the input, which outlives the writing, or bytes made here.
struct Piece {
  std::size_t offset = 0;
  std::span<const std::uint8_t> borrowed;
  std::vector<std::uint8_t> owned;
  std::span<const std::uint8_t> bytes() const { return owned.empty() ? borrowed : owned; }
};

//! The single output buffer and the JSON arrays that describe it. The buffer stays in pieces until the file
//! is assembled, so each byte is copied once: a buffer grown by appending took twice its size while it
//! doubled, and a copy more into the GLB.
struct Output {
  std::vector<Piece> pieces;
  std::size_t size = 0;  //!< the buffer's length so far
  json* views = nullptr;
  json* accessors = nullptr;
};

std::string base64(std::span<const std::uint8_t> bytes) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::size_t n = std::min<std::size_t>(3, bytes.size() - i);
    std::uint32_t chunk = std::uint32_t{bytes[i]} << 16;
    if (n > 1) chunk |= std::uint32_t{bytes[i + 1]} << 8;
    if (n > 2) chunk |= bytes[i + 2];
    for (std::size_t k = 0; k < 4; ++k) out.push_back(k <= n ? kAlphabet[(chunk >> (18 - 6 * k)) & 63] : '=');
  }
  return out;
}

constexpr std::size_t align4(std::size_t n) { return (n + 3) / 4 * 4; }

//! Appends a bufferView of `piece`'s bytes (its offset set here, 4-byte aligned).
std::uint64_t add_view(Output& out, Piece piece, int target, std::size_t stride) {
  piece.offset = align4(out.size);
  const std::size_t length = piece.bytes().size();
  json view = {{"buffer", 0}, {"byteOffset", piece.offset}, {"byteLength", length}};
  if (target) view["target"] = target;
  if (stride) view["byteStride"] = stride;
  out.size = piece.offset + length;
  out.pieces.push_back(std::move(piece));
  out.views->push_back(std::move(view));
  return out.views->size() - 1;
}

std::uint64_t add_view(Output& out, std::vector<std::uint8_t> bytes, int target, std::size_t stride) {
  Piece piece;
  piece.owned = std::move(bytes);
  return add_view(out, std::move(piece), target, stride);
}

//! The buffer's pieces, with the zeros between them, appended to `to`.
void append_buffer(const Output& out, std::vector<std::uint8_t>& to) {
  const std::size_t start = to.size();
  for (const Piece& piece : out.pieces) {
    to.resize(start + piece.offset, 0);
    to.insert(to.end(), piece.bytes().begin(), piece.bytes().end());
  }
}

json bound(const AttributeData& data, bool want_max) {
  json out = json::array();
  for (int c = 0; c < data.components; ++c) {
    double best = data.raw(0, c);
    for (std::uint32_t i = 1; i < data.count; ++i) {
      const double v = data.raw(i, c);
      best = want_max ? std::max(best, v) : std::min(best, v);
    }
    if (data.component_type == kFloat)
      out.push_back(best);
    else
      out.push_back(static_cast<std::int64_t>(best));
  }
  return out;
}

//! The accessor that describes `data` (`count` elements; min/max from its values when asked), on no
//! bufferView yet.
json accessor_of(const AttributeData& data, std::uint32_t count, bool with_bounds) {
  json accessor = {{"componentType", data.component_type}, {"count", count}, {"type", data.type}};
  if (data.normalized) accessor["normalized"] = true;
  if (with_bounds && data.count > 0) {
    accessor["min"] = bound(data, false);
    accessor["max"] = bound(data, true);
  }
  return accessor;
}

//! Appends the accessor that describes `data` (see accessor_of), on bufferView `view`, or on none when the
//! values live in a Draco bitstream.
std::uint64_t push_accessor(Output& out, const AttributeData& data, std::uint32_t count, bool with_bounds,
                            std::optional<std::uint64_t> view) {
  json accessor = accessor_of(data, count, with_bounds);
  if (view) accessor["bufferView"] = *view;
  out.accessors->push_back(std::move(accessor));
  return out.accessors->size() - 1;
}

//! Appends `data` as a new accessor (vertex attribute: elements padded to 4-byte strides); its bytes move
//! into the buffer.
std::uint64_t add_accessor(Output& out, AttributeData data, bool with_bounds, int target) {
  const std::size_t element = data.element_size();
  json accessor = accessor_of(data, data.count, with_bounds);  // before the bytes move
  std::size_t stride = 0;
  std::vector<std::uint8_t> bytes;
  if (target == kArrayBuffer && element % 4 != 0) {
    stride = (element + 3) / 4 * 4;
    bytes.assign(std::size_t{data.count} * stride, 0);
    for (std::uint32_t i = 0; i < data.count; ++i)
      std::memcpy(bytes.data() + i * stride, data.bytes.data() + i * element, element);
  } else {
    bytes = std::move(data.bytes);
  }
  accessor["bufferView"] = add_view(out, std::move(bytes), target, stride);
  out.accessors->push_back(std::move(accessor));
  return out.accessors->size() - 1;
}

AttributeData gather(const AttributeData& data, const std::vector<std::uint32_t>& source) {
  AttributeData out;  // data's description, not its bytes
  out.component_type = data.component_type, out.type = data.type, out.components = data.components;
  out.normalized = data.normalized;
  const std::size_t element = data.element_size();
  out.count = static_cast<std::uint32_t>(source.size());
  out.bytes.assign(source.size() * element, 0);
  for (std::size_t i = 0; i < source.size(); ++i)
    std::memcpy(out.bytes.data() + i * element, data.bytes.data() + std::size_t{source[i]} * element,
                element);
  return out;
}

//! The seam split: new vertex = unique (original vertex, float UV) in first-seen corner order.
struct Split {
  std::vector<std::uint32_t> source;   //!< original vertex of each new vertex
  std::vector<std::uint32_t> indices;  //!< 3 new vertices per triangle
  AttributeData uv;                    //!< float VEC2, one per new vertex
};

//! The float32 UV of every corner, as bits (corners with the same bits share a new vertex), or the first
//! corner whose UV is not finite in float32.
Result<std::vector<std::array<std::uint32_t, 2>>> float_uv_bits(const PrimitiveUv& uv) {
  std::vector<std::array<std::uint32_t, 2>> out(uv.corner_uv.size());
  for (std::size_t corner = 0; corner < uv.corner_uv.size(); ++corner) {
    const Eigen::Vector2d& value = uv.corner_uv[corner];
    if (!std::isfinite(value.x()) || !std::isfinite(value.y()))
      return fail(Errc::invalid_argument, "UV of corner " + std::to_string(corner) + " is not finite");
    const float u = static_cast<float>(value.x()), v = static_cast<float>(value.y());
    if (!std::isfinite(u) || !std::isfinite(v))
      return fail(Errc::invalid_argument, "UV of corner " + std::to_string(corner) + " overflows float32");
    out[corner] = {std::bit_cast<std::uint32_t>(u), std::bit_cast<std::uint32_t>(v)};
  }
  return out;
}

// The corners are grouped by vertex and each group sorted by UV bits, so that the first corner of every
// (vertex, UV) is found without a hash map: a map's node per corner was most of the export's time and
// memory (a 1.4M-triangle torus: 0.54 s of export).
Result<Split> split_vertices(const ScenePrimitive& primitive, const PrimitiveUv& uv) {
  Split split;
  split.uv.component_type = kFloat;
  split.uv.type = "VEC2";
  split.uv.components = 2;
  auto bits = float_uv_bits(uv);
  if (!bits) return std::unexpected(bits.error());
  const auto& triangles = primitive.mesh_data.triangles;
  const std::size_t corners = bits->size();
  auto vertex_of = [&](std::size_t corner) { return triangles[corner / 3][corner % 3]; };
  std::size_t vertices = primitive.mesh_data.positions.size();
  for (std::size_t corner = 0; corner < corners; ++corner)
    vertices = std::max<std::size_t>(vertices, vertex_of(corner) + 1);
  // Per corner, the first corner with its vertex and UV, whose new vertex it shares.
  IndexGroups groups = group_indices(corners, vertices, vertex_of);
  std::vector<std::uint32_t> first(corners);
  for (std::size_t v = 0; v < vertices; ++v) {
    const auto begin = groups.items.begin() + groups.start[v],
               end = groups.items.begin() + groups.start[v + 1];
    std::sort(begin, end, [&](std::uint32_t a, std::uint32_t b) {
      return std::pair((*bits)[a], a) < std::pair((*bits)[b], b);
    });
    for (auto run = begin; run != end;) {
      auto next = run;
      while (next != end && (*bits)[*next] == (*bits)[*run]) first[*next++] = *run;
      run = next;
    }
  }
  split.indices.resize(corners);
  std::vector<float> uvs;
  for (std::size_t corner = 0; corner < corners; ++corner) {
    if (first[corner] != corner) {
      split.indices[corner] = split.indices[first[corner]];
      continue;
    }
    split.indices[corner] = static_cast<std::uint32_t>(split.source.size());
    split.source.push_back(vertex_of(corner));
    for (std::uint32_t b : (*bits)[corner]) uvs.push_back(std::bit_cast<float>(b));
  }
  split.uv.count = static_cast<std::uint32_t>(split.source.size());
  split.uv.bytes.resize(uvs.size() * sizeof(float));
  std::memcpy(split.uv.bytes.data(), uvs.data(), split.uv.bytes.size());
  return split;
}

AttributeData index_data(const std::vector<std::uint32_t>& indices, std::size_t vertex_count) {
  AttributeData data;
  data.type = "SCALAR";
  data.components = 1;
  data.count = static_cast<std::uint32_t>(indices.size());
  // 65535 is the primitive-restart value of u16 indices, which glTF forbids.
  if (vertex_count < 65535) {
    data.component_type = kUnsignedShort;
    data.bytes.resize(indices.size() * 2);
    for (std::size_t i = 0; i < indices.size(); ++i) {
      const auto v = static_cast<std::uint16_t>(indices[i]);
      std::memcpy(data.bytes.data() + i * 2, &v, 2);
    }
  } else {
    data.component_type = kUnsignedInt;
    data.bytes.resize(indices.size() * 4);
    std::memcpy(data.bytes.data(), indices.data(), data.bytes.size());
  }
  return data;
}

int chosen_uv_set(const PrimitiveData& data, int option) {
  if (option >= 0) return option;
  for (int n = 0;; ++n) {
    const std::string name = "TEXCOORD_" + std::to_string(n);
    if (std::none_of(data.attributes.begin(), data.attributes.end(),
                     [&](const auto& a) { return a.name == name; }))
      return n;
  }
}

json write_attributes(Output& out, const std::vector<NamedAttribute>& attributes, const Split& split,
                      const std::string& skip) {
  json map = json::object();
  for (const auto& a : attributes) {
    if (a.name == skip) continue;
    map[a.name] = add_accessor(out, gather(a.data, split.source), a.name == "POSITION", kArrayBuffer);
  }
  return map;
}

//! An accessor without a bufferView: its values live in a Draco bitstream (KHR_draco_mesh_compression).
std::uint64_t add_draco_accessor(Output& out, const AttributeData& data, std::uint32_t count, bool with_bounds) {
  return push_accessor(out, data, count, with_bounds, std::nullopt);
}

//! The primitive's attributes and indices as one Draco bitstream plus accessors that describe its decoding.
Status write_draco_primitive(const PrimitiveData& data, const Split& split, const std::string& uv_name,
                             const DracoOptions& options, Output& out, json& target) {
  std::vector<NamedAttribute> attributes;
  for (const auto& a : data.attributes)
    if (a.name != uv_name) attributes.push_back({a.name, gather(a.data, split.source)});
  attributes.push_back({uv_name, split.uv});
  std::sort(attributes.begin(), attributes.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  auto encoded = encode_draco(attributes, split.indices, options);
  if (!encoded) return std::unexpected(encoded.error());
  json accessors = json::object(), ids = json::object();
  for (const auto& a : attributes) {
    accessors[a.name] = add_draco_accessor(out, a.data, encoded->points, a.name == "POSITION");
    ids[a.name] = encoded->attribute_ids.at(a.name);
  }
  AttributeData indices;
  indices.type = "SCALAR";
  indices.components = 1;
  indices.component_type = encoded->points < 65535 ? kUnsignedShort : kUnsignedInt;
  target["attributes"] = std::move(accessors);
  target["indices"] = add_draco_accessor(out, indices, 3 * encoded->faces, false);
  target["mode"] = 4;
  if (!target.contains("extensions") || !target["extensions"].is_object()) target["extensions"] = json::object();
  target["extensions"]["KHR_draco_mesh_compression"] = {
      {"bufferView", add_view(out, std::move(encoded->bytes), 0, 0)}, {"attributes", std::move(ids)}};
  return {};
}

//! Whether this primitive is written Draco-compressed: morph targets cannot be (KHR_draco_mesh_compression
//! leaves them uncompressed, and Edgebreaker reorders the vertices they refer to).
bool compress_primitive(const PrimitiveData& data, const json& target, InputFormat format,
                        OutputCompression compression) {
  if (!data.targets.empty() || compression == OutputCompression::none) return false;
  if (compression == OutputCompression::draco) return true;
  return format == InputFormat::drc ||
         (target.contains("extensions") && target["extensions"].is_object() &&
          target["extensions"].contains("KHR_draco_mesh_compression"));
}

Result<WrittenPrimitive> write_primitive(const ScenePrimitive& primitive, const PrimitiveData& data,
                                         const PrimitiveUv& uv, const WriteOptions& options, InputFormat format,
                                         Output& out, json& target) {
  WrittenPrimitive written;
  written.uv_set = chosen_uv_set(data, options.uv_set);
  written.vertices_in = static_cast<std::uint32_t>(primitive.mesh_data.positions.size());
  if (primitive.mesh_data.triangles.empty()) return written;  // nothing to index: left as it was
  auto split = split_vertices(primitive, uv);
  if (!split) return std::unexpected(split.error());
  written.vertices_out = static_cast<std::uint32_t>(split->source.size());
  const std::string uv_name = "TEXCOORD_" + std::to_string(written.uv_set);
  if (compress_primitive(data, target, format, options.compression)) {
    UNFOLD_RETURN_IF_ERROR(write_draco_primitive(data, *split, uv_name, options.draco, out, target));
    written.draco = true;
    return written;
  }
  json attributes = write_attributes(out, data.attributes, *split, uv_name);
  attributes[uv_name] = add_accessor(out, std::move(split->uv), true, kArrayBuffer);
  target["attributes"] = std::move(attributes);
  if (!data.targets.empty()) {
    json targets = json::array();
    for (const auto& t : data.targets) targets.push_back(write_attributes(out, t, *split, ""));
    target["targets"] = std::move(targets);
  }
  target["indices"] =
      add_accessor(out, index_data(split->indices, split->source.size()), false, kElementArrayBuffer);
  target["mode"] = 4;
  if (target.contains("extensions") && target["extensions"].is_object()) {
    target["extensions"].erase("KHR_draco_mesh_compression");
    if (target["extensions"].empty()) target.erase("extensions");
  }
  return written;
}

//! Copies every original buffer into the output buffer and points the bufferViews at the copies.
void merge_buffers(const Document& doc, Output& out) {
  std::vector<std::size_t> base;
  for (const auto& buffer : doc.buffers) {
    Piece piece;
    piece.offset = align4(out.size);
    piece.borrowed = buffer;
    base.push_back(piece.offset);
    out.size = piece.offset + buffer.size();
    out.pieces.push_back(std::move(piece));
  }
  for (auto& view : *out.views) {
    if (!view.is_object() || !view.contains("buffer") || !view["buffer"].is_number_unsigned()) continue;
    const auto b = view["buffer"].get<std::size_t>();
    if (b >= base.size()) continue;
    const std::uint64_t offset = view.contains("byteOffset") && view["byteOffset"].is_number_unsigned()
                                     ? view["byteOffset"].get<std::uint64_t>()
                                     : 0;
    view["buffer"] = 0;
    view["byteOffset"] = offset + base[b];
  }
}

std::string sniff_mime(const std::vector<std::uint8_t>& bytes) {
  auto has = [&](std::size_t at, std::string_view magic) {
    return bytes.size() >= at + magic.size() &&
           std::equal(magic.begin(), magic.end(), bytes.begin() + static_cast<std::ptrdiff_t>(at),
                      [](char a, std::uint8_t b) { return static_cast<std::uint8_t>(a) == b; });
  };
  if (has(0, "\x89PNG")) return "image/png";
  if (has(0, "\xFF\xD8\xFF")) return "image/jpeg";
  if (has(0, "RIFF") && has(8, "WEBP")) return "image/webp";
  if (has(0, "\xABKTX 20")) return "image/ktx2";
  return "";
}

//! External images resolved at read time become bufferViews of the output buffer.
void embed_images(const Document& doc, json& gltf, Output& out) {
  if (!gltf.contains("images")) return;
  auto& images = gltf["images"];
  for (std::size_t i = 0; i < images.size() && i < doc.external_images.size(); ++i) {
    if (!doc.external_images[i]) continue;
    std::string mime = images[i].value("mimeType", std::string());
    if (mime.empty()) mime = sniff_mime(*doc.external_images[i]);
    if (mime.empty()) continue;  // unknown image type: keep the uri
    images[i].erase("uri");
    images[i]["mimeType"] = mime;
    Piece piece;
    piece.borrowed = *doc.external_images[i];
    images[i]["bufferView"] = add_view(out, std::move(piece), 0, 0);
  }
}

bool uses_draco(const json& gltf) {
  if (!gltf.contains("meshes")) return false;
  for (const auto& mesh : gltf["meshes"])
    if (mesh.contains("primitives"))
      for (const auto& p : mesh["primitives"])
        if (p.contains("extensions") && p["extensions"].is_object() &&
            p["extensions"].contains("KHR_draco_mesh_compression"))
          return true;
  return false;
}

void drop_unused_draco(json& gltf) {
  if (uses_draco(gltf)) return;
  for (const char* key : {"extensionsUsed", "extensionsRequired"}) {
    if (!gltf.contains(key) || !gltf[key].is_array()) continue;
    json kept = json::array();
    for (const auto& name : gltf[key])
      if (name != "KHR_draco_mesh_compression") kept.push_back(name);
    if (kept.empty())
      gltf.erase(key);
    else
      gltf[key] = std::move(kept);
  }
}

//! Lists KHR_draco_mesh_compression in extensionsUsed and extensionsRequired (once each).
void declare_draco(json& gltf) {
  for (const char* key : {"extensionsUsed", "extensionsRequired"}) {
    if (!gltf.contains(key) || !gltf[key].is_array()) gltf[key] = json::array();
    if (std::find(gltf[key].begin(), gltf[key].end(), "KHR_draco_mesh_compression") == gltf[key].end())
      gltf[key].push_back("KHR_draco_mesh_compression");
  }
}

Status check_uvs(const Scene& scene, std::span<const PrimitiveUv> uvs, const WriteOptions& options) {
  if (!scene.document) return fail(Errc::invalid_argument, "the scene has no document (not from read_scene)");
  if (uvs.size() != scene.primitives.size() || scene.document->primitives.size() != scene.primitives.size())
    return fail(Errc::invalid_argument,
                "expected UVs for " + std::to_string(scene.primitives.size()) + " primitives");
  for (std::size_t i = 0; i < uvs.size(); ++i)
    if (uvs[i].corner_uv.size() != scene.primitives[i].mesh_data.triangles.size() * 3)
      return fail(Errc::invalid_argument, "primitive " + std::to_string(i) + " needs 3 UVs per triangle");
  if (options.uv_set < -1) return fail(Errc::invalid_argument, "uv_set must be -1 or a TEXCOORD index");
  const DracoOptions& d = options.draco;
  for (int bits : {d.position_bits, d.normal_bits, d.uv_bits, d.color_bits})
    if (bits < 4 || bits > 24) return fail(Errc::invalid_argument, "Draco quantization bits must be in 4..24");
  if (d.speed < 0 || d.speed > 10) return fail(Errc::invalid_argument, "Draco speed must be in 0..10");
  return {};
}

Result<WrittenScene> write_document(const Scene& scene, std::span<const PrimitiveUv> uvs,
                                    const WriteOptions& options) {
  const Document& doc = *scene.document;
  json gltf = doc.json;
  if (!gltf.contains("bufferViews")) gltf["bufferViews"] = json::array();
  if (!gltf.contains("accessors")) gltf["accessors"] = json::array();
  Output out{{}, 0, &gltf["bufferViews"], &gltf["accessors"]};
  merge_buffers(doc, out);
  embed_images(doc, gltf, out);
  WrittenScene written;
  for (std::size_t i = 0; i < scene.primitives.size(); ++i) {
    const ScenePrimitive& primitive = scene.primitives[i];
    json& target = gltf["meshes"][primitive.mesh]["primitives"][primitive.primitive];
    auto result = write_primitive(primitive, doc.primitives[i], uvs[i], options, scene.format, out, target);
    if (!result) return std::unexpected(result.error());
    written.primitives.push_back(*result);
  }
  if (std::any_of(written.primitives.begin(), written.primitives.end(), [](const auto& p) { return p.draco; }))
    declare_draco(gltf);
  else
    drop_unused_draco(gltf);
  if (gltf["bufferViews"].empty()) gltf.erase("bufferViews");
  if (gltf["accessors"].empty()) gltf.erase("accessors");
  const std::size_t size = align4(out.size);
  if (size == 0) {
    gltf.erase("buffers");
  } else {
    json buffer = {{"byteLength", size}};
    if (options.container == OutputContainer::gltf_embedded) {
      std::vector<std::uint8_t> bin;
      bin.reserve(size);
      append_buffer(out, bin);
      bin.resize(size, 0);
      buffer["uri"] = "data:application/octet-stream;base64," + base64(bin);
    }
    gltf["buffers"] = json::array({std::move(buffer)});
  }
  const std::string text = gltf.dump(-1, ' ', false, json::error_handler_t::replace);
  if (options.container == OutputContainer::gltf_embedded)
    written.bytes.assign(text.begin(), text.end());
  else
    written.bytes = build_glb(text, size, [&](std::vector<std::uint8_t>& to) { append_buffer(out, to); });
  return written;
}

}  // namespace

Result<WrittenScene> write_scene(const Scene& scene, std::span<const PrimitiveUv> uvs,
                                 const WriteOptions& options) {
  UNFOLD_RETURN_IF_ERROR(check_uvs(scene, uvs, options));
  try {
    return write_document(scene, uvs, options);
  } catch (const std::bad_alloc&) {
    return fail(Errc::too_large, "out of memory while writing the output");
  } catch (const std::exception& e) {
    return fail(Errc::internal, std::string("writing the glTF failed: ") + e.what());
  }
}

}  // namespace unfold
