#include "param/harmonic.h"

#include <Eigen/Geometry>
#include <algorithm>

#include "param/fixed_boundary.h"

namespace unfold {
namespace {

using param_detail::DirectedWeight;

//! Triangles thinner than this (twice the area over the sum of squared edge lengths) get a regularized
//! weight.
constexpr double kMinShape = 1e-8;

std::vector<DirectedWeight> cotangent_weights(const Chart& chart) {
  std::vector<DirectedWeight> w;
  w.reserve(6 * chart.triangles.size());
  for (const Triangle& t : chart.triangles) {
    const Eigen::Vector3d &p0 = chart.positions[t[0]], &p1 = chart.positions[t[1]],
                          &p2 = chart.positions[t[2]];
    const double twice_area = (p1 - p0).cross(p2 - p0).norm();
    const double size = (p1 - p0).squaredNorm() + (p2 - p1).squaredNorm() + (p0 - p2).squaredNorm();
    if (!(size > 0.0)) continue;  // all corners coincide
    const double denom = std::max(twice_area, kMinShape * size);
    const Eigen::Vector3d* p[3] = {&p0, &p1, &p2};
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d& pk = *p[k];
      const double half_cot = 0.5 * (*p[(k + 1) % 3] - pk).dot(*p[(k + 2) % 3] - pk) / denom;
      const VertexIndex i = t[(k + 1) % 3], j = t[(k + 2) % 3];
      w.push_back({i, j, half_cot});
      w.push_back({j, i, half_cot});
    }
  }
  return w;
}

}  // namespace

Result<ChartUv> harmonic(const Chart& chart, const HarmonicOptions& options, RunContext& run) {
  return param_detail::fixed_boundary_map(chart, options.boundary, options.preserve_area,
                                          param_detail::WeightSymmetry::symmetric, cotangent_weights,
                                          "harmonic", run);
}

namespace param_detail {
std::vector<DirectedWeight> harmonic_weights(const Chart& chart) { return cotangent_weights(chart); }
}  // namespace param_detail

}  // namespace unfold
