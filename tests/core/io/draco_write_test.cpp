//! Draco output: KHR_draco_mesh_compression written on request and for Draco inputs, new UVs within the
//! quantization error after a real decode, a Draco input's positions kept bit for bit, morph targets plain.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>

#include "io/scene.h"
#include "support/corpus.h"
#include "test_gltf.h"

namespace unfold {
namespace {

using nlohmann::json;

// An n x n grid of quads with a lossless float attribute _ID = the vertex index, so that decoded vertices
// (Edgebreaker reorders them) can be traced back to the input.
std::vector<std::uint8_t> grid_with_ids(int n) {
  test::Blob blob;
  std::vector<float> positions, ids;
  std::vector<std::uint32_t> indices;
  for (int y = 0; y <= n; ++y)
    for (int x = 0; x <= n; ++x) {
      positions.insert(positions.end(), {float(x) / n, float(y) / n, 0.1f * std::sin(float(x + y))});
      ids.push_back(float(ids.size()));
    }
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const std::uint32_t a = y * (n + 1) + x, b = a + 1, c = a + n + 1, d = c + 1;
      indices.insert(indices.end(), {a, b, d, a, d, c});
    }
  const std::size_t vertices = positions.size() / 3;
  json gltf = test::one_primitive(vertices, 4, 5125, indices.size(), blob, positions, indices);
  const std::size_t offset = blob.add(ids);
  gltf["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", ids.size() * 4}});
  gltf["accessors"].push_back({{"bufferView", 2}, {"componentType", 5126}, {"count", vertices}, {"type", "SCALAR"}});
  gltf["meshes"][0]["primitives"][0]["attributes"]["_ID"] = 2;
  gltf["nodes"] = json::array({{{"mesh", 0}}});
  gltf["scenes"] = json::array({{{"nodes", {0}}}});
  gltf["scene"] = 0;
  return test::make_glb(gltf, blob);
}

// Per corner a UV that depends on the triangle (so vertices split at every edge) and spans [0, 1].
PrimitiveUv corner_uvs(const ScenePrimitive& p) {
  PrimitiveUv uv;
  for (std::size_t t = 0; t < p.mesh_data.triangles.size(); ++t)
    for (auto v : p.mesh_data.triangles[t]) {
      const auto& x = p.mesh_data.positions[v];
      uv.corner_uv.emplace_back(0.9 * x.x() + 0.1 * double(t % 2), x.y());
    }
  return uv;
}

Scene read(const std::vector<std::uint8_t>& bytes) {
  auto scene = read_scene(bytes, {});
  EXPECT_TRUE(scene) << (scene ? "" : scene.error().message);
  return scene ? std::move(*scene) : Scene{};
}

bool has_draco(const Scene& scene) {
  const json& p = scene.document->json["meshes"][0]["primitives"][0];
  return p.contains("extensions") && p["extensions"].contains("KHR_draco_mesh_compression");
}

TEST(DracoWrite, NewUvsSurviveTheDecodeWithinTheQuantizationError) {
  const Scene in = read(grid_with_ids(24));
  ASSERT_EQ(in.primitives.size(), 1u);
  const PrimitiveUv uv = corner_uvs(in.primitives[0]);
  WriteOptions options;
  options.compression = OutputCompression::draco;
  options.draco.uv_bits = 12;
  auto written = write_scene(in, std::span(&uv, 1), options);
  ASSERT_TRUE(written) << written.error().message;
  ASSERT_TRUE(written->primitives[0].draco);
  const Scene back = read(written->bytes);
  ASSERT_TRUE(has_draco(back));
  const auto& required = back.document->json["extensionsRequired"];
  EXPECT_NE(std::find(required.begin(), required.end(), "KHR_draco_mesh_compression"), required.end());

  // Original triangle (by its sorted input vertices) -> its corner UVs by input vertex.
  const auto& tris = in.primitives[0].mesh_data.triangles;
  std::map<std::array<std::uint32_t, 3>, std::map<std::uint32_t, Eigen::Vector2d>> expected;
  for (std::size_t t = 0; t < tris.size(); ++t) {
    std::array<std::uint32_t, 3> key = tris[t];
    std::sort(key.begin(), key.end());
    for (int k = 0; k < 3; ++k) expected[key][tris[t][k]] = uv.corner_uv[3 * t + k];
  }
  const auto& data = back.document->primitives[0];
  const AttributeData* ids = test::find_attribute(data.attributes, "_ID");
  const AttributeData* uvs = test::find_attribute(data.attributes, "TEXCOORD_0");
  ASSERT_NE(ids, nullptr);
  ASSERT_NE(uvs, nullptr);
  const auto& decoded = back.primitives[0].mesh_data.triangles;
  ASSERT_EQ(decoded.size(), tris.size());
  const double bound = 1.0 / ((1 << 12) - 1) / 2 + 1e-6;  // half a step of the 12-bit grid over [0, 1]
  double worst = 0;
  std::size_t matched = 0;
  for (const Triangle& t : decoded) {
    std::array<std::uint32_t, 3> key;
    for (int k = 0; k < 3; ++k) key[k] = std::uint32_t(ids->raw(t[k], 0));
    std::array<std::uint32_t, 3> sorted = key;
    std::sort(sorted.begin(), sorted.end());
    auto it = expected.find(sorted);
    ASSERT_NE(it, expected.end()) << "a decoded triangle that was not in the input";
    ++matched;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector2d want = it->second.at(key[k]);
      worst = std::max({worst, std::abs(uvs->raw(t[k], 0) - want.x()), std::abs(uvs->raw(t[k], 1) - want.y())});
    }
  }
  EXPECT_EQ(matched, tris.size());
  EXPECT_LE(worst, bound);
  EXPECT_GT(worst, 0.0);  // 12 bits really quantized them
}

TEST(DracoWrite, DracoInputComesBackDracoWithItsPositionsBitForBit) {
  const char* rel = "draco/Duck_draco.glb";
  UNFOLD_REQUIRE_CORPUS_FILE(rel);
  const Scene in = read(corpus::read(rel));
  std::vector<PrimitiveUv> uvs;
  for (const auto& p : in.primitives) uvs.push_back(corner_uvs(p));
  auto written = write_scene(in, uvs, WriteOptions{});
  ASSERT_TRUE(written) << written.error().message;
  const Scene back = read(written->bytes);
  ASSERT_TRUE(has_draco(back));
  auto positions = [](const Scene& s) {
    std::vector<std::array<double, 3>> out;
    for (const auto& x : s.primitives[0].mesh_data.positions) out.push_back({x.x(), x.y(), x.z()});
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
  };
  EXPECT_EQ(positions(back), positions(in));

  WriteOptions plain;
  plain.compression = OutputCompression::none;
  auto unpacked = write_scene(in, uvs, plain);
  ASSERT_TRUE(unpacked);
  const Scene plain_back = read(unpacked->bytes);
  EXPECT_FALSE(has_draco(plain_back));
  EXPECT_FALSE(plain_back.document->json.contains("extensionsRequired"));
  EXPECT_LT(written->bytes.size(), unpacked->bytes.size());
}

TEST(DracoWrite, MorphTargetsStayPlain) {
  const Scene in = read(test::quantized_strip_fan_glb());
  std::vector<PrimitiveUv> uvs;
  for (const auto& p : in.primitives) uvs.push_back(corner_uvs(p));
  WriteOptions options;
  options.compression = OutputCompression::draco;
  auto written = write_scene(in, uvs, options);
  ASSERT_TRUE(written) << written.error().message;
  for (const auto& p : written->primitives) EXPECT_FALSE(p.draco);
  EXPECT_FALSE(has_draco(read(written->bytes)));
}

TEST(DracoWrite, RejectsBitsOutOfRange) {
  const Scene in = read(grid_with_ids(2));
  const PrimitiveUv uv = corner_uvs(in.primitives[0]);
  WriteOptions options;
  options.draco.uv_bits = 31;
  auto written = write_scene(in, std::span(&uv, 1), options);
  ASSERT_FALSE(written);
  EXPECT_EQ(written.error().code, Errc::invalid_argument);
}

}  // namespace
}  // namespace unfold
