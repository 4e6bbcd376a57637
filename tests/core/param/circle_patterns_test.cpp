// Circle patterns against invariants recomputed from the output: no flips and interior angle sums of 2pi
// in UV, strictly Delaunay planar and developable charts map to themselves, and on Delaunay discs the angle
// distortion agrees with cetm's and LSCM's.
#include "param/circle_patterns.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>

#include "io/scene.h"
#include "mesh/topology.h"
#include "metrics/metrics.h"
#include "param/cetm.h"
#include "param/chart_util.h"
#include "param/intrinsic_delaunay.h"
#include "param/lscm.h"
#include "param/param.h"
#include "segment/segment.h"
#include "unfold_test_meshes.h"

namespace unfold {
namespace {

using namespace test_meshes;

ChartUv run_cp(const Chart& chart, CirclePatternsOptions options = {}) {
  RunContext run;
  auto uv = circle_patterns(chart, options, run);
  EXPECT_TRUE(uv.has_value()) << (uv ? "" : uv.error().message);
  return uv ? *uv : ChartUv{};
}

double qc_mean(const Chart& chart, const std::vector<Eigen::Vector2d>& uv) {
  return check_chart(chart.positions, chart.triangles, uv).qc_mean;
}

//! An n x m patch of the equilateral lattice (unit edges scaled to width 1), interior vertices jittered by
//! up to `jitter` edges: every edge strictly Delaunay (opposite angles sum to about 2pi/3).
TriangleMesh lattice(int n, int m, double jitter) {
  TriangleMesh mesh;
  const double h = 1.0 / n;
  for (int j = 0; j <= m; ++j)
    for (int i = 0; i <= n; ++i) {
      Eigen::Vector3d p((i + 0.5 * j) * h, j * h * std::sqrt(3.0) / 2, 0.0);
      if (i > 0 && j > 0 && i < n && j < m) {
        const auto v = static_cast<std::uint64_t>(j * (n + 1) + i);
        p.x() += jitter * h * hash_unit(2 * v), p.y() += jitter * h * hash_unit(2 * v + 1);
      }
      mesh.positions.push_back(p);
    }
  auto id = [&](int i, int j) { return static_cast<VertexIndex>(j * (n + 1) + i); };
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < n; ++i) {
      mesh.triangles.push_back({id(i, j), id(i + 1, j), id(i, j + 1)});
      mesh.triangles.push_back({id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return mesh;
}

//! The lattice turned so that its columns of vertices lie on lines x = const (every triangle spans two
//! neighbouring columns), vertices jittered along their column only; then rolled onto a cylinder of radius
//! r (radius 0: left flat). Each strip between two columns stays planar, so the chart is exactly developable.
TriangleMesh column_lattice(int n, int m, double r) {
  TriangleMesh mesh;
  const double h = 1.0 / m, s = h * std::sqrt(3.0) / 2;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= m; ++j) {
      double y = (j + 0.5 * (i % 2)) * h;
      if (j > 0 && j < m) y += 0.1 * h * hash_unit(static_cast<std::uint64_t>(i * (m + 1) + j));
      const double x = i * s;
      mesh.positions.push_back(r > 0 ? Eigen::Vector3d(r * std::sin(x / r), y, r - r * std::cos(x / r))
                                     : Eigen::Vector3d(x, y, 0.0));
    }
  auto id = [&](int i, int j) { return static_cast<VertexIndex>(i * (m + 1) + j); };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      const VertexIndex a0 = id(i, j), a1 = id(i, j + 1), b0 = id(i + 1, j), b1 = id(i + 1, j + 1);
      if (i % 2 == 0) {  // column i + 1 sits half a step higher
        mesh.triangles.push_back({a0, b0, a1});
        mesh.triangles.push_back({a1, b0, b1});
      } else {
        mesh.triangles.push_back({a0, b0, b1});
        mesh.triangles.push_back({a0, b1, a1});
      }
    }
  return mesh;
}

//! The lattice lifted onto a sphere cap (z = sqrt(R^2 - |p - c|^2)) or a Gaussian bump: curved Delaunay
//! discs.
TriangleMesh cap_lattice(int n, double radius) {
  TriangleMesh mesh = lattice(n, n, 0.1);
  for (Eigen::Vector3d& p : mesh.positions) {
    const double d2 = (p.head<2>() - Eigen::Vector2d(0.75, 0.43)).squaredNorm();
    p.z() = std::sqrt(radius * radius - d2);
  }
  return mesh;
}

TriangleMesh bump_lattice(int n, double height) {
  TriangleMesh mesh = lattice(n, n, 0.1);
  for (Eigen::Vector3d& p : mesh.positions) {
    const double d2 = (p.head<2>() - Eigen::Vector2d(0.75, 0.43)).squaredNorm();
    p.z() = height * std::exp(-d2 / (2 * 0.15 * 0.15));
  }
  return mesh;
}

//! The same bump over a jittered square grid: half of its diagonals are not Delaunay (clamped angles).
TriangleMesh grid_bump(int n, double height) {
  TriangleMesh mesh = jittered_grid(n, 0.15, 0.0);
  for (Eigen::Vector3d& p : mesh.positions) {
    const double d2 = (p.head<2>() - Eigen::Vector2d(0.5, 0.5)).squaredNorm();
    p.z() = height * std::exp(-d2 / (2 * 0.15 * 0.15));
  }
  return mesh;
}

double max_interior_angle_error(const Chart& chart, const std::vector<Eigen::Vector2d>& uv) {
  std::vector<double> sum(chart.positions.size(), 0.0);
  for (const Triangle& t : chart.triangles)
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector2d a = uv[t[(k + 1) % 3]] - uv[t[k]], b = uv[t[(k + 2) % 3]] - uv[t[k]];
      sum[t[k]] += std::atan2(std::abs(a.x() * b.y() - a.y() * b.x()), a.dot(b));
    }
  auto loop = param_detail::disc_boundary_loop(chart, "test");
  EXPECT_TRUE(loop);
  std::vector<char> boundary(chart.positions.size(), 0);
  for (VertexIndex v : *loop) boundary[v] = 1;
  double worst = 0.0;
  for (VertexIndex v = 0; v < sum.size(); ++v)
    if (!boundary[v]) worst = std::max(worst, std::abs(sum[v] - 2.0 * std::numbers::pi));
  return worst;
}

TEST(CirclePatterns, PlanarDelaunayPatchMapsToItself) {
  for (const TriangleMesh& mesh : {lattice(24, 20, 0.1), column_lattice(20, 12, 0.0)}) {
    const Chart chart = to_chart(mesh);
    const ChartUv uv = run_cp(chart);
    EXPECT_NEAR(l2_stretch(chart, uv.uv), 1.0, 1e-6);
    EXPECT_LT(edge_length_error(chart, uv.uv, 1.0), 1e-6);
    EXPECT_LE(uv.residual, 1e-10);
  }
  // The jittered grid has non-Delaunay diagonals (flipped intrinsically, then exact) and nearly cocircular
  // quads, whose kite angles below min_angle are clamped: a small local error on those few edges only.
  const Chart grid = to_chart(jittered_grid(30, 0.2, 0.0));
  const ChartUv uv = run_cp(grid);
  EXPECT_NEAR(l2_stretch(grid, uv.uv), 1.0, 1e-6);
  EXPECT_LT(edge_length_error(grid, uv.uv, 1.0), 1e-3);
  EXPECT_GT(edge_length_error(grid, run_cp(grid, {.min_angle = 1e-2}).uv, 1.0),
            edge_length_error(grid, uv.uv, 1.0));
}

// On a planar chart the intrinsic Delaunay triangulation is the planar one: every length is the distance of
// its two vertices, and every interior edge is Delaunay.
TEST(IntrinsicDelaunay, PlanarGridBecomesDelaunayWithTrueLengths) {
  const Chart chart = to_chart(jittered_grid(20, 0.3, 0.0));
  std::vector<std::array<double, 3>> lengths(chart.triangles.size());
  for (std::size_t f = 0; f < chart.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k)
      lengths[f][k] =
          (chart.positions[chart.triangles[f][(k + 1) % 3]] - chart.positions[chart.triangles[f][k]]).norm();
  RunContext run;
  auto idt = param_detail::intrinsic_delaunay(chart.triangles, lengths, run);
  ASSERT_TRUE(idt) << idt.error().message;
  EXPECT_GT(idt->flips, 20);
  std::map<std::pair<VertexIndex, VertexIndex>, double> opposite;  // edge -> sum of its opposite angles
  double worst_length = 0.0, area = 0.0;
  for (std::size_t f = 0; f < idt->triangles.size(); ++f) {
    const Triangle& t = idt->triangles[f];
    const Eigen::Vector3d& p0 = chart.positions[t[0]];
    area += 0.5 * (chart.positions[t[1]] - p0).cross(chart.positions[t[2]] - p0).z();  // signed: no fold
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d a = chart.positions[t[k]], b = chart.positions[t[(k + 1) % 3]],
                            c = chart.positions[t[(k + 2) % 3]];
      worst_length = std::max(worst_length, std::abs((b - a).norm() - idt->lengths[f][k]));
      opposite[std::minmax(t[k], t[(k + 1) % 3])] +=
          std::acos((a - c).normalized().dot((b - c).normalized()));
    }
  }
  EXPECT_LT(worst_length, 1e-12);
  EXPECT_NEAR(area, 1.0, 1e-12);
  for (const auto& [edge, sum] : opposite) EXPECT_LE(sum, std::numbers::pi + 1e-9);
}

// Without the intrinsic Delaunay triangulation the clamped non-Delaunay edges distort: what it is for.
TEST(CirclePatterns, IntrinsicDelaunayRemovesTheClampingDistortion) {
  const Chart chart = to_chart(jittered_hemisphere(14, 36, 0.01));
  const double with = qc_mean(chart, run_cp(chart).uv);
  const double without = qc_mean(chart, run_cp(chart, {.intrinsic_delaunay = false}).uv);
  RunContext run;
  auto l = lscm(chart, {}, run);
  ASSERT_TRUE(l);
  const double ls = qc_mean(chart, l->uv);
  std::printf("jittered hemisphere: qc %.5f with, %.5f without intrinsic Delaunay (lscm %.5f)\n", with,
              without, ls);
  EXPECT_NEAR(with, ls, 0.005 * ls);
  EXPECT_GT(without, with + 0.01);
}

TEST(CirclePatterns, RolledLatticeUnrollsIsometrically) {
  const Chart chart = to_chart(column_lattice(20, 12, 0.4));
  const ChartUv uv = run_cp(chart);
  EXPECT_LT(edge_length_error(chart, uv.uv, 1.0), 1e-6);
  EXPECT_NEAR(l2_stretch(chart, uv.uv), 1.0, 1e-6);
}

TEST(CirclePatterns, InteriorAngleSumsAreTwoPiAndNothingFlips) {
  for (const TriangleMesh& mesh : {cap_lattice(20, 1.2), bump_lattice(24, 0.3), fixtures::hemisphere(10, 28),
                                   jittered_hemisphere(10, 28, 0.02)}) {
    const Chart chart = to_chart(mesh);
    const ChartUv uv = run_cp(chart);
    EXPECT_LE(uv.residual, 1e-10);
    EXPECT_GE(uv.iterations, 1);
    EXPECT_LT(max_interior_angle_error(chart, uv.uv), 1e-9);
    EXPECT_EQ(count_flipped(chart, uv.uv), 0);
  }
}

// On Delaunay discs circle patterns, cetm and LSCM are three discretizations of the same conformal map; the
// hemisphere (cocircular quads) and the jittered grid (non-Delaunay diagonals) are clamped but stay close.
TEST(CirclePatterns, AgreesWithCetmAndLscmOnDelaunayDiscs) {
  for (const TriangleMesh& mesh : {cap_lattice(24, 1.2), bump_lattice(32, 0.3), fixtures::hemisphere(12, 32),
                                   jittered_hemisphere(14, 36, 0.01), grid_bump(32, 0.3)}) {
    const Chart chart = to_chart(mesh);
    RunContext run;
    auto l = lscm(chart, {}, run);
    auto c = cetm(chart, {}, run);
    ASSERT_TRUE(l && c);
    const ChartUv uv = run_cp(chart);
    const double cp = qc_mean(chart, uv.uv), ce = qc_mean(chart, c->uv), ls = qc_mean(chart, l->uv);
    std::printf(
        "circle_patterns qc %.5f, cetm %.5f, lscm %.5f; area distortion %.4f, %.4f, %.4f (%zu triangles, "
        "%d iterations)\n",
        cp, ce, ls, mean_abs_log_area_ratio(chart, uv.uv), mean_abs_log_area_ratio(chart, c->uv),
        mean_abs_log_area_ratio(chart, l->uv), chart.triangles.size(), uv.iterations);
    EXPECT_NEAR(cp, ce, 0.02 * ce);
    EXPECT_NEAR(cp, ls, 0.02 * ls);
    EXPECT_EQ(count_flipped(chart, uv.uv), 0);
  }
}

TEST(CirclePatterns, CorpusHeadMatchesLscm) {
  UNFOLD_REQUIRE_CORPUS_FILE("scans/spot_head_open.glb");
  const std::optional<Chart> chart = corpus_disc("scans/spot_head_open.glb");
  ASSERT_TRUE(chart);
  RunContext run;
  auto l = lscm(*chart, {}, run);
  ASSERT_TRUE(l);
  const ChartUv uv = run_cp(*chart);
  const double a = qc_mean(*chart, uv.uv), b = qc_mean(*chart, l->uv);
  std::printf(
      "spot_head_open: circle_patterns qc %.5f, lscm qc %.5f, L2 %.4f (lscm %.4f), area distortion %.4f "
      "(lscm %.4f), %d iterations, residual %.3g\n",
      a, b, l2_stretch(*chart, uv.uv), l2_stretch(*chart, l->uv), mean_abs_log_area_ratio(*chart, uv.uv),
      mean_abs_log_area_ratio(*chart, l->uv), uv.iterations, uv.residual);
  EXPECT_NEAR(a, b, 0.02 * b);
  EXPECT_LE(uv.residual, 1e-10);
  EXPECT_EQ(count_flipped(*chart, uv.uv), 0);
}

// The charts the segmenter cuts from a real scan: irregular boundaries, nearly flat to curved. With the
// boundary angle sums from cetm, circle patterns land on cetm's map (L2 within 1 %); with a free boundary
// the least-squares angles dump the turning unevenly (L2 up to 5.9 where LSCM has 1.02).
TEST(CirclePatterns, SegmentedScanChartsFollowCetm) {
  UNFOLD_REQUIRE_CORPUS_FILE("scans/spot_head_open.glb");
  const std::vector<std::uint8_t> bytes = corpus::read("scans/spot_head_open.glb");
  auto scene = read_scene(bytes, {});
  ASSERT_TRUE(scene);
  RunContext run;
  auto topology = build_topology(scene->primitives[0].mesh_data, run);
  ASSERT_TRUE(topology);
  auto atlas = segment(*topology, {}, run);
  ASSERT_TRUE(atlas);
  ASSERT_GE(atlas->charts.size(), 5u);
  double worst_free = 1.0;
  for (const std::vector<FaceIndex>& faces : atlas->charts) {
    const Chart chart = make_chart(*topology, faces);
    auto l = lscm(chart, {}, run);
    auto c = cetm(chart, {}, run);
    ASSERT_TRUE(l && c);
    const ChartUv cp = run_cp(chart);
    const double l2 = l2_stretch(chart, cp.uv), l2_cetm = l2_stretch(chart, c->uv);
    EXPECT_NEAR(l2, l2_cetm, 0.01 * l2_cetm) << chart.triangles.size() << " triangles";
    EXPECT_NEAR(qc_mean(chart, cp.uv), qc_mean(chart, l->uv), 0.02 * qc_mean(chart, l->uv));
    EXPECT_EQ(count_flipped(chart, cp.uv), 0);
    worst_free = std::max(worst_free, l2_stretch(chart, run_cp(chart, {.boundary_from_cetm = false}).uv));
  }
  std::printf("segmented spot_head_open: worst L2 with a free boundary %.3f\n", worst_free);
  EXPECT_GT(worst_free, 1.5);
}

//! A w x h rectangle grid of n x m cells whose diagonals alternate from cell to cell (a "union jack" when
//! n, m are even); every quad a rectangle, so every diagonal joins two cocircular triangles.
TriangleMesh alternating_grid(int n, int m, double w, double h) {
  TriangleMesh mesh = fixtures::grid_plane(n, m, w, h);
  mesh.triangles.clear();
  auto id = [n](int i, int j) { return static_cast<VertexIndex>(j * (n + 1) + i); };
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < n; ++i) {
      const VertexIndex a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      if ((i + j) % 2 == 0) {
        mesh.triangles.push_back({a, b, c});
        mesh.triangles.push_back({a, c, d});
      } else {
        mesh.triangles.push_back({a, b, d});
        mesh.triangles.push_back({b, c, d});
      }
    }
  return mesh;
}

int intrinsic_flips(const Chart& chart) {
  std::vector<std::array<double, 3>> lengths(chart.triangles.size());
  for (std::size_t f = 0; f < chart.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k)
      lengths[f][k] =
          (chart.positions[chart.triangles[f][(k + 1) % 3]] - chart.positions[chart.triangles[f][k]]).norm();
  RunContext run;
  auto idt = param_detail::intrinsic_delaunay(chart.triangles, lengths, run);
  EXPECT_TRUE(idt) << (idt ? "" : idt.error().message);
  return idt ? idt->flips : -1;
}

// Regular grids (terrains, CAD patches): every quad is cocircular, so the diagonals' intersection angles are
// pi. Those triangles share a circle (instead of a stiff kite clamped at min_angle, which stalled Newton
// with an angle-sum error of pi/2): Newton converges, nothing is flipped, developable grids unroll
// isometrically and the angle distortion is LSCM's.
TEST(CirclePatterns, RegularGridsConvergeAndUnrollIsometrically) {
  struct Case {
    const char* name;
    TriangleMesh mesh;
    bool developable;
    //! Isometry tolerance. Float-rounded positions are cocircular only to ~1e-7, so which of their edges the
    //! intrinsic Delaunay step flips, and the last digits, depend on the compiler's floating-point choices.
    double tolerance = 1e-6;
    bool exact_grid = true;  //!< no intrinsic flips expected
  };
  TriangleMesh bump = fixtures::grid_plane(40, 40);  // a smooth height field over a regular grid
  for (Eigen::Vector3d& q : bump.positions)
    q.z() = 0.3 * std::exp(-(q.head<2>() - Eigen::Vector2d(0.5, 0.5)).squaredNorm() / (2 * 0.15 * 0.15));
  // A cone patch stored in floats, as glTF does: its isosceles-trapezoid quads are cocircular to ~1e-7
  // only, which leaves the cyclic-quad angle system slightly inconsistent.
  TriangleMesh cone = fixtures::grid_plane(32, 32);
  for (Eigen::Vector3d& q : cone.positions) {
    const double a = 0.6 * std::numbers::pi * q.x(), r = 1.0 + 2.0 * q.y();
    q = Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 0.8 * r).cast<float>().cast<double>();
  }
  const Case cases[] = {{"rectangle grid", fixtures::grid_plane(30, 20, 1.5, 0.7), true},
                        {"cone patch in floats", cone, true, 1e-5, false},
                        {"cylinder patch", fixtures::cylinder_patch(40, 12, 1.0, 2.0, 1.0), true},
                        {"alternating diagonals", alternating_grid(24, 18, 1.0, 0.6), true},
                        {"bump over a grid", bump, false}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const Chart chart = to_chart(c.mesh);
    RunContext run;
    auto l = lscm(chart, {}, run);
    ASSERT_TRUE(l);
    auto uv = circle_patterns(chart, {}, run);
    ASSERT_TRUE(uv) << uv.error().message;
    const double cp = qc_mean(chart, uv->uv), ls = qc_mean(chart, l->uv);
    std::printf("%s: %zu triangles, %d iterations, residual %.3g, qc %.6f (lscm %.6f), L2 %.6f, edge error "
                "%.3g\n",
                c.name, chart.triangles.size(), uv->iterations, uv->residual, cp, ls, l2_stretch(chart, uv->uv),
                edge_length_error(chart, uv->uv, 1.0));
    EXPECT_LE(uv->residual, 1e-9);
    EXPECT_EQ(count_flipped(chart, uv->uv), 0);
    EXPECT_NEAR(cp, ls, 0.02 * ls);
    if (c.developable) {
      if (c.exact_grid) EXPECT_EQ(intrinsic_flips(chart), 0);
      EXPECT_LT(edge_length_error(chart, uv->uv, 1.0), c.tolerance);
      EXPECT_NEAR(l2_stretch(chart, uv->uv), 1.0, c.tolerance);
    }
  }
}

TEST(CirclePatterns, SingleTriangleDeterminismAndErrors) {
  Chart one;
  one.positions = {{0, 0, 0}, {1, 2, 0.5}, {-1, 1, 2}};
  one.triangles = {{0, 1, 2}};
  EXPECT_LT(edge_length_error(one, run_cp(one).uv, 1.0), 1e-12);

  const Chart chart = to_chart(cap_lattice(10, 1.2));
  const ChartUv a = run_cp(chart), b = run_cp(chart);
  for (std::size_t i = 0; i < a.uv.size(); ++i) EXPECT_EQ(a.uv[i], b.uv[i]);

  RunContext run;
  auto r = circle_patterns(to_chart(fixtures::cube(2)), {}, run);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::unprocessable);
  r = circle_patterns(to_chart(annulus(6)), {}, run);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::unprocessable);
  r = circle_patterns(Chart{}, {}, run);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::invalid_argument);
  r = circle_patterns(chart, {.min_angle = 0.0}, run);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::invalid_argument);
  Chart flat = to_chart(fixtures::grid_plane(4, 4));
  flat.positions[6] = flat.positions[7];
  r = circle_patterns(flat, {}, run);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::unprocessable);

  RunContext cancelled;
  cancelled.cancel();
  r = circle_patterns(chart, {}, cancelled);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::cancelled);
}

TEST(CirclePatterns, RegisteredByName) {
  auto options = method_from_name("circle_patterns");
  ASSERT_TRUE(options);
  EXPECT_EQ(method_name(*options), "circle_patterns");
  EXPECT_FALSE(fixes_boundary(*options));
  const Chart chart = to_chart(fixtures::cylinder_patch(12, 6, 1.0, 2.0, 1.0));
  RunContext run;
  auto uv = parameterize(chart, *options, run);
  ASSERT_TRUE(uv) << uv.error().message;
  EXPECT_EQ(count_flipped(chart, uv->uv), 0);
}

TEST(CirclePatterns, DISABLED_MillionTriangleDisc) {
  const Chart chart = to_chart(bump_lattice(708, 0.3));
  RunContext run;
  auto start = std::chrono::steady_clock::now();
  auto l = lscm(chart, {}, run);
  const double lscm_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  start = std::chrono::steady_clock::now();
  const ChartUv uv = run_cp(chart);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf(
      "circle_patterns: %zu triangles: %.2f s (lscm %.2f s), %d iterations, residual %.3g, qc %.5f "
      "(lscm %.5f)\n",
      chart.triangles.size(), s, lscm_s, uv.iterations, uv.residual, qc_mean(chart, uv.uv),
      qc_mean(chart, l->uv));
  EXPECT_EQ(count_flipped(chart, uv.uv), 0);
}

// The brief's 1M-triangle disc: a grid with strong height noise (0.05 against 0.0014 cells: spiky). No
// intrinsic metric of this kind may exist on these triangles (3D angle sums up to ~5pi at saddles): the
// method may refuse (unprocessable, the pipeline then splits the chart); prints what happened.
TEST(CirclePatterns, DISABLED_MillionTriangleJitteredGrid) {
  const Chart chart = to_chart(jittered_grid(708, 0.2, 0.05));
  RunContext run;
  auto start = std::chrono::steady_clock::now();
  auto l = lscm(chart, {}, run);
  const double lscm_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(l);
  start = std::chrono::steady_clock::now();
  auto uv = circle_patterns(chart, {}, run);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("lscm: %.2f s, qc %.5f, flips %d\n", lscm_s, qc_mean(chart, l->uv),
              count_flipped(chart, l->uv));
  if (!uv) {
    std::printf("circle_patterns: %zu triangles: %.2f s, %s\n", chart.triangles.size(), s,
                uv.error().message.c_str());
    EXPECT_EQ(uv.error().code, Errc::unprocessable);
    return;
  }
  std::printf("circle_patterns: %zu triangles: %.2f s, %d iterations, residual %.3g, qc %.5f, flips %d\n",
              chart.triangles.size(), s, uv->iterations, uv->residual, qc_mean(chart, uv->uv),
              count_flipped(chart, uv->uv));
}

}  // namespace
}  // namespace unfold
