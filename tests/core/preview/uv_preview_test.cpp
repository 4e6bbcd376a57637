// The UV preview: charts from connectivity, pixels inside a known UV triangle take its chart's colour and
// pixels outside stay background, distinct charts get distinct colours, outlines sit on chart boundaries
// only, and the PNG decodes back to the same pixels.
#include "preview/uv_preview.h"

#include <gtest/gtest.h>

#include <set>

#include "io/scene.h"
#include "preview/png_encode.h"
#include "preview/uv_layout.h"
#include "support/corpus.h"
#include "support/fixtures.h"

#define STB_IMAGE_IMPLEMENTATION
#define STB_IMAGE_STATIC
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#include <stb_image.h>
#pragma GCC diagnostic pop

namespace unfold {
namespace {

using Eigen::Vector2d;

//! Two triangles with no shared vertex: one in the top-left quarter, one in the bottom-right.
PreviewLayout two_islands() {
  TriangleMesh mesh;
  for (int i = 0; i < 6; ++i) mesh.positions.emplace_back(i, 0, 0);
  mesh.triangles = {{0, 1, 2}, {3, 4, 5}};
  return preview_layout_from_corners(
      mesh, {Vector2d(0.05, 0.05), Vector2d(0.45, 0.05), Vector2d(0.05, 0.45), Vector2d(0.95, 0.95),
             Vector2d(0.55, 0.95), Vector2d(0.95, 0.55)});
}

//! A unit square of two triangles sharing the diagonal (0-2); `seam`: the second triangle's copy of the
//! diagonal is shifted in UV, as at a seam.
PreviewLayout square(bool seam) {
  TriangleMesh mesh;
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  const Vector2d shift = seam ? Vector2d(-0.05, 0.05) : Vector2d(0, 0);
  return preview_layout_from_corners(
      mesh, {Vector2d(0.1, 0.1), Vector2d(0.9, 0.1), Vector2d(0.9, 0.9), Vector2d(0.1, 0.1) + shift,
             Vector2d(0.9, 0.9) + shift, Vector2d(0.1, 0.9) + shift});
}

Image draw(const PreviewLayout& layout, int size, bool outlines) {
  PreviewOptions options;
  options.size = size;
  if (!outlines) options.outline.a = 0;
  RunContext run;
  auto image = draw_uv_preview(layout, options, run);
  EXPECT_TRUE(image) << image.error().message;
  return image ? *image : Image{};
}

//! The pixel at UV (u, v).
Rgba at_uv(const Image& image, double u, double v) {
  return image.at(static_cast<int>(u * image.width), static_cast<int>(v * image.height));
}

TEST(PreviewLayout, ChartsFollowSharedEdgesWithEqualUvs) {
  EXPECT_EQ(two_islands().charts, 2u);
  const PreviewLayout joined = square(false);
  EXPECT_EQ(joined.charts, 1u);
  EXPECT_EQ(joined.chart, (std::vector<std::uint32_t>{0, 0}));
  const PreviewLayout split = square(true);
  EXPECT_EQ(split.charts, 2u);
  EXPECT_EQ(split.chart, (std::vector<std::uint32_t>{0, 1}));
}

TEST(UvPreview, FillsTrianglesWithTheirChartColourOnTheBackground) {
  const PreviewLayout layout = two_islands();
  const Image image = draw(layout, 100, /*outlines=*/false);
  const PreviewOptions defaults;
  ASSERT_EQ(image.width, 100);
  ASSERT_EQ(image.height, 100);
  // Inside each triangle (near its right-angle corner), its chart's colour; glTF puts v = 0 at the top.
  EXPECT_EQ(at_uv(image, 0.12, 0.12), chart_colour(layout.chart[0]));
  EXPECT_EQ(at_uv(image, 0.88, 0.88), chart_colour(layout.chart[1]));
  // Outside both (the other two quarters, and beyond each hypotenuse): background.
  EXPECT_EQ(at_uv(image, 0.9, 0.1), defaults.background);
  EXPECT_EQ(at_uv(image, 0.1, 0.9), defaults.background);
  EXPECT_EQ(at_uv(image, 0.4, 0.4), defaults.background);
  EXPECT_EQ(at_uv(image, 0.6, 0.6), defaults.background);
  EXPECT_NE(chart_colour(layout.chart[0]), chart_colour(layout.chart[1]));
  // Every painted pixel is one of the two colours: nothing else is drawn without outlines.
  std::set<std::tuple<int, int, int>> colours;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const Rgba c = image.at(x, y);
      colours.emplace(c.r, c.g, c.b);
    }
  EXPECT_EQ(colours.size(), 3u);
}

TEST(UvPreview, ChartColoursAreDistinctAndReadableOnTheBackground) {
  const PreviewOptions defaults;
  std::set<std::tuple<int, int, int>> seen;
  for (std::uint32_t chart = 0; chart < 64; ++chart) {
    const Rgba c = chart_colour(chart);
    seen.emplace(c.r, c.g, c.b);
    const int contrast = std::abs(c.r - defaults.background.r) + std::abs(c.g - defaults.background.g) +
                         std::abs(c.b - defaults.background.b);
    EXPECT_GT(contrast, 150) << "chart " << chart;
    EXPECT_NE(c, defaults.outline);
  }
  EXPECT_EQ(seen.size(), 64u);
}

TEST(UvPreview, OutlinesChartBoundariesButNotInnerEdges) {
  const PreviewOptions defaults;
  const Image joined = draw(square(false), 200, /*outlines=*/true);
  // The square's left edge (u = 0.1) is a boundary; the shared diagonal is not.
  EXPECT_EQ(joined.at(20, 100), defaults.outline);
  EXPECT_EQ(joined.at(100, 100), chart_colour(0));
  EXPECT_EQ(joined.at(101, 101), chart_colour(0));
  // At a seam both copies of the diagonal are boundaries of their charts.
  const Image split = draw(square(true), 200, /*outlines=*/true);
  int outlined = 0;
  for (int i = 40; i < 160; ++i) outlined += split.at(i, i) == defaults.outline ? 1 : 0;
  EXPECT_GT(outlined, 100);
}

TEST(UvPreview, IsDeterministicAndRejectsBadInput) {
  const Image a = draw(two_islands(), 64, true);
  const Image b = draw(two_islands(), 64, true);
  EXPECT_EQ(a.rgba, b.rgba);
  PreviewOptions options;
  options.size = 0;
  RunContext run;
  EXPECT_FALSE(draw_uv_preview(two_islands(), options, run));
  PreviewLayout broken = two_islands();
  broken.corner_uv.pop_back();
  EXPECT_FALSE(draw_uv_preview(broken, PreviewOptions{}, run));
  RunContext cancelled;
  cancelled.cancel();
  const auto stopped = draw_uv_preview(two_islands(), PreviewOptions{}, cancelled);
  ASSERT_FALSE(stopped);
  EXPECT_EQ(stopped.error().code, Errc::cancelled);
}

TEST(PngEncode, DecodesBackToTheSamePixels) {
  const Image image = draw(two_islands(), 48, true);
  auto png = encode_png(image);
  ASSERT_TRUE(png) << png.error().message;
  ASSERT_GT(png->size(), 8u);
  EXPECT_EQ(std::string(png->begin() + 1, png->begin() + 4), "PNG");
  int w = 0, h = 0, channels = 0;
  unsigned char* pixels =
      stbi_load_from_memory(png->data(), static_cast<int>(png->size()), &w, &h, &channels, 4);
  ASSERT_NE(pixels, nullptr);
  EXPECT_EQ(w, 48);
  EXPECT_EQ(h, 48);
  EXPECT_TRUE(std::equal(image.rgba.begin(), image.rgba.end(), pixels));
  stbi_image_free(pixels);
  EXPECT_FALSE(encode_png(Image{}));
}

TEST(PreviewLayout, ReadsTheUvSetOfARealFile) {
  UNFOLD_REQUIRE_CORPUS_FILE("synthetic/plane_with_uvs.glb");
  const auto bytes = corpus::read("synthetic/plane_with_uvs.glb");
  auto scene = read_scene(bytes, ReadOptions{});
  ASSERT_TRUE(scene) << scene.error().message;
  auto layout = preview_layout(*scene, PreviewLayoutOptions{{0}, -1});
  ASSERT_TRUE(layout) << layout.error().message;
  std::size_t triangles = 0;
  for (const ScenePrimitive& p : scene->primitives) triangles += p.mesh_data.triangles.size();
  EXPECT_EQ(layout->chart.size(), triangles);
  EXPECT_EQ(layout->corner_uv.size(), 3 * triangles);
  EXPECT_GE(layout->charts, 1u);
  EXPECT_EQ(preview_layout(*scene, PreviewLayoutOptions{{5}, -1}).error().code,
            Errc::unprocessable);  // no TEXCOORD_5
  const int count = static_cast<int>(scene->primitives.size());
  EXPECT_EQ(preview_layout(*scene, PreviewLayoutOptions{{}, count}).error().code, Errc::invalid_argument);
  auto first = preview_layout(*scene, PreviewLayoutOptions{{}, 0});  // the highest set of primitive 0 only
  ASSERT_TRUE(first) << first.error().message;
  EXPECT_EQ(first->chart.size(), scene->primitives[0].mesh_data.triangles.size());
  // The picture of it has painted pixels.
  RunContext run;
  auto image = draw_uv_preview(*layout, PreviewOptions{64}, run);
  ASSERT_TRUE(image);
  int painted = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) painted += image->at(x, y) == PreviewOptions{}.background ? 0 : 1;
  EXPECT_GT(painted, 64);
}

}  // namespace
}  // namespace unfold
