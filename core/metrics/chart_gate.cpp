//! check_chart: the per-chart quality gate, with the same per-triangle geometry as the reported metrics.

#include <cmath>
#include <vector>

#include "metrics/metrics.h"
#include "metrics/boundary_certificate.h"
#include "metrics/overlap_search.h"
#include "metrics/uv_triangle.h"

namespace unfold {
namespace {

using metrics_detail::Corners3d;
using metrics_detail::UvCorners;

struct GateTriangle {
  double a3 = 0, a2 = 0;
  bool degenerate = false;
};

bool valid_indices(std::span<const Triangle> triangles, std::size_t positions, std::size_t uvs) {
  for (const auto& t : triangles)
    for (auto v : t)
      if (v >= positions || v >= uvs) return false;
  return true;
}

struct ChartDistortion {
  double stretch_l2 = 1, qc_mean = 1;
};

//! L2 stretch of the chart alone, normalised so that Σ|A2| = ΣA3 over its included triangles, and the
//! area-weighted mean quasi-conformal ratio (scale-free).
ChartDistortion chart_distortion(std::span<const Eigen::Vector3d> positions, std::span<const Triangle> triangles,
                                 std::span<const Eigen::Vector2d> uv, const std::vector<GateTriangle>& tris,
                                 double sum_a3) {
  const double zero3 = metrics_detail::kRelZero * sum_a3;
  double incl_a3 = 0, incl_a2 = 0, l2 = 0, qc = 0;
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    const auto& g = tris[t];
    if (g.degenerate || g.a3 == 0 || g.a3 <= zero3) continue;
    const auto& tri = triangles[t];
    const auto d =
        metrics_detail::triangle_stretch({positions[tri[0]], positions[tri[1]], positions[tri[2]]},
                                            {uv[tri[0]], uv[tri[1]], uv[tri[2]]}, g.a3);
    incl_a3 += g.a3;
    incl_a2 += std::abs(g.a2);
    l2 += 0.5 * (d.big + d.small) * g.a3;
    if (d.small > 0) qc += std::sqrt(d.big / d.small) * g.a3;
  }
  if (!(incl_a3 > 0 && incl_a2 > 0)) return {};
  return {std::sqrt(incl_a2 / incl_a3 * l2 / incl_a3), qc / incl_a3};
}

}  // namespace

ChartGate check_chart(std::span<const Eigen::Vector3d> positions, std::span<const Triangle> triangles,
                      std::span<const Eigen::Vector2d> uv) {
  ChartGate gate;
  if (!valid_indices(triangles, positions.size(), uv.size())) {
    gate.degenerate = triangles.size();  // unusable UVs: fail the gate rather than read out of bounds
    return gate;
  }
  std::vector<GateTriangle> tris(triangles.size());
  double sum_a3 = 0, sum_a2 = 0, signed_a2 = 0;
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    const auto& tri = triangles[t];
    const UvCorners c{uv[tri[0]], uv[tri[1]], uv[tri[2]]};
    tris[t].a3 = metrics_detail::area_3d(Corners3d{positions[tri[0]], positions[tri[1]], positions[tri[2]]});
    const double a2 = metrics_detail::signed_uv_area(c);
    tris[t].a2 = std::isfinite(a2) ? a2 : 0.0;
    tris[t].degenerate = !std::isfinite(a2);  // non-finite UVs count as degenerate
    sum_a3 += tris[t].a3;
    sum_a2 += std::abs(tris[t].a2);
  }
  const double zero2 = metrics_detail::kRelZero * sum_a2;
  std::vector<UvCorners> solid;
  solid.reserve(triangles.size());
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    auto& g = tris[t];
    const double a = std::abs(g.a2);
    g.degenerate = g.degenerate || a == 0 || a <= zero2;
    if (g.degenerate) {
      ++gate.degenerate;
      continue;
    }
    signed_a2 += g.a2;
    const auto& tri = triangles[t];
    solid.push_back({uv[tri[0]], uv[tri[1]], uv[tri[2]]});
  }
  const bool positive = signed_a2 >= 0;
  for (const auto& g : tris)
    if (!g.degenerate && (g.a2 > 0) != positive) ++gate.flipped;
  // A flip-free chart whose boundary proves it injective needs no pair search (about 10x faster on big charts).
  const bool clean = gate.flipped == 0 && gate.degenerate == 0;
  if (!clean || !(metrics_detail::boundary_proves_no_overlap(triangles, uv, positive) ||
                  metrics_detail::boundary_at_one_uv_proves_no_overlap(triangles, uv, positive))) {
    metrics_detail::OverlapSearchOptions search;
    search.stop_at_first = true;
    search.max_tests = ~std::uint64_t{0};
    const auto found = metrics_detail::find_overlapping_pairs(solid, search, nullptr);
    gate.self_overlap = found && found->pairs > 0;
  }
  const ChartDistortion distortion = chart_distortion(positions, triangles, uv, tris, sum_a3);
  gate.stretch_l2 = distortion.stretch_l2;
  gate.qc_mean = distortion.qc_mean;
  return gate;
}

}  // namespace unfold
