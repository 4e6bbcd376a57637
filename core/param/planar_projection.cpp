#include "param/planar_projection.h"

#include <cmath>
#include <numbers>

#include <Eigen/Geometry>

#include "mesh/plane_basis.h"

namespace unfold {
namespace {

//! Twice the area-weighted normal of the chart (the sum of its triangles' cross products).
Eigen::Vector3d normal_sum(const Chart& chart) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Triangle& t : chart.triangles) {
    const Eigen::Vector3d& a = chart.positions[t[0]];
    sum += (chart.positions[t[1]] - a).cross(chart.positions[t[2]] - a);
  }
  return sum;
}

}  // namespace

bool is_planar(const Chart& chart, double max_degrees) {
  const Eigen::Vector3d sum = normal_sum(chart);
  const double norm = sum.norm();
  if (!(norm > 0.0)) return false;
  const Eigen::Vector3d mean = sum / norm;
  const double min_cos = std::cos(max_degrees * std::numbers::pi / 180.0);
  for (const Triangle& t : chart.triangles) {
    const Eigen::Vector3d& a = chart.positions[t[0]];
    const Eigen::Vector3d n = (chart.positions[t[1]] - a).cross(chart.positions[t[2]] - a);
    const double length = n.norm();
    if (length > 0.0 && n.dot(mean) < min_cos * length) return false;
  }
  return true;
}

std::optional<ChartUv> project_planar(const Chart& chart, double max_degrees) {
  if (!is_planar(chart, max_degrees)) return std::nullopt;
  const Eigen::Vector3d n = normal_sum(chart).normalized();
  const auto [u, v] = plane_basis(n);
  ChartUv out;
  out.uv.reserve(chart.positions.size());
  for (const Eigen::Vector3d& p : chart.positions) out.uv.emplace_back(p.dot(u), p.dot(v));
  out.iterations = 0;
  return out;
}

}  // namespace unfold
