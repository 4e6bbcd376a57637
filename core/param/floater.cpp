#include "param/floater.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "param/fixed_boundary.h"

namespace unfold {
namespace {

using param_detail::DirectedWeight;

constexpr double kMinTanHalf = 1e-8, kMaxTanHalf = 1e8;

//! tan(angle / 2) between a and b, stable near 0 and pi: |a x b| / (|a||b| + a.b), clamped.
double tan_half_angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double la = a.norm(), lb = b.norm();
  const double denom = la * lb + a.dot(b);
  const double num = a.cross(b).norm();
  if (!(denom > 0.0)) return kMaxTanHalf;
  return std::clamp(num / denom, kMinTanHalf, kMaxTanHalf);
}

std::vector<DirectedWeight> mean_value_weights(const Chart& chart) {
  double scale = 0.0;  // length floor: relative to the largest coordinate, so coincident vertices stay finite
  for (const Eigen::Vector3d& p : chart.positions) scale = std::max(scale, p.cwiseAbs().maxCoeff());
  const double min_length = std::max(scale, 1.0) * 1e-12;
  std::vector<DirectedWeight> w;
  w.reserve(6 * chart.triangles.size());
  for (const Triangle& t : chart.triangles)
    for (int k = 0; k < 3; ++k) {
      const VertexIndex i = t[k], j = t[(k + 1) % 3], l = t[(k + 2) % 3];
      const Eigen::Vector3d a = chart.positions[j] - chart.positions[i],
                            b = chart.positions[l] - chart.positions[i];
      const double th = tan_half_angle(a, b);
      w.push_back({i, j, th / std::max(a.norm(), min_length)});
      w.push_back({i, l, th / std::max(b.norm(), min_length)});
    }
  return w;
}

}  // namespace

Result<ChartUv> floater(const Chart& chart, const FloaterOptions& options, RunContext& run) {
  return param_detail::fixed_boundary_map(chart, options.boundary, options.preserve_area,
                                          param_detail::WeightSymmetry::general, mean_value_weights,
                                          "floater", run);
}

namespace param_detail {
std::vector<DirectedWeight> floater_weights(const Chart& chart) { return mean_value_weights(chart); }
}  // namespace param_detail

}  // namespace unfold
