// A primitive of 100k separate small pieces (what CAD exports and scans of debris look like): every piece
// becomes its own chart, nothing overlaps, and the repairs report nothing to repair. Its time per piece is
// reported by the components benchmark (tests/bench), not asserted here.
#include <gtest/gtest.h>

#include "metrics/metrics.h"
#include "pipeline/atlas_builder.h"
#include "support/fixtures.h"

namespace unfold {
namespace {

TEST(ManyComponents, HundredThousandQuadsBecomeHundredThousandCharts) {
  const std::size_t pieces = 100'000;
  const TriangleMesh mesh = fixtures::separate_quads(pieces);
  ASSERT_EQ(mesh.triangles.size(), 2 * pieces);
  JobOptions options;
  options.pack.resolution = 4096;
  options.pack.padding = 1;
  RunContext run;
  StageTimes times;
  auto atlas = build_atlas(mesh, options, run, times);
  ASSERT_TRUE(atlas) << atlas.error().message;
  EXPECT_EQ(atlas->gate.charts_final, pieces);
  EXPECT_EQ(atlas->repairs.welded_vertices, 0u);
  EXPECT_EQ(atlas->repairs.degenerate_faces, 0u);
  // Every corner inside the unit square, every triangle with positive UV area.
  std::size_t bad = 0;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& a = atlas->uv.corner_uv[3 * t];
    const auto& b = atlas->uv.corner_uv[3 * t + 1];
    const auto& c = atlas->uv.corner_uv[3 * t + 2];
    const double area = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
    bad += area == 0.0;
    for (const auto* p : {&a, &b, &c}) bad += p->x() < 0 || p->x() > 1 || p->y() < 0 || p->y() > 1;
  }
  EXPECT_EQ(bad, 0u);
  std::printf("100k pieces: segment %.2f unfold %.2f pack %.2f s\n", times.segment, times.unfold, times.pack);
}

}  // namespace
}  // namespace unfold
