//! write_scene: corpus round trips (triangles, new UVs, every other attribute per corner), determinism,
//! containers, UV-set choice, seam splitting, and the Khronos validator through uvjudge.

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <set>
#include <tuple>

#include "io/scene.h"
#include "support/corpus.h"
#include "test_gltf.h"

namespace unfold {
namespace {

Result<Scene> read_corpus(const std::string& rel) {
  ReadOptions options;
  options.resolver = test::directory_resolver((*corpus::root() / rel).parent_path());
  return read_scene(corpus::read(rel), options);
}

//! UVs that differ between neighbouring triangles (so vertices are split) and depend on position.
std::vector<PrimitiveUv> seamed_uvs(const Scene& scene) {
  std::vector<PrimitiveUv> uvs;
  for (const auto& p : scene.primitives) {
    PrimitiveUv uv;
    for (std::size_t t = 0; t < p.mesh_data.triangles.size(); ++t)
      for (auto v : p.mesh_data.triangles[t]) {
        const auto& x = p.mesh_data.positions[v];
        uv.corner_uv.emplace_back(x.x() + 0.25 * static_cast<double>(t % 2), 0.5 * x.y() + x.z());
      }
    uvs.push_back(std::move(uv));
  }
  return uvs;
}

//! Compares the read-back scene with the input: triangles, UVs, and every other attribute per corner.
void expect_round_trip(const Scene& in, const std::vector<PrimitiveUv>& uvs, const WrittenScene& written,
                       const Scene& back) {
  ASSERT_EQ(back.primitives.size(), in.primitives.size());
  ASSERT_EQ(written.primitives.size(), in.primitives.size());
  for (std::size_t i = 0; i < in.primitives.size(); ++i) {
    SCOPED_TRACE("primitive " + std::to_string(i));
    const auto& a = in.primitives[i];
    const auto& b = back.primitives[i];
    ASSERT_EQ(b.mesh_data.triangles.size(), a.mesh_data.triangles.size());
    const auto& da = in.document->primitives[i];
    const auto& db = back.document->primitives[i];
    const std::string uv_name = "TEXCOORD_" + std::to_string(written.primitives[i].uv_set);
    const AttributeData* uv = test::find_attribute(db.attributes, uv_name);
    ASSERT_NE(uv, nullptr);
    ASSERT_EQ(uv->component_type, kFloat);
    ASSERT_EQ(db.targets.size(), da.targets.size());
    EXPECT_EQ(b.mesh_data.positions.size(), written.primitives[i].vertices_out);
    for (std::size_t t = 0; t < a.mesh_data.triangles.size(); ++t) {
      for (int c = 0; c < 3; ++c) {
        const auto va = a.mesh_data.triangles[t][c], vb = b.mesh_data.triangles[t][c];
        const auto& expected = uvs[i].corner_uv[t * 3 + static_cast<std::size_t>(c)];
        ASSERT_EQ(uv->raw(vb, 0), static_cast<float>(expected.x()));
        ASSERT_EQ(uv->raw(vb, 1), static_cast<float>(expected.y()));
        for (const auto& attribute : da.attributes) {
          if (attribute.name == uv_name) continue;
          const AttributeData* other = test::find_attribute(db.attributes, attribute.name);
          ASSERT_NE(other, nullptr) << attribute.name;
          ASSERT_EQ(other->component_type, attribute.data.component_type) << attribute.name;
          ASSERT_EQ(test::element_bytes(*other, vb), test::element_bytes(attribute.data, va))
              << attribute.name;
        }
        for (std::size_t k = 0; k < da.targets.size(); ++k)
          for (const auto& attribute : da.targets[k]) {
            const AttributeData* other = test::find_attribute(db.targets[k], attribute.name);
            ASSERT_NE(other, nullptr) << "target " << k << " " << attribute.name;
            ASSERT_EQ(test::element_bytes(*other, vb), test::element_bytes(attribute.data, va));
          }
      }
    }
  }
}

TEST(WriteScene, CorpusRoundTripKeepsTrianglesUvsAndAttributes) {
  if (!corpus::root()) GTEST_SKIP() << "corpus not found";
  std::size_t files = 0;
  for (const std::string folder : {"assets", "draco", "synthetic", "scans"}) {
    for (const auto& rel : test::corpus_files(folder)) {
      SCOPED_TRACE(rel);
      auto in = read_corpus(rel);
      ASSERT_TRUE(in) << in.error().message;
      const auto uvs = seamed_uvs(*in);
      WriteOptions plain;  // Draco output reorders vertices: draco_write_test.cpp checks it apart
      plain.compression = OutputCompression::none;
      auto written = write_scene(*in, uvs, plain);
      ASSERT_TRUE(written) << written.error().message;
      auto back = read_scene(written->bytes, {});  // self-contained: no resolver needed
      ASSERT_TRUE(back) << back.error().message << " at " << back.error().pointer;
      EXPECT_EQ(back->format, InputFormat::glb);
      expect_round_trip(*in, uvs, *written, *back);
      const std::string text = back->document->json.dump();
      EXPECT_EQ(text.find("KHR_draco_mesh_compression"), std::string::npos);
      ++files;
    }
  }
  EXPECT_GT(files, 30u);
}

TEST(WriteScene, QuantizedStripFanMorphRoundTrip) {
  const auto bytes = test::quantized_strip_fan_glb();
  auto in = read_scene(bytes, {});
  ASSERT_TRUE(in) << in.error().message << " " << in.error().pointer;
  ASSERT_EQ(in->primitives.size(), 2u);
  EXPECT_EQ(in->primitives[0].mesh_data.triangles.size(), 3u);
  EXPECT_EQ(in->primitives[1].mesh_data.triangles.size(), 3u);
  const auto uvs = seamed_uvs(*in);
  auto written = write_scene(*in, uvs, {});
  ASSERT_TRUE(written) << written.error().message;
  auto back = read_scene(written->bytes, {});
  ASSERT_TRUE(back) << back.error().message << " " << back.error().pointer;
  expect_round_trip(*in, uvs, *written, *back);
  const auto& json = back->document->json;
  EXPECT_EQ(json["meshes"][0]["primitives"][0]["mode"], 4);
  EXPECT_EQ(json["meshes"][0]["primitives"][1]["mode"], 4);
  // Every bufferView stride is a multiple of 4 and every accessor offset a multiple of its component size.
  for (const auto& view : json["bufferViews"])
    if (view.contains("byteStride")) {
      EXPECT_EQ(view["byteStride"].get<int>() % 4, 0);
    }
  for (const auto& accessor : json["accessors"]) {
    if (!accessor.contains("bufferView")) continue;
    const auto& view = json["bufferViews"][accessor["bufferView"].get<std::size_t>()];
    const std::size_t offset = view.value("byteOffset", 0u) + accessor.value("byteOffset", 0u);
    EXPECT_EQ(offset % component_size(accessor["componentType"].get<int>()), 0u);
  }
}

TEST(WriteScene, OutputIsDeterministic) {
  UNFOLD_REQUIRE_CORPUS_FILE("assets/CesiumMilkTruck.glb");
  auto in = read_corpus("assets/CesiumMilkTruck.glb");
  ASSERT_TRUE(in);
  const auto uvs = seamed_uvs(*in);
  auto first = write_scene(*in, uvs, {});
  auto again = read_corpus("assets/CesiumMilkTruck.glb");
  ASSERT_TRUE(again);
  auto second = write_scene(*again, uvs, {});
  ASSERT_TRUE(first && second);
  EXPECT_EQ(first->bytes, second->bytes);
  EXPECT_EQ(first->bytes.size() % 4, 0u);
}

TEST(WriteScene, EmbeddedGltfReadsBackWithoutResolver) {
  UNFOLD_REQUIRE_CORPUS_FILE("assets/FlightHelmet/FlightHelmet.gltf");
  auto in = read_corpus("assets/FlightHelmet/FlightHelmet.gltf");
  ASSERT_TRUE(in) << in.error().message;
  const auto uvs = seamed_uvs(*in);
  WriteOptions options;
  options.container = OutputContainer::gltf_embedded;
  auto written = write_scene(*in, uvs, options);
  ASSERT_TRUE(written);
  ASSERT_FALSE(written->bytes.empty());
  EXPECT_EQ(written->bytes[0], '{');
  auto back = read_scene(written->bytes, {});
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->format, InputFormat::gltf);
  expect_round_trip(*in, uvs, *written, *back);
  // The external PNGs were embedded: no image keeps a uri.
  for (const auto& image : back->document->json["images"]) {
    EXPECT_FALSE(image.contains("uri"));
    EXPECT_TRUE(image.contains("bufferView"));
  }
}

TEST(WriteScene, UvSetAutoAppendsAndExplicitReplaces) {
  UNFOLD_REQUIRE_CORPUS_FILE("assets/MultiUVTest.glb");
  auto in = read_corpus("assets/MultiUVTest.glb");
  ASSERT_TRUE(in);
  ASSERT_EQ(in->primitives[0].uv_sets, 2);
  const auto uvs = seamed_uvs(*in);
  auto automatic = write_scene(*in, uvs, {});
  ASSERT_TRUE(automatic);
  EXPECT_EQ(automatic->primitives[0].uv_set, 2);
  auto back = read_scene(automatic->bytes, {});
  ASSERT_TRUE(back);
  EXPECT_EQ(back->primitives[0].uv_sets, 3);

  WriteOptions options;
  options.uv_set = 0;
  auto replaced = write_scene(*in, uvs, options);
  ASSERT_TRUE(replaced);
  EXPECT_EQ(replaced->primitives[0].uv_set, 0);
  auto back0 = read_scene(replaced->bytes, {});
  ASSERT_TRUE(back0);
  EXPECT_EQ(back0->primitives[0].uv_sets, 2);
  expect_round_trip(*in, uvs, *replaced, *back0);
}

TEST(WriteScene, VerticesSplitExactlyAtUvSeams) {
  UNFOLD_REQUIRE_CORPUS_FILE("synthetic/sphere_genus0.glb");
  auto in = read_corpus("synthetic/sphere_genus0.glb");
  ASSERT_TRUE(in);
  const auto& mesh = in->primitives[0].mesh_data;
  std::set<VertexIndex> referenced;
  for (const auto& t : mesh.triangles) referenced.insert(t.begin(), t.end());
  // One UV per vertex: no splits.
  PrimitiveUv per_vertex, per_corner;
  for (const auto& t : mesh.triangles)
    for (auto v : t) {
      per_vertex.corner_uv.emplace_back(mesh.positions[v].x(), mesh.positions[v].y());
      per_corner.corner_uv.emplace_back(static_cast<double>(per_corner.corner_uv.size()), 0.0);
    }
  auto unsplit = write_scene(*in, std::vector<PrimitiveUv>{per_vertex}, {});
  ASSERT_TRUE(unsplit);
  EXPECT_EQ(unsplit->primitives[0].vertices_in, mesh.positions.size());
  EXPECT_EQ(unsplit->primitives[0].vertices_out, referenced.size());
  // A distinct UV per corner: every corner is its own vertex.
  auto split = write_scene(*in, std::vector<PrimitiveUv>{per_corner}, {});
  ASSERT_TRUE(split);
  EXPECT_EQ(split->primitives[0].vertices_out, mesh.triangles.size() * 3);
}

// A new vertex per distinct (vertex, float32 UV), numbered in the order the corners first use them: UVs
// that round to the same float share a vertex, and the written triangles use each new index first in order.
TEST(WriteScene, SplitVerticesComeInFirstSeenCornerOrder) {
  UNFOLD_REQUIRE_CORPUS_FILE("synthetic/sphere_genus0.glb");
  auto in = read_corpus("synthetic/sphere_genus0.glb");
  ASSERT_TRUE(in);
  const auto& mesh = in->primitives[0].mesh_data;
  PrimitiveUv uv;
  std::set<std::tuple<VertexIndex, double, double>> as_doubles;
  std::set<std::tuple<VertexIndex, float, float>> distinct;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (auto v : mesh.triangles[t]) {
      // three UVs per vertex by triangle, the third a hair off the first (the same float)
      const double u = 0.5 + 0.1 * (t % 3 == 1) + (t % 3 == 2 ? 1e-12 : 0.0), w = 1e-3 * v;
      uv.corner_uv.emplace_back(u, w);
      as_doubles.insert({v, u, w});
      distinct.insert({v, static_cast<float>(u), static_cast<float>(w)});
    }
  ASSERT_LT(distinct.size(), as_doubles.size());  // some hair-off UVs are there to merge
  auto written = write_scene(*in, std::vector<PrimitiveUv>{uv}, {});
  ASSERT_TRUE(written);
  EXPECT_EQ(written->primitives[0].vertices_out, distinct.size());
  auto back = read_scene(written->bytes, {});
  ASSERT_TRUE(back);
  expect_round_trip(*in, std::vector<PrimitiveUv>{uv}, *written, *back);
  std::int64_t next = 0;  // the index a corner that uses a vertex first must have
  for (const auto& t : back->primitives[0].mesh_data.triangles)
    for (auto v : t) {
      ASSERT_LE(static_cast<std::int64_t>(v), next);
      if (v == next) ++next;
    }
  EXPECT_EQ(next, static_cast<std::int64_t>(distinct.size()));
}

TEST(WriteScene, RejectsMismatchedUvs) {
  UNFOLD_REQUIRE_CORPUS_FILE("assets/Duck.glb");
  auto in = read_corpus("assets/Duck.glb");
  ASSERT_TRUE(in);
  auto uvs = seamed_uvs(*in);
  auto none = write_scene(*in, {}, {});
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error().code, Errc::invalid_argument);
  uvs[0].corner_uv.pop_back();
  auto short_uvs = write_scene(*in, uvs, {});
  ASSERT_FALSE(short_uvs);
  EXPECT_EQ(short_uvs.error().code, Errc::invalid_argument);
  uvs = seamed_uvs(*in);
  uvs[0].corner_uv[7].x() = std::numeric_limits<double>::quiet_NaN();
  auto nan_uvs = write_scene(*in, uvs, {});
  ASSERT_FALSE(nan_uvs);
  EXPECT_EQ(nan_uvs.error().code, Errc::invalid_argument);
}

//! Runs uvjudge on `output` against `original` and returns its JSON report (null on failure).
nlohmann::json run_uvjudge(const std::filesystem::path& judge, const std::filesystem::path& output,
                           const std::filesystem::path& original) {
  const std::string command = "node '" + judge.string() + "' '" + output.string() + "' --original '" +
                              original.string() + "' --json - 2>/dev/null";
  std::string text;
  if (FILE* pipe = popen(command.c_str(), "r")) {
    char chunk[4096];
    std::size_t n = 0;
    while ((n = fread(chunk, 1, sizeof chunk, pipe)) > 0) text.append(chunk, n);
    pclose(pipe);
  }
  return nlohmann::json::parse(text, nullptr, false);
}

TEST(WriteScene, UvjudgeValidatesAndFindsEverythingPreserved) {
  const auto judge = corpus::uvjudge();
  if (!judge) GTEST_SKIP() << "node or uvjudge not available";
  const auto quantized = std::filesystem::temp_directory_path() / "unfold_io_test_quantized_input.glb";
  {
    const auto bytes = test::quantized_strip_fan_glb();
    std::ofstream(quantized, std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  }
  std::vector<std::filesystem::path> inputs = {quantized};
  for (const char* rel :
       {"draco/CesiumMan_draco.glb", "assets/MorphStressTest.gltf", "synthetic/strip_and_fan.glb"})
    if (corpus::root() && std::filesystem::exists(*corpus::root() / rel))
      inputs.push_back(*corpus::root() / rel);
  for (const auto& input : inputs) {
    SCOPED_TRACE(input.string());
    ReadOptions read;
    read.resolver = test::directory_resolver(input.parent_path());
    auto in = read_scene(corpus::read_file(input), read);
    ASSERT_TRUE(in);
    auto written = write_scene(*in, seamed_uvs(*in), {});
    ASSERT_TRUE(written);
    const auto output =
        std::filesystem::temp_directory_path() / ("unfold_io_test_" + input.stem().string() + "_out.glb");
    std::ofstream(output, std::ios::binary)
        .write(reinterpret_cast<const char*>(written->bytes.data()),
               static_cast<std::streamsize>(written->bytes.size()));
    const auto report = run_uvjudge(*judge, output, input);
    std::filesystem::remove(output);
    ASSERT_TRUE(report.is_object()) << "uvjudge gave no JSON";
    ASSERT_TRUE(report["validation"].is_object());
    EXPECT_EQ(report["validation"].value("numErrors", -1), 0) << report["validation"].dump();
    ASSERT_TRUE(report["preservation"].is_object());
    EXPECT_EQ(report["preservation"].value("preserved", false), true)
        << report["preservation"]["totals"].dump();
  }
}

}  // namespace
}  // namespace unfold
