#include "test_gltf.h"

#include <algorithm>
#include <fstream>
#include <iterator>

#include "support/corpus.h"

namespace unfold::test {

namespace {

void put_u32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int s = 0; s < 32; s += 8) out.push_back(static_cast<std::uint8_t>(v >> s));
}

}  // namespace

std::vector<std::uint8_t> make_glb(nlohmann::json gltf, const Blob& blob) {
  if (!blob.bytes.empty() && !gltf.contains("buffers"))
    gltf["buffers"] = nlohmann::json::array({{{"byteLength", blob.bytes.size()}}});
  std::string text = gltf.dump();
  while (text.size() % 4) text.push_back(' ');
  std::vector<std::uint8_t> bin = blob.bytes;
  while (bin.size() % 4) bin.push_back(0);
  std::vector<std::uint8_t> out;
  put_u32(out, 0x46546C67);
  put_u32(out, 2);
  put_u32(out, static_cast<std::uint32_t>(12 + 8 + text.size() + (bin.empty() ? 0 : 8 + bin.size())));
  put_u32(out, static_cast<std::uint32_t>(text.size()));
  put_u32(out, 0x4E4F534A);
  out.insert(out.end(), text.begin(), text.end());
  if (!bin.empty()) {
    put_u32(out, static_cast<std::uint32_t>(bin.size()));
    put_u32(out, 0x004E4942);
    out.insert(out.end(), bin.begin(), bin.end());
  }
  return out;
}

nlohmann::json one_primitive(std::size_t vertex_count, int mode, int index_type, std::size_t index_count,
                             Blob& blob, const std::vector<float>& positions,
                             const std::vector<std::uint32_t>& indices) {
  using nlohmann::json;
  const std::size_t pos_offset = blob.add(positions);
  json gltf = {{"asset", {{"version", "2.0"}}}};
  gltf["bufferViews"] =
      json::array({{{"buffer", 0}, {"byteOffset", pos_offset}, {"byteLength", positions.size() * 4}}});
  json position = {{"bufferView", 0}, {"componentType", 5126}, {"count", vertex_count}, {"type", "VEC3"}};
  gltf["accessors"] = json::array({position});
  json primitive = {{"attributes", {{"POSITION", 0}}}, {"mode", mode}};
  if (index_type != 0) {
    std::size_t offset = 0, size = 0;
    if (index_type == 5121) {
      std::vector<std::uint8_t> v(indices.begin(), indices.end());
      offset = blob.add(v), size = v.size();
    } else if (index_type == 5123) {
      std::vector<std::uint16_t> v(indices.begin(), indices.end());
      offset = blob.add(v), size = v.size() * 2;
    } else {
      offset = blob.add(indices), size = indices.size() * 4;
    }
    gltf["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", size}});
    gltf["accessors"].push_back(
        {{"bufferView", 1}, {"componentType", index_type}, {"count", index_count}, {"type", "SCALAR"}});
    primitive["indices"] = 1;
  }
  gltf["meshes"] = json::array({{{"primitives", json::array({primitive})}}});
  return gltf;
}

std::vector<std::uint8_t> quantized_strip_fan_glb() {
  using nlohmann::json;
  Blob blob;
  const std::vector<std::int16_t> positions = {0, 0, 0,     0,     32767, 0, 0, 0,      0,     32767,
                                               0, 0, 32767, 32767, 0,     0, 0, -32767, 16384, 0};
  const std::vector<std::uint8_t> colors = {255, 0, 0,   0,   0, 255, 0, 0,   0,   0,
                                            255, 0, 255, 255, 0, 0,   0, 255, 255, 0};
  std::vector<std::uint16_t> uvs;
  for (std::uint16_t i = 0; i < 5; ++i)
    uvs.insert(uvs.end(), {std::uint16_t(i * 10000), std::uint16_t(65535 - i * 10000)});
  const std::vector<std::uint8_t> strip = {0, 1, 2, 3, 4};
  const std::vector<std::uint8_t> target_index = {2};
  const std::vector<float> target_value = {0.5f, 0.25f, 0.125f};
  const auto o_pos = blob.add(positions), o_col = blob.add(colors), o_uv = blob.add(uvs),
             o_strip = blob.add(strip), o_ti = blob.add(target_index), o_tv = blob.add(target_value);
  json gltf = {{"asset", {{"version", "2.0"}}},
               {"extensionsUsed", {"KHR_mesh_quantization"}},
               {"extensionsRequired", {"KHR_mesh_quantization"}},
               {"scene", 0},
               {"scenes", json::array({{{"nodes", {0}}}})},
               {"nodes", json::array({{{"mesh", 0}}})}};
  gltf["bufferViews"] = json::array(
      {{{"buffer", 0}, {"byteOffset", o_pos}, {"byteLength", 40}, {"byteStride", 8}, {"target", 34962}},
       {{"buffer", 0}, {"byteOffset", o_col}, {"byteLength", 20}, {"byteStride", 4}, {"target", 34962}},
       {{"buffer", 0}, {"byteOffset", o_uv}, {"byteLength", 20}, {"target", 34962}},
       {{"buffer", 0}, {"byteOffset", o_strip}, {"byteLength", 5}, {"target", 34963}},
       {{"buffer", 0}, {"byteOffset", o_ti}, {"byteLength", 1}},
       {{"buffer", 0}, {"byteOffset", o_tv}, {"byteLength", 12}}});
  gltf["accessors"] = json::array(
      {{{"bufferView", 0},
        {"componentType", 5122},
        {"normalized", true},
        {"count", 5},
        {"type", "VEC3"},
        {"min", {0, -32767, 0}},
        {"max", {32767, 32767, 16384}}},
       {{"bufferView", 1}, {"componentType", 5121}, {"normalized", true}, {"count", 5}, {"type", "VEC3"}},
       {{"bufferView", 2}, {"componentType", 5123}, {"normalized", true}, {"count", 5}, {"type", "VEC2"}},
       {{"bufferView", 3}, {"componentType", 5121}, {"count", 5}, {"type", "SCALAR"}},
       {{"componentType", 5126},
        {"count", 5},
        {"type", "VEC3"},
        {"min", {0, 0, 0}},
        {"max", {0.5, 0.25, 0.125}},
        {"sparse",
         {{"count", 1},
          {"indices", {{"bufferView", 4}, {"componentType", 5121}}},
          {"values", {{"bufferView", 5}}}}}}});
  const json target = json::array({{{"POSITION", 4}}});
  gltf["meshes"] =
      json::array({{{"weights", {0.5}},
                    {"primitives",
                     json::array({{{"attributes", {{"POSITION", 0}, {"COLOR_0", 1}, {"TEXCOORD_0", 2}}},
                                   {"indices", 3},
                                   {"mode", 5},
                                   {"targets", target}},
                                  {{"attributes", {{"POSITION", 0}}}, {"mode", 6}, {"targets", target}}})}}});
  return make_glb(gltf, blob);
}

ResourceResolver directory_resolver(const std::filesystem::path& directory) {
  return [directory](std::string_view uri) -> Result<std::vector<std::uint8_t>> {
    std::ifstream in(directory / std::string(uri), std::ios::binary);
    if (!in) return fail(Errc::malformed_input, "cannot open " + std::string(uri));
    return std::vector<std::uint8_t>{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  };
}

std::vector<std::uint8_t> element_bytes(const AttributeData& data, std::uint32_t vertex) {
  const auto begin = data.bytes.begin() + static_cast<std::ptrdiff_t>(vertex * data.element_size());
  return {begin, begin + static_cast<std::ptrdiff_t>(data.element_size())};
}

const AttributeData* find_attribute(const std::vector<NamedAttribute>& attributes, const std::string& name) {
  for (const auto& a : attributes)
    if (a.name == name) return &a.data;
  return nullptr;
}

std::vector<std::string> corpus_files(const std::string& folder) {
  std::vector<std::string> out;
  auto root = corpus::root();
  if (!root || !std::filesystem::is_directory(*root / folder)) return out;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(*root / folder)) {
    const auto ext = entry.path().extension();
    const std::string rel = std::filesystem::relative(entry.path(), *root).generic_string();
    if (rel.starts_with("synthetic/large/")) continue;
    if (ext == ".glb" || ext == ".gltf" || ext == ".drc") out.push_back(rel);
  }
  std::sort(out.begin(), out.end());
  return out;
}

long long manifest_triangles(const std::string& relative_path) {
  auto root = corpus::root();
  if (!root) return -1;
  std::ifstream in(*root / "manifest.json");
  auto manifest = nlohmann::json::parse(in, nullptr, false);
  if (!manifest.is_array()) return -1;
  for (const auto& entry : manifest)
    if (entry.value("file", "") == relative_path) return entry.value("triangles", -1LL);
  return -1;
}

}  // namespace unfold::test
