// ABF++ against invariants that could fail: the solved angles satisfy every constraint (recomputed here from
// the angles alone), the layout reproduces them, planar and developable charts come out isometric, the angle
// distortion (the pipeline's own qc mean) is at most LSCM's on smooth patches with no flip, and bad input,
// cancellation and an exhausted iteration budget behave as documented.
#include "param/abf.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "metrics/metrics.h"
#include "param/lscm.h"
#include "param/param.h"
#include "support/corpus.h"
#include "support/fixtures.h"
#include "unfold_test_meshes.h"

namespace unfold {
namespace {

using test_meshes::count_flipped;
using test_meshes::edge_length_error;
using test_meshes::l2_stretch;
using test_meshes::to_chart;

constexpr double kPi = std::numbers::pi;

//! Vertices used by a triangle and on no boundary edge (an edge used by one triangle only).
std::vector<char> interior(const Chart& c) {
  std::map<std::pair<VertexIndex, VertexIndex>, int> uses;
  for (const Triangle& t : c.triangles)
    for (int k = 0; k < 3; ++k) ++uses[std::minmax(t[k], t[(k + 1) % 3])];
  std::vector<char> in(c.positions.size(), 0);
  for (const Triangle& t : c.triangles) in[t[0]] = in[t[1]] = in[t[2]] = 1;
  for (const auto& [edge, count] : uses)
    if (count == 1) in[edge.first] = in[edge.second] = 0;
  return in;
}

//! The largest violation of the three kinds of ABF constraints, each recomputed from the angles.
struct Violations {
  double triangle = 0, vertex = 0, wheel = 0;
};

Violations violations(const Chart& c, const std::vector<double>& angles) {
  Violations v;
  const std::vector<char> in = interior(c);
  std::vector<double> sum(c.positions.size(), 0.0), log_ratio(c.positions.size(), 0.0);
  for (std::size_t f = 0; f < c.triangles.size(); ++f) {
    const Triangle& t = c.triangles[f];
    const double* a = &angles[3 * f];
    v.triangle = std::max(v.triangle, std::abs(a[0] + a[1] + a[2] - kPi));
    for (int k = 0; k < 3; ++k) {
      sum[t[k]] += a[k];
      // Law of sines: |t[k] t[k+1]| / |t[k] t[k+2]| = sin(a[k+2]) / sin(a[k+1]); around an interior vertex
      // the product of these ratios must be 1 for the lengths to close up.
      log_ratio[t[k]] += std::log(std::sin(a[(k + 2) % 3]) / std::sin(a[(k + 1) % 3]));
    }
  }
  for (std::size_t p = 0; p < in.size(); ++p) {
    if (!in[p]) continue;
    v.vertex = std::max(v.vertex, std::abs(sum[p] - 2 * kPi));
    v.wheel = std::max(v.wheel, std::abs(log_ratio[p]));
  }
  return v;
}

//! Largest difference between a UV corner angle and the given one.
double layout_angle_error(const Chart& c, const std::vector<Eigen::Vector2d>& uv,
                          const std::vector<double>& angles) {
  double worst = 0.0;
  for (std::size_t f = 0; f < c.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const Triangle& t = c.triangles[f];
      const Eigen::Vector2d e1 = uv[t[(k + 1) % 3]] - uv[t[k]], e2 = uv[t[(k + 2) % 3]] - uv[t[k]];
      const double angle = std::atan2(e1.x() * e2.y() - e1.y() * e2.x(), e1.dot(e2));
      worst = std::max(worst, std::abs(angle - angles[3 * f + k]));
    }
  return worst;
}

//! The scale that best maps the 3D edge lengths to the UV ones (least squares).
double fitted_scale(const Chart& c, const std::vector<Eigen::Vector2d>& uv) {
  double num = 0.0, den = 0.0;
  for (const Triangle& t : c.triangles)
    for (int k = 0; k < 3; ++k) {
      const double l3 = (c.positions[t[k]] - c.positions[t[(k + 1) % 3]]).norm();
      num += l3 * (uv[t[k]] - uv[t[(k + 1) % 3]]).norm();
      den += l3 * l3;
    }
  return num / den;
}

//! A flat grid over [0,1]^2 with a Gaussian bump `height` tall in its middle.
TriangleMesh bump_terrain(int n, double height) {
  TriangleMesh mesh = fixtures::grid_plane(n, n);
  for (Eigen::Vector3d& p : mesh.positions) {
    const double r2 = (p.x() - 0.5) * (p.x() - 0.5) + (p.y() - 0.5) * (p.y() - 0.5);
    p.z() = height * std::exp(-r2 / 0.04);
  }
  return mesh;
}

//! A saddle z = k (x^2 - y^2) over [-1/2, 1/2]^2 (negative curvature, unlike the hemispheres).
TriangleMesh saddle(int n, double k) {
  TriangleMesh mesh = fixtures::grid_plane(n, n);
  for (Eigen::Vector3d& p : mesh.positions) {
    p.x() -= 0.5, p.y() -= 0.5;
    p.z() = k * (p.x() * p.x() - p.y() * p.y());
  }
  return mesh;
}

AbfAngles solve(const Chart& chart, AbfOptions options = {}) {
  RunContext run;
  auto angles = abf_angles(chart, options, run);
  EXPECT_TRUE(angles) << angles.error().message;
  return angles ? *angles : AbfAngles{};
}

void expect_constraints_hold(const std::string& name, const Chart& chart) {
  const AbfAngles solved = solve(chart);
  ASSERT_EQ(solved.angles.size(), 3 * chart.triangles.size());
  const Violations v = violations(chart, solved.angles);
  std::printf("%-20s %zu triangles: %d Newton steps, residual %.2g; triangle %.2g vertex %.2g wheel %.2g\n",
              name.c_str(), chart.triangles.size(), solved.iterations, solved.residual, v.triangle, v.vertex,
              v.wheel);
  EXPECT_LT(v.triangle, 1e-8) << name;
  EXPECT_LT(v.vertex, 1e-8) << name;
  EXPECT_LT(v.wheel, 1e-8) << name;
  EXPECT_GT(solved.iterations, 0) << name << ": curved, so the 3D angles cannot already be consistent";
  EXPECT_LE(solved.residual, AbfOptions{}.tolerance) << name;
  for (double a : solved.angles) {
    EXPECT_GT(a, 0.0);
    EXPECT_LT(a, kPi);
  }
  RunContext run;
  auto uv = abf(chart, {.preserve_area = false}, run);
  ASSERT_TRUE(uv) << uv.error().message;
  EXPECT_EQ(uv->iterations, solved.iterations);
  EXPECT_LT(layout_angle_error(chart, uv->uv, solved.angles), 1e-6)
      << name << ": the layout keeps the angles";
}

TEST(Abf, ConstraintsHoldOnAHemisphere) {
  expect_constraints_hold("hemisphere", to_chart(fixtures::hemisphere(12, 32)));
}

TEST(Abf, ConstraintsHoldOnAJitteredHemisphere) {
  expect_constraints_hold("jittered hemisphere", to_chart(test_meshes::jittered_hemisphere(12, 32, 0.03)));
}

TEST(Abf, ViolationCheckSeesABrokenConstraint) {  // the check above must be able to fail
  const Chart chart = to_chart(fixtures::hemisphere(6, 12));
  std::vector<double> angles = solve(chart).angles;
  const Violations exact = violations(chart, angles);
  angles[3 * 40] += 1e-6, angles[3 * 40 + 1] -= 1e-6;  // sums kept; the wheel conditions broken
  const Violations broken = violations(chart, angles);
  EXPECT_LT(exact.wheel, 1e-8);
  EXPECT_GT(broken.wheel, 1e-7);
}

TEST(Abf, PlanarPatchMapsToItself) {
  const Chart chart = to_chart(test_meshes::jittered_plane(12, 8));
  RunContext run;
  auto uv = abf(chart, {.preserve_area = false}, run);
  ASSERT_TRUE(uv) << uv.error().message;
  std::printf("planar patch: L2 - 1 = %.2g, edge length error %.2g (scale %.12f), %d steps\n",
              l2_stretch(chart, uv->uv) - 1.0, edge_length_error(chart, uv->uv, fitted_scale(chart, uv->uv)),
              fitted_scale(chart, uv->uv), uv->iterations);
  EXPECT_EQ(count_flipped(chart, uv->uv), 0);
  EXPECT_NEAR(l2_stretch(chart, uv->uv), 1.0, 1e-6);
  EXPECT_LT(edge_length_error(chart, uv->uv, fitted_scale(chart, uv->uv)), 1e-9);
  EXPECT_LT(uv->residual, 1e-11);
}

TEST(Abf, CylinderPatchUnrollsIsometrically) {
  const Chart chart = to_chart(fixtures::cylinder_patch(24, 10, 1.0, 2.5, 1.5));
  RunContext run;
  auto uv = abf(chart, {}, run);
  ASSERT_TRUE(uv) << uv.error().message;
  EXPECT_EQ(count_flipped(chart, uv->uv), 0);
  const double scale = fitted_scale(chart, uv->uv);
  std::printf("cylinder patch: scale - 1 = %.2g, edge length error %.2g, L2 - 1 = %.2g\n", scale - 1.0,
              edge_length_error(chart, uv->uv, scale), l2_stretch(chart, uv->uv) - 1.0);
  EXPECT_NEAR(scale, 1.0, 1e-9);  // preserve_area on an isometry
  EXPECT_LT(edge_length_error(chart, uv->uv, scale), 1e-9);
  EXPECT_NEAR(l2_stretch(chart, uv->uv), 1.0, 1e-9);
}

struct Patch {
  std::string name;
  Chart chart;
};

std::vector<Patch> smooth_patches() {
  std::vector<Patch> patches = {
      {"hemisphere(16,40)", to_chart(fixtures::hemisphere(16, 40))},
      {"jittered hemisphere", to_chart(test_meshes::jittered_hemisphere(14, 36, 0.02))},
      {"gaussian bump", to_chart(bump_terrain(40, 0.35))},
      {"saddle", to_chart(saddle(30, 0.8))},
      {"jittered grid", to_chart(test_meshes::jittered_grid(30, 0.2, 0.05))},
  };
  const auto root = corpus::root();
  if (root && std::filesystem::exists(*root / "scans/spot_head_open.glb")) {
    std::optional<Chart> c = test_meshes::corpus_disc("scans/spot_head_open.glb");
    if (c)
      patches.push_back({"spot_head_open", std::move(*c)});
    else
      ADD_FAILURE() << "spot_head_open should be one disc";
  } else {
    std::printf("corpus file scans/spot_head_open.glb not found: not compared\n");
  }
  return patches;
}

// The acceptance bar is "within 2 % of LSCM's qc mean" on every smooth patch. ABF's energy (relative angle
// errors, every corner alike) is not LSCM's (area-weighted conformal energy) nor the area-weighted qc mean,
// so on mildly noisy patches either may be ahead by a few hundredths of a percent: at most a majority is
// asked.
TEST(Abf, AngleDistortionWithinTwoPercentOfLscmWithoutFlips) {
  const std::vector<Patch> patches = smooth_patches();
  int at_most = 0;
  for (const Patch& p : patches) {
    RunContext run;
    auto conformal = lscm(p.chart, {}, run);
    ASSERT_TRUE(conformal) << p.name << ": " << conformal.error().message;
    auto angles = abf(p.chart, {}, run);
    ASSERT_TRUE(angles) << p.name << ": " << angles.error().message;
    const ChartGate g_lscm = check_chart(p.chart.positions, p.chart.triangles, conformal->uv);
    const ChartGate g_abf = check_chart(p.chart.positions, p.chart.triangles, angles->uv);
    std::printf(
        "%-20s %6zu triangles: qc lscm %.6f abf %.6f (%+.3f %%), L2 lscm %.4f abf %.4f, abf %d steps "
        "residual %.2g\n",
        p.name.c_str(), p.chart.triangles.size(), g_lscm.qc_mean, g_abf.qc_mean,
        100.0 * (g_abf.qc_mean / g_lscm.qc_mean - 1.0), g_lscm.stretch_l2, g_abf.stretch_l2,
        angles->iterations, angles->residual);
    at_most += g_abf.qc_mean <= g_lscm.qc_mean;
    EXPECT_LT(g_abf.qc_mean, 1.02 * g_lscm.qc_mean) << p.name;
    EXPECT_EQ(count_flipped(p.chart, angles->uv), 0) << p.name;
    EXPECT_EQ(g_abf.flipped, 0u) << p.name;
    EXPECT_FALSE(g_abf.self_overlap) << p.name;
  }
  std::printf("abf <= lscm on %d of %zu patches\n", at_most, patches.size());
  EXPECT_GT(2 * at_most, static_cast<int>(patches.size()));
}

// Where the 3D angles are far from consistent (a fine, strongly jittered hemisphere), solving for the angles
// pays off: LSCM folds, ABF does not, and its angle distortion is far lower.
TEST(Abf, FarBelowLscmOnARoughHemisphere) {
  const Chart chart = to_chart(test_meshes::jittered_hemisphere(20, 48, 0.08));
  RunContext run;
  auto conformal = lscm(chart, {}, run);
  auto angles = abf(chart, {.max_iterations = 60}, run);  // converges linearly here, ~0.4 per step
  ASSERT_TRUE(conformal && angles);
  const ChartGate g_lscm = check_chart(chart.positions, chart.triangles, conformal->uv);
  const ChartGate g_abf = check_chart(chart.positions, chart.triangles, angles->uv);
  std::printf("rough hemisphere: qc lscm %.4f (%d flips), abf %.4f (%d flips), %d steps\n", g_lscm.qc_mean,
              count_flipped(chart, conformal->uv), g_abf.qc_mean, count_flipped(chart, angles->uv),
              angles->iterations);
  EXPECT_GT(count_flipped(chart, conformal->uv), 0) << "the fixture should make LSCM fold";
  EXPECT_EQ(count_flipped(chart, angles->uv), 0);
  EXPECT_LT(g_abf.qc_mean, 0.8 * g_lscm.qc_mean);
  EXPECT_LE(angles->residual, AbfOptions{}.tolerance);
  EXPECT_LT(angles->iterations, 60);
}

TEST(Abf, SameInputSameOutput) {
  const Chart chart = to_chart(test_meshes::jittered_hemisphere(8, 20, 0.03));
  RunContext run;
  auto first = abf(chart, {}, run), second = abf(chart, {}, run);
  ASSERT_TRUE(first && second);
  for (std::size_t v = 0; v < first->uv.size(); ++v) EXPECT_EQ(first->uv[v], second->uv[v]);
}

TEST(Abf, ExhaustedBudgetStillLaysOutAndReportsTheResidual) {
  const Chart chart = to_chart(test_meshes::jittered_hemisphere(12, 32, 0.03));
  RunContext run;
  auto none = abf(chart, {.max_iterations = 0}, run);
  ASSERT_TRUE(none) << none.error().message;
  EXPECT_EQ(none->iterations, 0);
  EXPECT_GT(none->residual, 1e-3);  // the rescaled 3D angles of a curved chart are not consistent
  auto one = abf(chart, {.max_iterations = 1}, run);
  ASSERT_TRUE(one) << one.error().message;
  EXPECT_EQ(one->iterations, 1);
  EXPECT_GT(one->residual, AbfOptions{}.tolerance);
  EXPECT_LT(one->residual, none->residual);
  for (const auto* r : {&*none, &*one})
    for (const Eigen::Vector2d& p : r->uv) EXPECT_TRUE(p.allFinite());
}

// A bed of needles (height noise 25 cells tall): the optimal angles are far from any planar triangulation and
// the damped Newton steps stall against the boundary of (0, pi). It stops early, lays out the best angles
// and says how far they are from consistent, instead of failing or running out the budget.
TEST(Abf, StallsOnNeedlesWithoutFailing) {
  const Chart chart = to_chart(test_meshes::jittered_grid(50, 0.2, 0.5));
  RunContext run;
  auto uv = abf(chart, {.max_iterations = 50}, run);
  ASSERT_TRUE(uv) << uv.error().message;
  EXPECT_GT(uv->residual, 1e-3);
  EXPECT_GT(uv->iterations, 0);
  EXPECT_LT(uv->iterations, 50);
  for (const Eigen::Vector2d& p : uv->uv) EXPECT_TRUE(p.allFinite());
  auto angles = abf_angles(chart, {.max_iterations = 50}, run);
  ASSERT_TRUE(angles);
  EXPECT_EQ(angles->residual, uv->residual);
  const Violations v = violations(chart, angles->angles);
  EXPECT_NEAR(std::max({v.triangle, v.vertex, v.wheel}), angles->residual, 1e-9 * angles->residual);
}

TEST(Abf, BadInputGivesErrors) {
  RunContext run;
  auto r = abf(Chart{}, {}, run);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::invalid_argument);
  Chart nan = to_chart(fixtures::grid_plane(3, 3));
  nan.positions[5].x() = std::nan("");
  r = abf(nan, {}, run);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::unprocessable);
  r = abf(to_chart(test_meshes::annulus(4)), {}, run);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::unprocessable);
  const Chart plane = to_chart(fixtures::grid_plane(3, 3));
  r = abf(plane, {.tolerance = -1.0}, run);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::invalid_argument);
  r = abf(plane, {.max_iterations = -1}, run);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::invalid_argument);
  Chart repeated = plane;
  repeated.triangles[0][1] = repeated.triangles[0][0];
  r = abf(repeated, {}, run);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::unprocessable);
}

TEST(Abf, HonoursCancellationInsideTheLoop) {
  const Chart chart = to_chart(test_meshes::jittered_hemisphere(12, 32, 0.03));
  auto cancel = std::make_shared<std::atomic<bool>>(false);
  int calls = 0;
  RunContext run(cancel, [&](std::string_view stage, double) {
    if (stage == "abf" && ++calls == 2) cancel->store(true);
  });
  auto r = abf(chart, {.tolerance = 0.0}, run);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::cancelled);
  EXPECT_EQ(calls, 2);
  RunContext cancelled;
  cancelled.cancel();
  r = abf(chart, {}, cancelled);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::cancelled);
}

TEST(Abf, SingleTriangleComesOutIsometric) {
  Chart chart;
  chart.positions = {{0, 0, 0}, {1, 2, 0.5}, {-1, 1, 2}};
  chart.triangles = {{0, 1, 2}};
  RunContext run;
  auto uv = abf(chart, {}, run);
  ASSERT_TRUE(uv) << uv.error().message;
  EXPECT_LT(edge_length_error(chart, uv->uv), 1e-12);
  EXPECT_EQ(count_flipped(chart, uv->uv), 0);
}

TEST(Abf, RegisteredByName) {
  auto options = method_from_name("abf");
  ASSERT_TRUE(options) << options.error().message;
  EXPECT_EQ(method_name(*options), "abf");
  EXPECT_TRUE(std::get<AbfOptions>(*options).preserve_area);
  const Chart chart = to_chart(fixtures::hemisphere(6, 12));
  RunContext run;
  auto via = parameterize(chart, *options, run);
  auto direct = abf(chart, {}, run);
  ASSERT_TRUE(via && direct);
  for (std::size_t v = 0; v < via->uv.size(); ++v) EXPECT_EQ(via->uv[v], direct->uv[v]);
}

//! Times LSCM and ABF on the same chart and prints both with the pipeline's own figures.
ChartUv time_against_lscm(const Chart& chart) {
  RunContext run;
  const auto t0 = std::chrono::steady_clock::now();
  auto conformal = lscm(chart, {}, run);
  EXPECT_TRUE(conformal) << conformal.error().message;
  const auto t1 = std::chrono::steady_clock::now();
  auto angles = abf(chart, {}, run);
  EXPECT_TRUE(angles) << angles.error().message;
  const auto t2 = std::chrono::steady_clock::now();
  if (!conformal || !angles) return {};
  const ChartGate g_lscm = check_chart(chart.positions, chart.triangles, conformal->uv);
  const ChartGate g_abf = check_chart(chart.positions, chart.triangles, angles->uv);
  std::printf(
      "%zu triangles: lscm %.2f s qc %.6f flips %llu; abf %.2f s qc %.6f flips %llu, %d steps, "
      "residual %.2g\n",
      chart.triangles.size(), std::chrono::duration<double>(t1 - t0).count(), g_lscm.qc_mean,
      static_cast<unsigned long long>(g_lscm.flipped), std::chrono::duration<double>(t2 - t1).count(),
      g_abf.qc_mean, static_cast<unsigned long long>(g_abf.flipped), angles->iterations, angles->residual);
  return *angles;
}

// Not run by default (run with --gtest_also_run_disabled_tests): ~1M-triangle discs against LSCM, a smooth
// one (converges) and a bed of needles (height noise 35 cells tall: stalls, returns its best angles).
TEST(Abf, DISABLED_MillionTriangleSmoothDisc) {
  const Chart chart = to_chart(bump_terrain(708, 0.35));
  const ChartUv uv = time_against_lscm(chart);
  EXPECT_EQ(count_flipped(chart, uv.uv), 0);
  EXPECT_LE(uv.residual, AbfOptions{}.tolerance);
}

TEST(Abf, DISABLED_MillionTriangleNeedles) {
  const ChartUv uv = time_against_lscm(to_chart(test_meshes::jittered_grid(708, 0.2, 0.05)));
  for (const Eigen::Vector2d& p : uv.uv) EXPECT_TRUE(p.allFinite());
}

}  // namespace
}  // namespace unfold
