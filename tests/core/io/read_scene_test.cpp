//! read_scene on the corpus and on hand-built files: triangle counts, strip/fan expansion, index types,
//! interleaved/quantized/sparse accessors, Draco.

#include <draco/compression/encode.h>
#include <draco/point_cloud/point_cloud_builder.h>
#include <gtest/gtest.h>

#include <cmath>

#include "io/scene.h"
#include "support/corpus.h"
#include "test_gltf.h"

namespace unfold {
namespace {

using nlohmann::json;

std::size_t triangle_count(const Scene& scene) {
  std::size_t n = 0;
  for (const auto& p : scene.primitives) n += p.mesh_data.triangles.size();
  return n;
}

Result<Scene> read_corpus(const std::string& rel) {
  const auto bytes = corpus::read(rel);
  ReadOptions options;
  options.resolver = test::directory_resolver((*corpus::root() / rel).parent_path());
  return read_scene(bytes, options);
}

TEST(ReadScene, CorpusTriangleCountsMatchManifest) {
  if (!corpus::root()) GTEST_SKIP() << "corpus not found";
  std::size_t files = 0;
  for (const std::string folder : {"assets", "draco", "synthetic", "scans"}) {
    for (const auto& rel : test::corpus_files(folder)) {
      SCOPED_TRACE(rel);
      auto scene = read_corpus(rel);
      ASSERT_TRUE(scene.has_value()) << scene.error().message << " at " << scene.error().pointer;
      const long long expected = test::manifest_triangles(rel);
      ASSERT_GE(expected, 0) << "not in manifest.json";
      EXPECT_EQ(triangle_count(*scene), static_cast<std::size_t>(expected));
      for (const auto& p : scene->primitives)
        for (const auto& t : p.mesh_data.triangles)
          for (auto v : t) ASSERT_LT(v, p.mesh_data.positions.size());
      ++files;
    }
  }
  EXPECT_GT(files, 30u);
}

TEST(ReadScene, ExternalBufferNeedsResolver) {
  UNFOLD_REQUIRE_CORPUS_FILE("assets/FlightHelmet/FlightHelmet.gltf");
  auto scene = read_scene(corpus::read("assets/FlightHelmet/FlightHelmet.gltf"), {});
  ASSERT_FALSE(scene.has_value());
  EXPECT_EQ(scene.error().code, Errc::unsupported);
  EXPECT_NE(scene.error().message.find("FlightHelmet.bin"), std::string::npos);
  EXPECT_EQ(scene.error().pointer, "/buffers/0/uri");
}

TEST(ReadScene, DracoDuckEqualsPlainDuck) {
  UNFOLD_REQUIRE_CORPUS_FILE("assets/Duck.glb");
  UNFOLD_REQUIRE_CORPUS_FILE("draco/Duck_draco.glb");
  auto plain = read_corpus("assets/Duck.glb");
  auto draco = read_corpus("draco/Duck_draco.glb");
  ASSERT_TRUE(plain && draco);
  ASSERT_EQ(plain->primitives.size(), 1u);
  ASSERT_EQ(draco->primitives.size(), 1u);
  EXPECT_EQ(triangle_count(*plain), triangle_count(*draco));
  EXPECT_EQ(draco->primitives[0].uv_sets, 1);
  // Same bounding box up to Draco's quantization.
  Eigen::Vector3d lo_a = plain->primitives[0].mesh_data.positions[0], hi_a = lo_a;
  Eigen::Vector3d lo_b = draco->primitives[0].mesh_data.positions[0], hi_b = lo_b;
  for (const auto& p : plain->primitives[0].mesh_data.positions)
    lo_a = lo_a.cwiseMin(p), hi_a = hi_a.cwiseMax(p);
  for (const auto& p : draco->primitives[0].mesh_data.positions)
    lo_b = lo_b.cwiseMin(p), hi_b = hi_b.cwiseMax(p);
  const double diagonal = (hi_a - lo_a).norm();
  EXPECT_LT((lo_a - lo_b).norm(), 1e-3 * diagonal);
  EXPECT_LT((hi_a - hi_b).norm(), 1e-3 * diagonal);
}

TEST(ReadScene, RawDracoCarHasTexcoords) {
  UNFOLD_REQUIRE_CORPUS_FILE("draco/car.drc");
  auto scene = read_corpus("draco/car.drc");
  ASSERT_TRUE(scene) << scene.error().message;
  EXPECT_EQ(scene->format, InputFormat::drc);
  EXPECT_EQ(scene->primitives[0].uv_sets, 1);
  EXPECT_EQ(triangle_count(*scene), 1744u);
}

// Five vertices on a zig-zag; the expected triangles are the README "Triangulation" formulas by hand.
std::vector<float> five_points() { return {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 0, 2, 0}; }

TEST(ReadScene, StripDecodesAsSpecified) {
  test::Blob blob;
  const std::vector<std::uint32_t> idx = {0, 1, 2, 3, 4};
  auto gltf = test::one_primitive(5, 5, 5123, idx.size(), blob, five_points(), idx);
  auto scene = read_scene(test::make_glb(gltf, blob), {});
  ASSERT_TRUE(scene) << scene.error().message;
  const std::vector<Triangle> expected = {{0, 1, 2}, {1, 3, 2}, {2, 3, 4}};
  EXPECT_EQ(scene->primitives[0].mesh_data.triangles, expected);
}

TEST(ReadScene, StripDropsRestartDegenerates) {
  test::Blob blob;
  const std::vector<std::uint32_t> idx = {0, 1, 2, 2, 3, 4};
  auto gltf = test::one_primitive(5, 5, 5121, idx.size(), blob, five_points(), idx);
  auto scene = read_scene(test::make_glb(gltf, blob), {});
  ASSERT_TRUE(scene) << scene.error().message;
  // i=1 (1,2,2) and i=2 (2,2,3) repeat an index; i=3 is (v3, v5, v4) = (2, 4, 3).
  const std::vector<Triangle> expected = {{0, 1, 2}, {2, 4, 3}};
  EXPECT_EQ(scene->primitives[0].mesh_data.triangles, expected);
}

TEST(ReadScene, FanDecodesAsSpecified) {
  test::Blob blob;
  auto gltf = test::one_primitive(5, 6, 0, 0, blob, five_points(), {});
  auto scene = read_scene(test::make_glb(gltf, blob), {});
  ASSERT_TRUE(scene) << scene.error().message;
  const std::vector<Triangle> expected = {{1, 2, 0}, {2, 3, 0}, {3, 4, 0}};
  EXPECT_EQ(scene->primitives[0].mesh_data.triangles, expected);
}

TEST(ReadScene, DegenerateListTrianglesAreKept) {
  test::Blob blob;
  const std::vector<std::uint32_t> idx = {0, 1, 2, 3, 3, 4};
  auto gltf = test::one_primitive(5, 4, 5125, idx.size(), blob, five_points(), idx);
  auto scene = read_scene(test::make_glb(gltf, blob), {});
  ASSERT_TRUE(scene) << scene.error().message;
  const std::vector<Triangle> expected = {{0, 1, 2}, {3, 3, 4}};
  EXPECT_EQ(scene->primitives[0].mesh_data.triangles, expected);
}

TEST(ReadScene, AllIndexWidthsGiveTheSameTriangles) {
  const std::vector<std::uint32_t> idx = {0, 1, 2, 2, 1, 3, 2, 3, 4};
  std::vector<std::vector<Triangle>> results;
  for (int type : {5121, 5123, 5125}) {
    test::Blob blob;
    auto gltf = test::one_primitive(5, 4, type, idx.size(), blob, five_points(), idx);
    auto scene = read_scene(test::make_glb(gltf, blob), {});
    ASSERT_TRUE(scene) << scene.error().message;
    results.push_back(scene->primitives[0].mesh_data.triangles);
  }
  const std::vector<Triangle> expected = {{0, 1, 2}, {2, 1, 3}, {2, 3, 4}};
  for (const auto& r : results) EXPECT_EQ(r, expected);
}

TEST(ReadScene, InterleavedQuantizedSparsePositions) {
  // Three vertices as normalized i16 VEC3 interleaved with a u8 VEC4 colour (stride 12); vertex 1 is replaced
  // through a sparse accessor.
  test::Blob blob;
  std::vector<std::int16_t> interleaved = {0,     0,      0,     0, 0, 0,   // v0 + colour bytes (as 2 shorts)
                                           32767, 0,      0,     0, 0, 0,   // v1 (overridden)
                                           0,     -32767, 16384, 0, 0, 0};  // v2
  const auto base = blob.add(interleaved);
  const auto sparse_idx = blob.add(std::vector<std::uint8_t>{1});
  const auto sparse_val = blob.add(std::vector<std::int16_t>{0, 32767, 0, 0});
  json gltf = {{"asset", {{"version", "2.0"}}},
               {"extensionsUsed", {"KHR_mesh_quantization"}},
               {"extensionsRequired", {"KHR_mesh_quantization"}}};
  gltf["bufferViews"] =
      json::array({{{"buffer", 0}, {"byteOffset", base}, {"byteLength", 36}, {"byteStride", 12}},
                   {{"buffer", 0}, {"byteOffset", sparse_idx}, {"byteLength", 1}},
                   {{"buffer", 0}, {"byteOffset", sparse_val}, {"byteLength", 6}}});
  gltf["accessors"] = json::array({{{"bufferView", 0},
                                    {"componentType", 5122},
                                    {"normalized", true},
                                    {"count", 3},
                                    {"type", "VEC3"},
                                    {"sparse",
                                     {{"count", 1},
                                      {"indices", {{"bufferView", 1}, {"componentType", 5121}}},
                                      {"values", {{"bufferView", 2}}}}}},
                                   {{"bufferView", 0},
                                    {"byteOffset", 6},
                                    {"componentType", 5121},
                                    {"normalized", true},
                                    {"count", 3},
                                    {"type", "VEC4"}}});
  gltf["meshes"] =
      json::array({{{"primitives", json::array({{{"attributes", {{"POSITION", 0}, {"COLOR_0", 1}}}}})}}});
  auto scene = read_scene(test::make_glb(gltf, blob), {});
  ASSERT_TRUE(scene) << scene.error().message << " " << scene.error().pointer;
  const auto& p = scene->primitives[0].mesh_data.positions;
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[0], Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(p[1], Eigen::Vector3d(0, 1, 0));  // from the sparse substitution
  EXPECT_DOUBLE_EQ(p[2].y(), -1.0);
  EXPECT_DOUBLE_EQ(p[2].z(), 16384.0 / 32767.0);
  const std::vector<Triangle> expected = {{0, 1, 2}};
  EXPECT_EQ(scene->primitives[0].mesh_data.triangles, expected);
}

TEST(ReadScene, PointsAndLinesAreNotPrimitives) {
  UNFOLD_REQUIRE_CORPUS_FILE("synthetic/mixed_modes.glb");
  auto scene = read_corpus("synthetic/mixed_modes.glb");
  ASSERT_TRUE(scene);
  EXPECT_EQ(scene->primitives.size(), 1u);  // TRIANGLES + LINES + POINTS
}

TEST(ReadScene, DracoPointCloudIsUnprocessable) {
  draco::PointCloudBuilder builder;
  builder.Start(4);
  const int att = builder.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32);
  const float xyz[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  for (int i = 0; i < 4; ++i) builder.SetAttributeValueForPoint(att, draco::PointIndex(i), xyz + 3 * i);
  auto cloud = builder.Finalize(false);
  ASSERT_TRUE(cloud);
  draco::Encoder encoder;
  encoder.SetEncodingMethod(draco::POINT_CLOUD_SEQUENTIAL_ENCODING);
  draco::EncoderBuffer buffer;
  ASSERT_TRUE(encoder.EncodePointCloudToBuffer(*cloud, &buffer).ok());
  std::vector<std::uint8_t> bytes(buffer.data(), buffer.data() + buffer.size());
  auto scene = read_scene(bytes, {});
  ASSERT_FALSE(scene);
  EXPECT_EQ(scene.error().code, Errc::unprocessable);
}

}  // namespace
}  // namespace unfold

namespace unfold {
namespace {

TEST(ReadScene, WorldScaleFollowsTheNodeGraph) {
  // Duck: the mesh node is a child of a node whose matrix scales by 0.01; KenneyAlien: TRS scales 0.8584
  // (arms and a leg) and 0.26 (head) under unscaled parents, the other meshes unscaled.
  UNFOLD_REQUIRE_CORPUS_FILE("assets/Duck.glb");
  UNFOLD_REQUIRE_CORPUS_FILE("assets/KenneyAlien.glb");
  auto duck = read_scene(corpus::read("assets/Duck.glb"), {});
  ASSERT_TRUE(duck.has_value());
  ASSERT_EQ(duck->primitives.size(), 1u);
  EXPECT_NEAR(duck->primitives[0].world_scale, 0.01, 1e-8);
  auto alien = read_scene(corpus::read("assets/KenneyAlien.glb"), {});
  ASSERT_TRUE(alien.has_value());
  const double expected[6] = {0.8584, 1.0, 1.0, 0.26, 1.0, 0.8584};
  for (const auto& p : alien->primitives) EXPECT_NEAR(p.world_scale, expected[p.mesh], 1e-6) << "mesh " << p.mesh;
}

}  // namespace
}  // namespace unfold
