//! Malformed, hostile and unsupported inputs: each gives the right Errc (and pointer), none crashes.

#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <random>

#include "io/scene.h"
#include "support/corpus.h"
#include "test_gltf.h"

namespace unfold {
namespace {

using nlohmann::json;

//! A valid one-triangle GLB to damage.
json triangle(test::Blob& blob, std::vector<float> positions = {0, 0, 0, 1, 0, 0, 0, 1, 0}) {
  return test::one_primitive(3, 4, 5123, 3, blob, positions, {0, 1, 2});
}

Error expect_error(const std::vector<std::uint8_t>& bytes, Errc code) {
  auto scene = read_scene(bytes, {});
  EXPECT_FALSE(scene.has_value());
  if (scene) return {};
  EXPECT_EQ(scene.error().code, code) << errc_name(scene.error().code) << ": " << scene.error().message;
  EXPECT_FALSE(scene.error().message.empty());
  return scene.error();
}

TEST(MalformedInput, TheValidBaselineReads) {
  test::Blob blob;
  auto scene = read_scene(test::make_glb(triangle(blob), blob), {});
  ASSERT_TRUE(scene) << scene.error().message;
  EXPECT_EQ(scene->primitives.at(0).mesh_data.triangles.size(), 1u);
}

TEST(MalformedInput, EmptyBytes) { expect_error({}, Errc::malformed_input); }

TEST(MalformedInput, RandomBytes) {
  std::mt19937 rng(1234);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<std::uint8_t> bytes(1 + rng() % 4096);
    for (auto& b : bytes) b = static_cast<std::uint8_t>(rng());
    if (bytes[0] == '{' || bytes[0] == 'g' || bytes[0] == 'D') bytes[0] = 'x';
    expect_error(bytes, Errc::malformed_input);
  }
}

TEST(MalformedInput, TruncatedGlb) {
  UNFOLD_REQUIRE_CORPUS_FILE("assets/Duck.glb");
  const auto duck = corpus::read("assets/Duck.glb");
  for (std::size_t size :
       {std::size_t{5}, std::size_t{12}, std::size_t{30}, duck.size() / 2, duck.size() - 1}) {
    SCOPED_TRACE(size);
    expect_error(std::vector<std::uint8_t>(duck.begin(), duck.begin() + static_cast<std::ptrdiff_t>(size)),
                 Errc::malformed_input);
  }
}

TEST(MalformedInput, GlbHeaderLengthLies) {
  test::Blob blob;
  auto bytes = test::make_glb(triangle(blob), blob);
  const std::uint32_t lie = static_cast<std::uint32_t>(bytes.size() + 100);
  std::memcpy(bytes.data() + 8, &lie, 4);
  expect_error(bytes, Errc::malformed_input);
}

TEST(MalformedInput, ChunkLengthLies) {
  test::Blob blob;
  auto bytes = test::make_glb(triangle(blob), blob);
  const std::uint32_t lie = 0x7FFFFFF0u;
  std::memcpy(bytes.data() + 12, &lie, 4);
  expect_error(bytes, Errc::malformed_input);
}

TEST(MalformedInput, BufferByteLengthExceedsBinChunk) {
  test::Blob blob;
  auto gltf = triangle(blob);
  gltf["buffers"] = json::array({{{"byteLength", blob.bytes.size() + 1000}}});  // kept by make_glb
  const auto error = expect_error(test::make_glb(gltf, blob), Errc::malformed_input);
  EXPECT_EQ(error.pointer, "/buffers/0/byteLength");
}

TEST(MalformedInput, BadAccessorIndex) {
  test::Blob blob;
  auto gltf = triangle(blob);
  gltf["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 99;
  const auto error = expect_error(test::make_glb(gltf, blob), Errc::malformed_input);
  EXPECT_EQ(error.pointer, "/accessors/99");
}

TEST(MalformedInput, BadBufferViewIndex) {
  test::Blob blob;
  auto gltf = triangle(blob);
  gltf["accessors"][0]["bufferView"] = 7;
  const auto error = expect_error(test::make_glb(gltf, blob), Errc::malformed_input);
  EXPECT_EQ(error.pointer, "/bufferViews/7");
}

TEST(MalformedInput, AccessorCountBeyondBuffer) {
  test::Blob blob;
  auto gltf = triangle(blob);
  gltf["accessors"][0]["count"] = 1'000'000;  // declared far beyond the 36-byte view
  const auto error = expect_error(test::make_glb(gltf, blob), Errc::malformed_input);
  EXPECT_EQ(error.pointer, "/accessors/0");
}

TEST(MalformedInput, AccessorCountAboveLimitIsTooLarge) {
  test::Blob blob;
  auto gltf = triangle(blob);
  gltf["accessors"][0]["count"] = 4'000'000'000LL;
  ReadOptions options;
  auto scene = read_scene(test::make_glb(gltf, blob), options);
  ASSERT_FALSE(scene);
  EXPECT_EQ(scene.error().code, Errc::too_large);
}

TEST(MalformedInput, IndexOutOfRange) {
  test::Blob blob;
  auto gltf = test::one_primitive(3, 4, 5123, 3, blob, {0, 0, 0, 1, 0, 0, 0, 1, 0}, {0, 1, 3});
  const auto error = expect_error(test::make_glb(gltf, blob), Errc::malformed_input);
  EXPECT_EQ(error.pointer, "/meshes/0/primitives/0/indices");
}

TEST(MalformedInput, NanPositionIsUnprocessable) {
  test::Blob blob;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  auto gltf = triangle(blob, {0, 0, 0, nan, 0, 0, 0, 1, 0});
  const auto error = expect_error(test::make_glb(gltf, blob), Errc::unprocessable);
  EXPECT_EQ(error.pointer, "/meshes/0/primitives/0/attributes/POSITION");
}

TEST(MalformedInput, InfinitePositionIsUnprocessable) {
  test::Blob blob;
  auto gltf = triangle(blob, {0, 0, 0, std::numeric_limits<float>::infinity(), 0, 0, 0, 1, 0});
  expect_error(test::make_glb(gltf, blob), Errc::unprocessable);
}

TEST(MalformedInput, UnknownRequiredExtension) {
  test::Blob blob;
  auto gltf = triangle(blob);
  gltf["extensionsUsed"] = {"EXT_meshopt_compression"};
  gltf["extensionsRequired"] = {"EXT_meshopt_compression"};
  const auto error = expect_error(test::make_glb(gltf, blob), Errc::unsupported);
  EXPECT_EQ(error.pointer, "/extensionsRequired/0");
}

TEST(MalformedInput, NoTrianglesIsUnprocessable) {
  test::Blob blob;
  auto gltf = triangle(blob);
  gltf["meshes"][0]["primitives"][0]["mode"] = 0;  // POINTS
  expect_error(test::make_glb(gltf, blob), Errc::unprocessable);
}

TEST(MalformedInput, BrokenJson) {
  const std::string text = R"({"asset": {"version": "2.0"}, "meshes": [)";
  expect_error(std::vector<std::uint8_t>(text.begin(), text.end()), Errc::malformed_input);
}

TEST(MalformedInput, WrongJsonTypes) {
  for (
      const std::string text :
      {R"({"asset": {"version": "2.0"}, "meshes": 3})",
       R"({"asset": {"version": "2.0"}, "meshes": [{"primitives": [{"attributes": 5}]}]})",
       R"({"asset": {"version": "2.0"}, "meshes": [{"primitives": [{"attributes": {"POSITION": -1}}]}]})",
       R"({"asset": {"version": "2.0"}, "accessors": [{"count": "x"}], "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}]})",
       R"({"asset": {"version": 2}})"}) {
    SCOPED_TRACE(text);
    expect_error(std::vector<std::uint8_t>(text.begin(), text.end()), Errc::malformed_input);
  }
}

TEST(MalformedInput, TruncatedDraco) {
  UNFOLD_REQUIRE_CORPUS_FILE("draco/car.drc");
  const auto car = corpus::read("draco/car.drc");
  for (std::size_t size : {std::size_t{5}, std::size_t{20}, car.size() / 3}) {
    auto scene = read_scene(
        std::vector<std::uint8_t>(car.begin(), car.begin() + static_cast<std::ptrdiff_t>(size)), {});
    EXPECT_FALSE(scene.has_value()) << size;
  }
}

// Flipped bytes anywhere in a real GLB: any result is fine as long as it is a value, not a crash.
TEST(MalformedInput, ByteFlipsNeverCrash) {
  UNFOLD_REQUIRE_CORPUS_FILE("synthetic/strip_and_fan.glb");
  const auto original = corpus::read("synthetic/strip_and_fan.glb");
  std::mt19937 rng(42);
  int errors = 0;
  for (int trial = 0; trial < 300; ++trial) {
    auto bytes = original;
    const std::size_t flips = 1 + rng() % 4;
    for (std::size_t f = 0; f < flips; ++f) {
      // Bias towards the header and JSON, where lengths and indices live.
      const std::size_t at =
          (trial % 2 ? rng() % std::min<std::size_t>(bytes.size(), 1200) : rng() % bytes.size());
      bytes[at] = static_cast<std::uint8_t>(rng());
    }
    auto scene = read_scene(bytes, {});
    if (!scene) ++errors;
  }
  EXPECT_GT(errors, 0);
}

}  // namespace
}  // namespace unfold

namespace unfold {
namespace {

// Found by tests/fuzz (fuzz_draco): a .drc whose attribute has Draco's boolean data type made the decoder
// read arbitrary bytes as `bool` (undefined behaviour under UBSan). glTF has no boolean attributes.
TEST(MalformedInput, DracoBooleanAttributeIsAnError) {
  const auto bytes = corpus::read_file(std::filesystem::path(UNFOLD_FUZZ_REGRESSIONS) / "draco_bool_attribute.drc");
  ASSERT_FALSE(bytes.empty());
  const Error error = expect_error(bytes, Errc::malformed_input);
  EXPECT_NE(error.message.find("data type"), std::string::npos) << error.message;
}

}  // namespace
}  // namespace unfold
