#include "segment/coplanar_charts.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

namespace unfold {
namespace {

double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.dot(b), -1.0, 1.0));
}

//! A group of joined charts: the sum of its faces' area-weighted normals and a bound on how far (radians)
//! any of its faces turns from the group's mean normal.
struct Group {
  Eigen::Vector3d normal_sum = Eigen::Vector3d::Zero();
  double spread = 0.0;
  bool planar = true;
  Eigen::Vector3d mean() const { return normal_sum.normalized(); }
};

std::uint32_t find(std::vector<std::uint32_t>& parent, std::uint32_t c) {
  while (parent[c] != c) c = parent[c] = parent[parent[c]];
  return c;
}

//! Per chart: its normal sum and the largest angle of its faces to its mean normal.
std::vector<Group> chart_groups(const Topology& topology, const std::vector<FaceIndex>& chart_of,
                                std::uint32_t chart_count, double max_angle) {
  std::vector<Group> groups(chart_count);
  for (FaceIndex f = 0; f < chart_of.size(); ++f)
    if (chart_of[f] != kNone) groups[chart_of[f]].normal_sum += topology.areas[f] * topology.normals[f];
  for (FaceIndex f = 0; f < chart_of.size(); ++f) {
    if (chart_of[f] == kNone) continue;
    Group& g = groups[chart_of[f]];
    g.spread = g.normal_sum.norm() > 0.0 ? std::max(g.spread, angle_between(topology.normals[f], g.mean()))
                                         : std::numbers::pi;
  }
  for (Group& g : groups) g.planar = g.normal_sum.norm() > 0.0 && g.spread <= max_angle;
  return groups;
}

}  // namespace

std::vector<std::uint8_t> join_coplanar_charts(const Topology& topology, std::vector<FaceIndex>& chart_of,
                                               std::uint32_t chart_count, double max_degrees) {
  const double max_angle = max_degrees * std::numbers::pi / 180.0;
  std::vector<Group> groups = chart_groups(topology, chart_of, chart_count, max_angle);
  std::vector<std::uint32_t> parent(chart_count);
  std::iota(parent.begin(), parent.end(), 0u);
  std::vector<std::uint8_t> planar(chart_count, 0);
  for (std::uint32_t c = 0; c < chart_count; ++c) planar[c] = groups[c].planar;
  for (FaceIndex f = 0; f < chart_of.size(); ++f) {  // edges in face order: the same joins every run
    if (chart_of[f] == kNone || !groups[chart_of[f]].planar) continue;
    for (FaceIndex g : topology.neighbor[f]) {
      if (g == kNone || chart_of[g] == kNone || !groups[chart_of[g]].planar) continue;
      std::uint32_t a = find(parent, chart_of[f]), b = find(parent, chart_of[g]);
      if (a == b) continue;
      // The union's faces lie within each part's spread of that part's mean, and so within this of the
      // union's mean (a bound, so joins never drift across a gentle curve chart by chart).
      const Eigen::Vector3d mean = (groups[a].normal_sum + groups[b].normal_sum).normalized();
      const double spread = std::max(angle_between(groups[a].mean(), mean) + groups[a].spread,
                                     angle_between(groups[b].mean(), mean) + groups[b].spread);
      if (!(spread <= max_angle)) continue;
      if (b < a) std::swap(a, b);  // the lower id survives
      parent[b] = a;
      groups[a].normal_sum += groups[b].normal_sum;
      groups[a].spread = spread;
    }
  }
  for (FaceIndex& c : chart_of)
    if (c != kNone) c = find(parent, c);
  return planar;
}

}  // namespace unfold
