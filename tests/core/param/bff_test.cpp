// Boundary first flattening against invariants that could fail: planar and developable charts come out
// isometric, a disk boundary lies on one circle, a rectangle has four right-angle corners and straight sides,
// prescribed exterior angles are met exactly and prescribed scale factors up to the closure change (whose
// form is checked), the angle distortion stays within 2 % of LSCM's on smooth patches, cones, cancellation
// and bad input.
#include "param/bff.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "metrics/metrics.h"
#include "param/bff_curve.h"
#include "param/chart_util.h"
#include "param/lscm.h"
#include "param/param.h"
#include "unfold_test_meshes.h"

namespace unfold {
namespace {

using namespace test_meshes;
constexpr double kPi = std::numbers::pi;

ChartUv run_bff(const Chart& chart, BffOptions options = {}) {
  RunContext run;
  auto uv = bff(chart, options, run);
  EXPECT_TRUE(uv.has_value()) << (uv ? "" : uv.error().message);
  return uv ? *uv : ChartUv{};
}

std::vector<VertexIndex> loop_of(const Chart& chart) {
  auto loop = param_detail::disc_boundary_loop(chart, "test");
  EXPECT_TRUE(loop);
  return loop ? *loop : std::vector<VertexIndex>{};
}

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

//! The turn of the UV boundary polygon at each loop vertex (from the incoming to the outgoing edge).
std::vector<double> uv_turns(const std::vector<VertexIndex>& loop, const std::vector<Eigen::Vector2d>& uv) {
  const std::size_t n = loop.size();
  std::vector<double> turn(n);
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Vector2d in = uv[loop[k]] - uv[loop[(k + n - 1) % n]],
                          out = uv[loop[(k + 1) % n]] - uv[loop[k]];
    turn[k] = std::atan2(cross2(in, out), in.dot(out));
  }
  return turn;
}

//! Cumulative 3D arc length at each loop vertex, and the total.
std::vector<double> arc_length(const Chart& chart, const std::vector<VertexIndex>& loop) {
  std::vector<double> s(loop.size() + 1, 0.0);
  for (std::size_t k = 0; k < loop.size(); ++k)
    s[k + 1] = s[k] + (chart.positions[loop[(k + 1) % loop.size()]] - chart.positions[loop[k]]).norm();
  return s;
}

//! A Gaussian bump on a flat square: a smooth terrain patch.
TriangleMesh gaussian_bump(int n, double height, double width) {
  TriangleMesh mesh = fixtures::grid_plane(n, n);
  for (Eigen::Vector3d& p : mesh.positions) {
    const double r2 = (p.x() - 0.5) * (p.x() - 0.5) + (p.y() - 0.5) * (p.y() - 0.5);
    p.z() = height * std::exp(-r2 / (width * width));
  }
  return mesh;
}

TEST(Bff, PlanarPatchMapsToItself) {
  const Chart chart = to_chart(jittered_plane(12, 8));
  const ChartUv uv = run_bff(chart, {.preserve_area = false});
  ASSERT_EQ(uv.uv.size(), chart.positions.size());
  EXPECT_EQ(count_flipped(chart, uv.uv), 0);
  EXPECT_NEAR(l2_stretch(chart, uv.uv), 1.0, 1e-6);
  EXPECT_LT(edge_length_error(chart, uv.uv), 1e-6);  // an isometry: the similarity has scale 1
  EXPECT_LT(uv.residual, 1e-10);
  const ChartUv scaled = run_bff(chart);
  EXPECT_NEAR(l2_stretch(chart, scaled.uv), 1.0, 1e-6);
}

TEST(Bff, CylinderPatchUnrollsIsometrically) {
  const Chart chart = to_chart(fixtures::cylinder_patch(24, 10, 1.0, 2.5, 1.5));
  const ChartUv uv = run_bff(chart, {.preserve_area = false});
  EXPECT_EQ(count_flipped(chart, uv.uv), 0);
  EXPECT_LT(edge_length_error(chart, uv.uv), 1e-6);
  EXPECT_NEAR(l2_stretch(chart, uv.uv), 1.0, 1e-6);
}

//! Variance of the distances to the least-squares circle (Kasa fit) over its squared radius.
double relative_radius_variance(const std::vector<Eigen::Vector2d>& points) {
  Eigen::MatrixXd a(points.size(), 3);
  Eigen::VectorXd b(points.size());
  for (std::size_t k = 0; k < points.size(); ++k) {
    a.row(k) << points[k].x(), points[k].y(), 1.0;
    b[k] = -points[k].squaredNorm();
  }
  const Eigen::Vector3d s = a.colPivHouseholderQr().solve(b);
  const Eigen::Vector2d centre(-0.5 * s[0], -0.5 * s[1]);
  double mean = 0.0, mean2 = 0.0;
  for (const Eigen::Vector2d& p : points) {
    const double r = (p - centre).norm();
    mean += r, mean2 += r * r;
  }
  mean /= points.size(), mean2 /= points.size();
  return (mean2 - mean * mean) / (mean * mean);
}

void expect_disk(const Chart& chart, const std::string& name, bool expect_no_flip) {
  const ChartUv uv = run_bff(chart, {.boundary = BffBoundary::disk});
  std::vector<Eigen::Vector2d> boundary;
  for (VertexIndex v : loop_of(chart)) boundary.push_back(uv.uv[v]);
  const double variance = relative_radius_variance(boundary);
  std::printf("%-24s disk: radius variance %.3g, flips %d, iterations %d, residual %.2g\n", name.c_str(),
              variance, count_flipped(chart, uv.uv), uv.iterations, uv.residual);
  EXPECT_LT(variance, 1e-10) << name;
  if (expect_no_flip) {
    EXPECT_EQ(count_flipped(chart, uv.uv), 0) << name;
  }
}

TEST(Bff, DiskBoundaryIsOneCircle) {
  expect_disk(to_chart(fixtures::hemisphere(16, 40)), "hemisphere(16,40)", true);
  expect_disk(to_chart(jittered_hemisphere(16, 40, 0.01)), "jittered_hemisphere", true);
  expect_disk(to_chart(gaussian_bump(30, 0.3, 0.2)), "gaussian_bump", true);
}

void expect_rectangle(const Chart& chart, const std::string& name) {
  const ChartUv uv = run_bff(chart, {.boundary = BffBoundary::rectangle});
  const std::vector<VertexIndex> loop = loop_of(chart);
  const std::vector<double> turn = uv_turns(loop, uv.uv);
  std::vector<std::size_t> corners;
  for (std::size_t k = 0; k < loop.size(); ++k)
    if (std::abs(turn[k]) > 1e-6) {
      corners.push_back(k);
      EXPECT_NEAR(turn[k], 0.5 * kPi, 1e-9) << name << " corner at " << k;
    }
  ASSERT_EQ(corners.size(), 4u) << name;
  // Every vertex between two corners on the segment joining them.
  for (std::size_t c = 0; c < 4; ++c) {
    const Eigen::Vector2d a = uv.uv[loop[corners[c]]], b = uv.uv[loop[corners[(c + 1) % 4]]];
    const double side = (b - a).norm();
    for (std::size_t k = (corners[c] + 1) % loop.size(); k != corners[(c + 1) % 4]; k = (k + 1) % loop.size())
      EXPECT_LT(std::abs(cross2(b - a, uv.uv[loop[k]] - a)) / side, 1e-9 * side) << name << " vertex " << k;
  }
  std::printf("%-24s rectangle: corners at loop %zu %zu %zu %zu, flips %d\n", name.c_str(), corners[0],
              corners[1], corners[2], corners[3], count_flipped(chart, uv.uv));
  EXPECT_EQ(count_flipped(chart, uv.uv), 0) << name;
}

TEST(Bff, RectangleHasFourRightAnglesAndStraightSides) {
  expect_rectangle(to_chart(fixtures::hemisphere(16, 40)), "hemisphere(16,40)");
  expect_rectangle(to_chart(gaussian_bump(30, 0.3, 0.2)), "gaussian_bump");
  expect_rectangle(to_chart(jittered_plane(12, 8)), "jittered_plane");
  // A planar rectangle keeps its own corners and so maps to itself.
  const Chart plane = to_chart(jittered_plane(12, 8));
  const ChartUv uv = run_bff(plane, {.boundary = BffBoundary::rectangle, .preserve_area = false});
  EXPECT_LT(edge_length_error(plane, uv.uv), 1e-6);
}

TEST(Bff, PrescribedExteriorAnglesAreReproduced) {
  const Chart chart = to_chart(jittered_hemisphere(14, 36, 0.01));
  const std::vector<VertexIndex> loop = loop_of(chart);
  const std::vector<double> s = arc_length(chart, loop);
  const double total = s.back();
  // Turns proportional to the dual boundary length, modulated, then normalized to sum to 2 pi.
  std::vector<double> target(loop.size());
  double sum = 0.0;
  for (std::size_t k = 0; k < loop.size(); ++k) {
    const double dual = 0.5 * (s[k + 1] - s[k] + (k == 0 ? total - s[loop.size() - 1] : s[k] - s[k - 1]));
    sum += target[k] = dual * (1.0 + 0.5 * std::sin(2.0 * kPi * 3.0 * s[k] / total));
  }
  BffBoundaryData data{.kind = BffData::exterior_angles,
                       .values = std::vector<double>(chart.positions.size(), 0.0)};
  for (std::size_t k = 0; k < loop.size(); ++k) data.values[loop[k]] = target[k] *= 2.0 * kPi / sum;
  RunContext run;
  auto uv = bff_with_boundary(chart, data, false, run);
  ASSERT_TRUE(uv) << uv.error().message;
  const std::vector<double> turn = uv_turns(loop, uv->uv);
  double worst = 0.0;
  for (std::size_t k = 0; k < loop.size(); ++k) worst = std::max(worst, std::abs(turn[k] - target[k]));
  std::printf("prescribed angles: worst turn error %.3g rad, flips %d\n", worst,
              count_flipped(chart, uv->uv));
  EXPECT_LT(worst, 1e-8);
  EXPECT_EQ(count_flipped(chart, uv->uv), 0);
  // A sum off by less than the tolerance is accepted, the excess spread evenly over the boundary.
  data.values[loop[0]] += 5e-7;
  auto nudged = bff_with_boundary(chart, data, false, run);
  ASSERT_TRUE(nudged) << nudged.error().message;
  const std::vector<double> nudged_turn = uv_turns(loop, nudged->uv);
  const double spread = 5e-7 / static_cast<double>(loop.size());
  EXPECT_NEAR(nudged_turn[0], target[0] + 5e-7 - spread, 1e-12);
  EXPECT_NEAR(nudged_turn[1], target[1] - spread, 1e-12);
}

TEST(Bff, PrescribedConstantScaleIsExactOnAPlanarPatch) {
  const Chart chart = to_chart(jittered_plane(12, 8));
  BffBoundaryData data{.kind = BffData::scale_factors,
                       .values = std::vector<double>(chart.positions.size(), 0.3)};
  RunContext run;
  auto uv = bff_with_boundary(chart, data, false, run);
  ASSERT_TRUE(uv) << uv.error().message;
  const std::vector<VertexIndex> loop = loop_of(chart);
  double worst = 0.0;
  for (std::size_t k = 0; k < loop.size(); ++k) {
    const VertexIndex i = loop[k], j = loop[(k + 1) % loop.size()];
    const double target = std::exp(0.3) * (chart.positions[i] - chart.positions[j]).norm();
    worst = std::max(worst, std::abs((uv->uv[i] - uv->uv[j]).norm() - target) / target);
  }
  EXPECT_LT(worst, 1e-8);
  EXPECT_LT(edge_length_error(chart, uv->uv, std::exp(0.3)), 1e-6);  // the whole patch, scaled by e^0.3
}

// With varying u the polygon does not close by itself: the lengths then differ from e^{(u_i+u_j)/2} l_ij by
// the paper's least change, l_ij (a cos phi + b sin phi) with phi the edge's direction; nothing else may
// differ.
TEST(Bff, PrescribedScaleFactorsAreMetUpToTheClosureChange) {
  const Chart chart = to_chart(jittered_hemisphere(14, 36, 0.01));
  const std::vector<VertexIndex> loop = loop_of(chart);
  const std::vector<double> s = arc_length(chart, loop);
  BffBoundaryData data{.kind = BffData::scale_factors,
                       .values = std::vector<double>(chart.positions.size(), 0.0)};
  for (std::size_t k = 0; k < loop.size(); ++k)
    data.values[loop[k]] = 0.2 * std::sin(2.0 * kPi * s[k] / s.back());
  RunContext run;
  auto uv = bff_with_boundary(chart, data, false, run);
  ASSERT_TRUE(uv) << uv.error().message;
  const std::size_t n = loop.size();
  Eigen::MatrixXd basis(n, 2);
  Eigen::VectorXd change(n), target(n);
  for (std::size_t k = 0; k < n; ++k) {
    const VertexIndex i = loop[k], j = loop[(k + 1) % n];
    const double l = (chart.positions[i] - chart.positions[j]).norm();
    target[k] = std::exp(0.5 * (data.values[i] + data.values[j])) * l;
    const Eigen::Vector2d e = uv->uv[j] - uv->uv[i];
    change[k] = e.norm() - target[k];
    basis.row(k) << l * e.x() / e.norm(), l * e.y() / e.norm();
  }
  const Eigen::Vector2d ab = basis.colPivHouseholderQr().solve(change);
  const double unexplained = (basis * ab - change).norm() / target.norm();
  const double relative_change = change.norm() / target.norm();
  std::printf("prescribed u: closure change %.3g of the lengths, unexplained %.3g\n", relative_change,
              unexplained);
  EXPECT_LT(unexplained, 1e-8);
  EXPECT_LT(relative_change, 0.02);
  EXPECT_EQ(count_flipped(chart, uv->uv), 0);
}

TEST(Bff, ClosedCurveMeetsAnglesAndCloses) {
  // A square's turns with uneven target lengths: the closure must make opposite sides equal.
  const std::vector<double> turns = {0.5 * kPi, 0.0, 0.5 * kPi, 0.5 * kPi, 0.0, 0.5 * kPi};
  const std::vector<double> target = {1.0, 1.2, 2.0, 1.0, 1.5, 2.5}, metric = {1.0, 1.0, 2.0, 1.0, 1.0, 2.0};
  auto curve = param_detail::closed_curve(turns, target, metric);
  ASSERT_TRUE(curve);
  const std::vector<VertexIndex> loop = {0, 1, 2, 3, 4, 5};
  const std::vector<double> got = uv_turns(loop, *curve);
  for (std::size_t k = 0; k < turns.size(); ++k) EXPECT_NEAR(got[k], turns[k], 1e-12) << k;
  // Corners at vertices 0, 2, 3, 5: edges 0 + 1 (right) against 3 + 4 (left), edge 2 (up) against 5 (down).
  const std::vector<Eigen::Vector2d>& q = *curve;
  EXPECT_NEAR((q[2] - q[0]).norm(), (q[5] - q[3]).norm(), 1e-12);
  EXPECT_NEAR((q[3] - q[2]).norm(), (q[0] - q[5]).norm(), 1e-12);
  EXPECT_NEAR(q[1].y(), 0.0, 1e-12);
  EXPECT_NEAR(q[4].y(), q[3].y(), 1e-12);
  // The change is the smallest in the metric: here (uneven lengths, even metric per side) the right side
  // 1 + 1.2 and the left 1 + 1.5 meet halfway, 2.35, weighted by the metric 1 + 1 against 1 + 1.
  EXPECT_NEAR((q[2] - q[0]).norm(), 2.35, 1e-12);
  // Turns that do not close with any lengths: not a simple polygon's, all tangents parallel.
  EXPECT_FALSE(param_detail::closed_curve({kPi, 0.0, kPi}, {1, 1, 1}, {1, 1, 1}));
}

void compare_with_lscm(const Chart& chart, const std::string& name) {
  RunContext run;
  auto ref = lscm(chart, {}, run);
  ASSERT_TRUE(ref) << ref.error().message;
  const ChartUv uv = run_bff(chart);
  const ChartGate gate_lscm = check_chart(chart.positions, chart.triangles, ref->uv);
  const ChartGate gate = check_chart(chart.positions, chart.triangles, uv.uv);
  std::printf(
      "%-24s qc bff %.5f lscm %.5f (ratio %.4f) | L2 bff %.4f lscm %.4f | area bff %.4f lscm %.4f | "
      "flips %llu overlap %d\n",
      name.c_str(), gate.qc_mean, gate_lscm.qc_mean, gate.qc_mean / gate_lscm.qc_mean, gate.stretch_l2,
      gate_lscm.stretch_l2, mean_abs_log_area_ratio(chart, uv.uv), mean_abs_log_area_ratio(chart, ref->uv),
      static_cast<unsigned long long>(gate.flipped), gate.self_overlap ? 1 : 0);
  EXPECT_LT(gate.qc_mean, 1.02 * gate_lscm.qc_mean) << name;
  EXPECT_EQ(gate.flipped, 0u) << name;
}

TEST(Bff, AngleDistortionWithinTwoPercentOfLscm) {
  compare_with_lscm(to_chart(fixtures::hemisphere(16, 40)), "hemisphere(16,40)");
  compare_with_lscm(to_chart(jittered_hemisphere(16, 40, 0.01)), "jittered_hemisphere");
  compare_with_lscm(to_chart(gaussian_bump(40, 0.3, 0.2)), "gaussian_bump");
}

// Not smooth, but measured: on a bed of nails BFF's qc is 15 % below LSCM's (88.6 against 103.9), no flip.
TEST(Bff, SpikyDiscNoWorseThanLscm) {
  compare_with_lscm(to_chart(spiky_disc(60, 7, 0.5)), "spiky_disc(60,7,0.5)");
}

TEST(Bff, AngleDistortionWithinTwoPercentOfLscmOnOpenSpotHead) {
  UNFOLD_REQUIRE_CORPUS_FILE("scans/spot_head_open.glb");
  const std::optional<Chart> chart = corpus_disc("scans/spot_head_open.glb");
  ASSERT_TRUE(chart);
  compare_with_lscm(*chart, "spot_head_open");
}

TEST(Bff, RegisteredAsAMethod) {
  auto options = method_from_name("bff");
  ASSERT_TRUE(options);
  EXPECT_EQ(method_name(*options), "bff");
  EXPECT_FALSE(fixes_boundary(*options));
  EXPECT_TRUE(fixes_boundary(MethodOptions{BffOptions{.boundary = BffBoundary::disk}}));
  const Chart chart = to_chart(fixtures::hemisphere(8, 16));
  RunContext run;
  auto via_variant = parameterize(chart, *options, run);
  ASSERT_TRUE(via_variant);
  auto direct = bff(chart, {}, run);
  ASSERT_TRUE(direct);
  EXPECT_EQ(via_variant->uv, direct->uv);  // deterministic
}

TEST(Bff, SmallChartsWithoutInteriorVertices) {
  Chart one;
  one.positions = {{0, 0, 0}, {2, 0, 0}, {0.5, 1, 0.3}};
  one.triangles = {{0, 1, 2}};
  for (BffBoundary shape : {BffBoundary::free, BffBoundary::disk, BffBoundary::rectangle}) {
    const ChartUv uv = run_bff(one, {.boundary = shape, .preserve_area = false});
    ASSERT_EQ(uv.uv.size(), 3u);
    EXPECT_GT(signed_area(uv.uv, one.triangles[0]), 0.0);
    if (shape == BffBoundary::free) {
      EXPECT_LT(edge_length_error(one, uv.uv), 1e-12);
    }
  }
  Chart two = to_chart(fixtures::grid_plane(1, 1));
  const ChartUv uv = run_bff(two, {.boundary = BffBoundary::rectangle, .preserve_area = false});
  EXPECT_LT(edge_length_error(two, uv.uv), 1e-12);  // a unit square is its own rectangle
  // A vertex used by no triangle is ignored (and placed inside the boundary's bounds).
  Chart spare = to_chart(fixtures::hemisphere(6, 12));
  spare.positions.push_back({5.0, 5.0, 5.0});
  const ChartUv with_spare = run_bff(spare);
  ASSERT_EQ(with_spare.uv.size(), spare.positions.size());
  EXPECT_TRUE(with_spare.uv.back().allFinite());
  EXPECT_EQ(count_flipped(spare, with_spare.uv), 0);
}

TEST(Bff, ConeScaleFactorsFlattenACutChart) {
  // A flat n x n grid with a cone of defect pi/2 at its centre, cut along the row from the centre to the
  // right edge: the tip of the cut must turn by -pi/2 (cone angle 3 pi/2) and the two sides of the cut must
  // match.
  const int n = 16, c = n / 2;
  const Chart flat = to_chart(fixtures::grid_plane(n, n));
  auto id = [&](int i, int j) { return static_cast<VertexIndex>(j * (n + 1) + i); };
  RunContext run;
  auto u = bff_cone_scale_factors(flat, {{id(c, c), 0.5 * kPi}}, {}, run);
  ASSERT_TRUE(u) << u.error().message;
  EXPECT_GT((*u)[id(c, c)], 0.0);  // L u = pi/2 at the cone, u = 0 on the boundary: u > 0 (maximum principle)
  // Cut: the vertices (i, c) for i > c get a copy used by the triangles below the row.
  Chart cut = flat;
  std::vector<double> values = *u;
  std::vector<VertexIndex> copy(flat.positions.size(), kNone);
  for (int i = c + 1; i <= n; ++i) {
    copy[id(i, c)] = static_cast<VertexIndex>(cut.positions.size());
    cut.positions.push_back(flat.positions[id(i, c)]);
    values.push_back((*u)[id(i, c)]);
  }
  for (Triangle& t : cut.triangles) {
    const Eigen::Vector3d centroid =
        (flat.positions[t[0]] + flat.positions[t[1]] + flat.positions[t[2]]) / 3.0;
    if (centroid.y() > 0.5 || centroid.x() < 0.5) continue;
    for (VertexIndex& v : t)
      if (copy[v] != kNone) v = copy[v];
  }
  auto uv = bff_with_boundary(cut, {.kind = BffData::scale_factors, .values = values}, false, run);
  ASSERT_TRUE(uv) << uv.error().message;
  const std::vector<VertexIndex> loop = loop_of(cut);
  const std::vector<double> turn = uv_turns(loop, uv->uv);
  const auto tip = std::find(loop.begin(), loop.end(), id(c, c)) - loop.begin();
  EXPECT_NEAR(turn[static_cast<std::size_t>(tip)], -0.5 * kPi, 1e-8);
  double worst = 0.0;
  for (int i = c; i < n; ++i) {
    const VertexIndex a = id(i, c), b = id(i + 1, c);
    const VertexIndex a2 = copy[a] == kNone ? a : copy[a], b2 = copy[b];
    const double upper = (uv->uv[a] - uv->uv[b]).norm(), lower = (uv->uv[a2] - uv->uv[b2]).norm();
    worst = std::max(worst, std::abs(upper - lower) / upper);
  }
  std::printf("cone: cut sides differ by %.3g (relative), flips %d\n", worst, count_flipped(cut, uv->uv));
  EXPECT_LT(worst, 1e-6);
  EXPECT_EQ(count_flipped(cut, uv->uv), 0);
}

// By hand (--gtest_also_run_disabled_tests): seconds on 1M-triangle discs next to LSCM's on the same chart.
void time_against_lscm(const Chart& chart, const std::string& name) {
  auto seconds = [](auto&& f) {
    const auto start = std::chrono::steady_clock::now();
    f();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  RunContext run;
  Result<ChartUv> ref = fail(Errc::internal, "not run");
  const double t_lscm = seconds([&] { ref = lscm(chart, {}, run); });
  ASSERT_TRUE(ref) << ref.error().message;
  const ChartGate g = check_chart(chart.positions, chart.triangles, ref->uv);
  std::printf("%s, %zu triangles: lscm %.2f s (flips %llu, qc %.5f)\n", name.c_str(), chart.triangles.size(),
              t_lscm, static_cast<unsigned long long>(g.flipped), g.qc_mean);
  for (BffBoundary shape : {BffBoundary::free, BffBoundary::disk, BffBoundary::rectangle}) {
    Result<ChartUv> uv = fail(Errc::internal, "not run");
    const double t = seconds([&] { uv = bff(chart, {.boundary = shape}, run); });
    ASSERT_TRUE(uv) << uv.error().message;
    const ChartGate gate = check_chart(chart.positions, chart.triangles, uv->uv);
    std::printf("  bff %-9s %.2f s (iterations %d, residual %.2g, flips %llu, qc %.5f)\n",
                shape == BffBoundary::free   ? "free"
                : shape == BffBoundary::disk ? "disk"
                                             : "rectangle",
                t, uv->iterations, uv->residual, static_cast<unsigned long long>(gate.flipped), gate.qc_mean);
  }
}

TEST(Bff, DISABLED_MillionTriangleTiming) {
  time_against_lscm(to_chart(gaussian_bump(708, 0.3, 0.2)), "gaussian_bump(708)");
  time_against_lscm(to_chart(jittered_grid(708, 0.2, 0.05)), "jittered_grid(708, 0.2, 0.05)");
}

TEST(Bff, CancelledRunStops) {
  const Chart chart = to_chart(fixtures::hemisphere(8, 16));
  RunContext run;
  run.cancel();
  for (BffBoundary shape : {BffBoundary::free, BffBoundary::disk, BffBoundary::rectangle}) {
    auto uv = bff(chart, {.boundary = shape}, run);
    ASSERT_FALSE(uv);
    EXPECT_EQ(uv.error().code, Errc::cancelled);
  }
}

TEST(Bff, RejectsBadInput) {
  RunContext run;
  EXPECT_EQ(bff(Chart{}, {}, run).error().code, Errc::invalid_argument);
  Chart out_of_range = to_chart(fixtures::grid_plane(2, 2));
  out_of_range.triangles[0][1] = 1000;
  EXPECT_EQ(bff(out_of_range, {}, run).error().code, Errc::invalid_argument);
  Chart nan = to_chart(fixtures::grid_plane(2, 2));
  nan.positions[4].x() = std::nan("");
  EXPECT_EQ(bff(nan, {}, run).error().code, Errc::unprocessable);
  EXPECT_EQ(bff(to_chart(annulus(6)), {}, run).error().code, Errc::unprocessable);
  EXPECT_EQ(bff(to_chart(fixtures::uv_sphere(6, 12)), {}, run).error().code, Errc::unprocessable);

  const Chart chart = to_chart(fixtures::grid_plane(4, 4));
  EXPECT_EQ(
      bff_with_boundary(chart, {.kind = BffData::scale_factors, .values = {0.0}}, true, run).error().code,
      Errc::invalid_argument);
  BffBoundaryData wrong_sum{.kind = BffData::exterior_angles, .values = std::vector<double>(25, 0.1)};
  EXPECT_EQ(bff_with_boundary(chart, wrong_sum, true, run).error().code, Errc::invalid_argument);
  BffBoundaryData not_finite{.kind = BffData::scale_factors, .values = std::vector<double>(25, 0.0)};
  not_finite.values[0] = INFINITY;  // vertex 0 is a corner of the grid: on the boundary
  EXPECT_EQ(bff_with_boundary(chart, not_finite, true, run).error().code, Errc::invalid_argument);
  EXPECT_EQ(bff_cone_scale_factors(chart, {{0, 0.5}}, {}, run).error().code, Errc::invalid_argument);
  EXPECT_EQ(bff_cone_scale_factors(chart, {{99, 0.5}}, {}, run).error().code, Errc::invalid_argument);
}

}  // namespace
}  // namespace unfold
