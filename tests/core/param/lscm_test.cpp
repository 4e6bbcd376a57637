// LSCM against analytic invariants: planar charts map by a similarity, developable charts unroll isometrically,
// a hemisphere maps without flips, and the solution minimizes an independently computed conformal energy.
#include "param/lscm.h"

#include <cmath>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <limits>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <gtest/gtest.h>

#include "support/fixtures.h"

namespace unfold {
namespace {

Chart to_chart(const TriangleMesh& mesh) {
  Chart c;
  c.positions = mesh.positions;
  c.triangles = mesh.triangles;
  for (VertexIndex v = 0; v < mesh.positions.size(); ++v) c.to_mesh_vertex.push_back(v);
  for (FaceIndex f = 0; f < mesh.triangles.size(); ++f) c.to_mesh_face.push_back(f);
  return c;
}

//! A deterministic value in [-1, 1) from an integer (splitmix64).
double hash_unit(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  x ^= x >> 31;
  return static_cast<double>(x >> 11) / 4503599627370496.0 - 1.0;
}

//! grid_plane with interior vertices moved by up to 20 % of a cell (still a valid, unflipped triangulation).
TriangleMesh jittered_plane(int n, int m) {
  TriangleMesh mesh = fixtures::grid_plane(n, m, 2.0, 1.0);
  const double dx = 2.0 / n, dy = 1.0 / m;
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    Eigen::Vector3d& p = mesh.positions[v];
    const bool boundary = p.x() < 1e-12 || p.x() > 2.0 - 1e-12 || p.y() < 1e-12 || p.y() > 1.0 - 1e-12;
    if (boundary) continue;
    p.x() += 0.2 * dx * hash_unit(2 * v);
    p.y() += 0.2 * dy * hash_unit(2 * v + 1);
  }
  return mesh;
}

double signed_area(const std::vector<Eigen::Vector2d>& uv, const Triangle& t) {
  const Eigen::Vector2d a = uv[t[1]] - uv[t[0]], b = uv[t[2]] - uv[t[0]];
  return 0.5 * (a.x() * b.y() - a.y() * b.x());
}

double area3(const Chart& c, const Triangle& t) {
  return 0.5 * (c.positions[t[1]] - c.positions[t[0]]).cross(c.positions[t[2]] - c.positions[t[0]]).norm();
}

//! Sander's L2 stretch with the UVs normalised so that the UV area equals the 3D area (uvjudge's definition).
double l2_stretch(const Chart& c, const std::vector<Eigen::Vector2d>& uv) {
  double sum_a2 = 0.0, sum_a3 = 0.0, sum = 0.0;
  for (const Triangle& t : c.triangles) {
    const Eigen::Vector2d &q1 = uv[t[0]], &q2 = uv[t[1]], &q3 = uv[t[2]];
    const Eigen::Vector3d &p1 = c.positions[t[0]], &p2 = c.positions[t[1]], &p3 = c.positions[t[2]];
    const double a2 = signed_area(uv, t);
    const double a3 = area3(c, t);
    const Eigen::Vector3d ss = (p1 * (q2.y() - q3.y()) + p2 * (q3.y() - q1.y()) + p3 * (q1.y() - q2.y())) / (2 * a2);
    const Eigen::Vector3d st = (p1 * (q3.x() - q2.x()) + p2 * (q1.x() - q3.x()) + p3 * (q2.x() - q1.x())) / (2 * a2);
    const double a = ss.dot(ss), b = ss.dot(st), cc = st.dot(st);
    const double big2 = 0.5 * (a + cc + std::sqrt((a - cc) * (a - cc) + 4 * b * b));
    const double small = (a3 / std::abs(a2)) / std::sqrt(big2);
    sum += 0.5 * (big2 + small * small) * a3;
    sum_a2 += std::abs(a2);
    sum_a3 += a3;
  }
  // Scaling the UVs by k scales Gamma and gamma by 1/k: normalise to sum_a2 == sum_a3.
  return std::sqrt(sum / sum_a3 * (sum_a2 / sum_a3));
}

//! Conformal energy from the Cauchy-Riemann residual in each triangle's own orthonormal frame.
double conformal_energy(const Chart& c, const std::vector<Eigen::Vector2d>& uv) {
  double e = 0.0;
  for (const Triangle& t : c.triangles) {
    const Eigen::Vector3d e1 = c.positions[t[1]] - c.positions[t[0]], e2 = c.positions[t[2]] - c.positions[t[0]];
    const Eigen::Vector3d x = e1.normalized(), y = e1.cross(e2).cross(e1).normalized();
    Eigen::Matrix2d local;  // columns: the edges in the frame
    local << e1.dot(x), e2.dot(x), e1.dot(y), e2.dot(y);
    Eigen::Matrix2d image;
    image.col(0) = uv[t[1]] - uv[t[0]];
    image.col(1) = uv[t[2]] - uv[t[0]];
    const Eigen::Matrix2d j = image * local.inverse();  // [u_x u_y; v_x v_y]
    const double r1 = j(0, 0) - j(1, 1), r2 = j(0, 1) + j(1, 0);
    e += area3(c, t) * 0.5 * (r1 * r1 + r2 * r2);
  }
  return e;
}

ChartUv run_lscm(const Chart& chart, LscmOptions options = {}) {
  RunContext run;
  auto uv = lscm(chart, options, run);
  EXPECT_TRUE(uv.has_value()) << (uv ? "" : uv.error().message);
  return uv ? *uv : ChartUv{};
}

//! Max relative deviation of UV edge lengths from `scale` times the 3D ones.
double edge_length_error(const Chart& c, const std::vector<Eigen::Vector2d>& uv, double scale) {
  double worst = 0.0;
  for (const Triangle& t : c.triangles)
    for (int k = 0; k < 3; ++k) {
      const VertexIndex i = t[k], j = t[(k + 1) % 3];
      const double l3 = (c.positions[i] - c.positions[j]).norm();
      const double l2 = (uv[i] - uv[j]).norm();
      worst = std::max(worst, std::abs(l2 - scale * l3) / (scale * l3));
    }
  return worst;
}

TEST(Lscm, PlanarGridMapsToItself) {
  const Chart chart = to_chart(fixtures::grid_plane(12, 8, 3.0, 1.0));
  const ChartUv uv = run_lscm(chart);
  ASSERT_EQ(uv.uv.size(), chart.positions.size());
  EXPECT_NEAR(l2_stretch(chart, uv.uv), 1.0, 1e-6);
  EXPECT_LT(edge_length_error(chart, uv.uv, 1.0), 1e-6);
  EXPECT_EQ(uv.iterations, 1);
  EXPECT_LT(uv.residual, 1e-10);
}

TEST(Lscm, JitteredPlaneIsASimilarity) {
  const Chart chart = to_chart(jittered_plane(20, 15));
  const ChartUv uv = run_lscm(chart);
  EXPECT_NEAR(l2_stretch(chart, uv.uv), 1.0, 1e-6);
  EXPECT_LT(edge_length_error(chart, uv.uv, 1.0), 1e-6);
  // Distances between far-apart vertices too, not only edges.
  for (VertexIndex i = 0; i < chart.positions.size(); i += 37)
    for (VertexIndex j = i + 1; j < chart.positions.size(); j += 53) {
      const double l3 = (chart.positions[i] - chart.positions[j]).norm();
      EXPECT_NEAR((uv.uv[i] - uv.uv[j]).norm(), l3, 1e-6 * l3);
    }
}

// The free-boundary system's condition number grows like (vertices per side)^4; iterative refinement with
// long-double residuals keeps a 45k-vertex chart exact far below what a single double solve reaches (~1e-7).
TEST(Lscm, LargePlanarChartStaysExact) {
  const Chart chart = to_chart(jittered_plane(300, 150));
  const ChartUv uv = run_lscm(chart);
  EXPECT_LT(edge_length_error(chart, uv.uv, 1.0), 1e-9);
  EXPECT_LT(uv.residual, 1e-12);
}

TEST(Lscm, WithoutAreaPreservationOnlyTheGlobalScaleIsFree) {
  const Chart chart = to_chart(jittered_plane(10, 10));
  const ChartUv uv = run_lscm(chart, LscmOptions{.preserve_area = false});
  const double scale = (uv.uv[1] - uv.uv[0]).norm() / (chart.positions[1] - chart.positions[0]).norm();
  ASSERT_GT(scale, 0.0);
  EXPECT_LT(edge_length_error(chart, uv.uv, scale), 1e-6);
}

TEST(Lscm, CylinderPatchUnrollsIsometrically) {
  const Chart chart = to_chart(fixtures::cylinder_patch(24, 10, 1.0, 2.5, 1.5));
  const ChartUv uv = run_lscm(chart);
  EXPECT_LT(edge_length_error(chart, uv.uv, 1.0), 1e-6);
  EXPECT_NEAR(l2_stretch(chart, uv.uv), 1.0, 1e-6);
}

TEST(Lscm, HemisphereHasNoFlippedTriangle) {
  const Chart chart = to_chart(fixtures::hemisphere(12, 32));
  const ChartUv uv = run_lscm(chart);
  ASSERT_EQ(uv.uv.size(), chart.positions.size());
  int flipped = 0;
  for (const Triangle& t : chart.triangles) flipped += signed_area(uv.uv, t) <= 0.0;
  EXPECT_EQ(flipped, 0);
  const double stretch = l2_stretch(chart, uv.uv);
  EXPECT_GT(stretch, 1.0);  // a sphere cannot be flattened without stretch
  EXPECT_LT(stretch, 2.0);
}

TEST(Lscm, PreserveAreaMatches3DArea) {
  const Chart chart = to_chart(fixtures::hemisphere(8, 20));
  const ChartUv uv = run_lscm(chart);
  double a2 = 0.0, a3 = 0.0;
  for (const Triangle& t : chart.triangles) a2 += std::abs(signed_area(uv.uv, t)), a3 += area3(chart, t);
  EXPECT_NEAR(a2, a3, 1e-9 * a3);
}

TEST(Lscm, SolutionMinimizesTheConformalEnergy) {
  const Chart chart = to_chart(fixtures::hemisphere(8, 20));
  const ChartUv uv = run_lscm(chart);
  const double e0 = conformal_energy(chart, uv.uv);
  EXPECT_GT(e0, 0.0);
  // Interior vertices are never pinned: moving one must raise the energy (first-order term vanishes).
  int tested = 0;
  for (VertexIndex v = 0; v < chart.positions.size(); v += 7) {
    if (std::abs(chart.positions[v].z()) < 1e-9) continue;  // equator = boundary
    for (const Eigen::Vector2d& d : {Eigen::Vector2d(1, 0), Eigen::Vector2d(0, 1), Eigen::Vector2d(-0.6, 0.8)}) {
      std::vector<Eigen::Vector2d> moved = uv.uv;
      moved[v] += 1e-3 * d;
      EXPECT_GT(conformal_energy(chart, moved), e0) << "vertex " << v;
    }
    ++tested;
  }
  EXPECT_GT(tested, 5);
}

TEST(Lscm, IsDeterministic) {
  const Chart chart = to_chart(fixtures::hemisphere(10, 24));
  const ChartUv a = run_lscm(chart), b = run_lscm(chart);
  ASSERT_EQ(a.uv.size(), b.uv.size());
  for (std::size_t i = 0; i < a.uv.size(); ++i) EXPECT_EQ(a.uv[i], b.uv[i]);
}

TEST(Lscm, SingleTriangleIsPlacedIsometrically) {
  Chart chart;
  chart.positions = {{0, 0, 0}, {1, 2, 0.5}, {-1, 1, 2}};
  chart.triangles = {{0, 1, 2}};
  const ChartUv uv = run_lscm(chart);
  ASSERT_EQ(uv.uv.size(), 3u);
  EXPECT_LT(edge_length_error(chart, uv.uv, 1.0), 1e-12);
  EXPECT_GT(signed_area(uv.uv, chart.triangles[0]), 0.0);
}

TEST(Lscm, UnusedVertexStaysInsideTheChart) {
  Chart chart = to_chart(fixtures::grid_plane(3, 3));
  chart.positions.push_back({50, 50, 50});
  const ChartUv uv = run_lscm(chart);
  ASSERT_EQ(uv.uv.size(), chart.positions.size());
  EXPECT_LT(uv.uv.back().norm(), 2.0);
  EXPECT_LT(edge_length_error(to_chart(fixtures::grid_plane(3, 3)), uv.uv, 1.0), 1e-6);
}

TEST(Lscm, NeedleTrianglesStayFinite) {
  TriangleMesh mesh = fixtures::grid_plane(6, 6);
  const std::size_t n = mesh.positions.size();
  mesh.positions.push_back((mesh.positions[0] + mesh.positions[1]) / 2);  // on the edge 0-1
  mesh.triangles.push_back({0, static_cast<VertexIndex>(n), 1});           // zero area, along the boundary
  const ChartUv uv = run_lscm(to_chart(mesh));
  for (const Eigen::Vector2d& p : uv.uv) EXPECT_TRUE(p.allFinite());
}

TEST(Lscm, RejectsBadCharts) {
  RunContext run;
  Chart empty;
  auto r = lscm(empty, {}, run);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::invalid_argument);

  Chart out_of_range = to_chart(fixtures::grid_plane(2, 2));
  out_of_range.triangles[0][1] = 99;
  r = lscm(out_of_range, {}, run);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::invalid_argument);

  Chart nan = to_chart(fixtures::grid_plane(2, 2));
  nan.positions[3].x() = std::numeric_limits<double>::quiet_NaN();
  r = lscm(nan, {}, run);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::unprocessable);

  Chart collapsed = to_chart(fixtures::grid_plane(2, 2));
  for (auto& p : collapsed.positions) p = Eigen::Vector3d(1, 1, 1);
  r = lscm(collapsed, {}, run);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::unprocessable);
}

TEST(Lscm, HonoursCancellation) {
  RunContext run;
  run.cancel();
  auto r = lscm(to_chart(fixtures::grid_plane(4, 4)), {}, run);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::cancelled);
}

// Not run by default: timing of a ~1M-triangle disc (run with --gtest_also_run_disabled_tests).
TEST(Lscm, DISABLED_MillionTriangleDisc) {
  const Chart chart = to_chart(jittered_plane(708, 708));
  const auto start = std::chrono::steady_clock::now();
  const ChartUv uv = run_lscm(chart);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("%zu triangles: %.2f s, residual %.3g\n", chart.triangles.size(), seconds, uv.residual);
  EXPECT_LT(edge_length_error(chart, uv.uv, 1.0), 1e-6);
}

}  // namespace
}  // namespace unfold
