#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "metrics/metrics.h"
#include "support/fixtures.h"

namespace unfold {
namespace {

std::vector<Eigen::Vector2d> identity_uv(const TriangleMesh& mesh) {
  std::vector<Eigen::Vector2d> uv;
  for (const auto& p : mesh.positions) uv.emplace_back(p.x(), p.y());
  return uv;
}

ChartGate gate(const TriangleMesh& mesh, const std::vector<Eigen::Vector2d>& uv) {
  return check_chart(mesh.positions, mesh.triangles, uv);
}

TEST(ChartGate, CleanChartPasses) {
  const auto mesh = fixtures::grid_plane(10, 10);
  auto uv = identity_uv(mesh);
  for (auto& p : uv) p *= 3.0;  // uniform scale: L2 is normalised, still 1
  const auto g = gate(mesh, uv);
  EXPECT_TRUE(g.passed());
  EXPECT_EQ(g.flipped, 0u);
  EXPECT_EQ(g.degenerate, 0u);
  EXPECT_FALSE(g.self_overlap);
  EXPECT_NEAR(g.stretch_l2, 1.0, 1e-12);
}

TEST(ChartGate, AngleDistortionIsTheSingularValueRatio) {
  // u stretched by 2: every triangle's Jacobian has singular values 2 and 1, so qc = 2 exactly, and a
  // uniform scale on top changes nothing (qc is scale-free)
  const auto mesh = fixtures::grid_plane(6, 6);
  auto uv = identity_uv(mesh);
  for (auto& p : uv) p = Eigen::Vector2d(2.0 * p.x(), p.y()) * 0.7;
  const auto g = gate(mesh, uv);
  EXPECT_TRUE(g.passed());
  EXPECT_NEAR(g.qc_mean, 2.0, 1e-12);
  EXPECT_NEAR(gate(mesh, identity_uv(mesh)).qc_mean, 1.0, 1e-12);
}

TEST(ChartGate, MirroredChartHasNoFlips) {
  // a whole chart with clockwise UVs is consistently oriented: the majority decides
  const auto mesh = fixtures::grid_plane(4, 4);
  auto uv = identity_uv(mesh);
  for (auto& p : uv) p.x() = -p.x();
  EXPECT_TRUE(gate(mesh, uv).passed());
}

TEST(ChartGate, FoldIsDetected) {
  // an interior vertex of a 4x4 grid pushed past its neighbours folds the triangles around it
  const auto mesh = fixtures::grid_plane(4, 4);
  auto uv = identity_uv(mesh);
  std::size_t centre = 0;
  for (std::size_t v = 0; v < mesh.positions.size(); ++v)
    if ((mesh.positions[v] - Eigen::Vector3d(0.5, 0.5, 0)).norm() < 1e-9) centre = v;
  uv[centre] += Eigen::Vector2d(0.4, 0.1);
  const auto g = gate(mesh, uv);
  EXPECT_FALSE(g.passed());
  EXPECT_GT(g.flipped, 0u);
  EXPECT_TRUE(g.self_overlap);
  EXPECT_GT(g.stretch_l2, 1.0);
}

TEST(ChartGate, OverlapWithoutFlipsIsDetected) {
  // a strip wound 1.25 times around an annulus overlaps itself while every triangle keeps its orientation
  const auto mesh = fixtures::grid_plane(40, 2, 1.0, 1.0);
  std::vector<Eigen::Vector2d> uv;
  for (const auto& p : mesh.positions) {
    const double theta = 2.5 * std::numbers::pi * p.x(), r = 1.0 + 0.5 * p.y() + 0.1 * p.x();
    uv.emplace_back(r * std::cos(theta), r * std::sin(theta));
  }
  const auto g = gate(mesh, uv);
  EXPECT_EQ(g.flipped, 0u);
  EXPECT_TRUE(g.self_overlap);
  EXPECT_FALSE(g.passed());
}

TEST(ChartGate, DegenerateTriangleIsCounted) {
  const auto mesh = fixtures::grid_plane(3, 3);
  auto uv = identity_uv(mesh);
  // collapse a boundary corner vertex onto its neighbour along the bottom edge
  std::size_t corner = 0, next = 0;
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    if (mesh.positions[v].norm() < 1e-9) corner = v;
    if ((mesh.positions[v] - Eigen::Vector3d(1.0 / 3, 0, 0)).norm() < 1e-9) next = v;
  }
  uv[corner] = uv[next];
  const auto g = gate(mesh, uv);
  EXPECT_GE(g.degenerate, 1u);
  EXPECT_FALSE(g.passed());
}

TEST(ChartGate, MillionTriangleChart) {
  const auto mesh = fixtures::grid_plane(500, 1000, 1.0, 2.0);
  ASSERT_EQ(mesh.triangles.size(), 1'000'000u);
  auto uv = identity_uv(mesh);
  EXPECT_TRUE(gate(mesh, uv).passed());
  uv[mesh.positions.size() / 2] += Eigen::Vector2d(0.01, 0.0);  // 5 grid cells across: a fold
  const auto g = gate(mesh, uv);
  EXPECT_TRUE(g.self_overlap);
  EXPECT_GT(g.flipped, 0u);
}

}  // namespace
}  // namespace unfold
