// halve_planar_chart: a planar chart cut across the middle of its minimum-area box, in its own plane.
#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "mesh/plane_basis.h"
#include "pack/min_area_box.h"
#include "segment/segment.h"

namespace unfold {
namespace {

//! Per face (in the order of `faces`), the side of the middle of the long side of the faces' minimum-area
//! box in their mean plane it falls on (0 or 1); nothing when the box is longer than max_aspect times its
//! width or has no area.
std::optional<std::vector<std::uint8_t>> sides_of(const Topology& topology, std::span<const FaceIndex> faces,
                                                  double max_aspect) {
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  for (FaceIndex f : faces) n += topology.areas[f] * topology.normals[f];
  if (!(n.norm() > 0.0)) return std::nullopt;
  n.normalize();
  const auto [u, v] = plane_basis(n);
  std::vector<Eigen::Vector2d> points;  // three per face
  for (FaceIndex f : faces)
    for (VertexIndex p : topology.faces[f])
      points.emplace_back(topology.positions[p].dot(u), topology.positions[p].dot(v));
  const double turn = min_area_rotation(points), cs = std::cos(turn), sn = std::sin(turn);
  const auto along = [&](const Eigen::Vector2d& p) {
    return cs * p.x() - sn * p.y();
  };  // the box's long side
  const auto across = [&](const Eigen::Vector2d& p) { return sn * p.x() + cs * p.y(); };
  double lo = INFINITY, hi = -INFINITY, bottom = INFINITY, top = -INFINITY;
  for (const Eigen::Vector2d& p : points) {
    lo = std::min(lo, along(p)), hi = std::max(hi, along(p));
    bottom = std::min(bottom, across(p)), top = std::max(top, across(p));
  }
  if (!(top > bottom) || hi - lo > max_aspect * (top - bottom)) return std::nullopt;
  const double middle = 0.5 * (lo + hi);
  std::vector<std::uint8_t> side(faces.size());
  for (std::size_t k = 0; k < faces.size(); ++k)
    side[k] = along((points[3 * k] + points[3 * k + 1] + points[3 * k + 2]) / 3.0) >= middle;
  return side;
}

}  // namespace

std::optional<std::vector<std::vector<FaceIndex>>> halve_planar_chart(const Topology& topology,
                                                                      std::span<const FaceIndex> faces,
                                                                      double max_aspect) {
  const auto side = sides_of(topology, faces, max_aspect);
  if (!side || std::count(side->begin(), side->end(), 1) == 0 ||
      std::count(side->begin(), side->end(), 0) == 0)
    return std::nullopt;
  const auto local = [&](FaceIndex f) {
    const auto it = std::lower_bound(faces.begin(), faces.end(), f);
    return it != faces.end() && *it == f ? std::size_t(it - faces.begin()) : faces.size();
  };
  std::vector<std::vector<FaceIndex>> parts;
  std::vector<std::uint8_t> seen(faces.size(), 0);
  for (std::size_t k = 0; k < faces.size(); ++k) {  // connected parts of each side, by their first face
    if (seen[k]) continue;
    std::vector<FaceIndex>& part = parts.emplace_back();
    std::vector<std::size_t> stack = {k};
    seen[k] = 1;
    while (!stack.empty()) {
      const std::size_t i = stack.back();
      stack.pop_back();
      part.push_back(faces[i]);
      for (FaceIndex g : topology.neighbor[faces[i]]) {
        const std::size_t j = g == kNone ? faces.size() : local(g);
        if (j < faces.size() && !seen[j] && (*side)[j] == (*side)[i]) seen[j] = 1, stack.push_back(j);
      }
    }
    std::sort(part.begin(), part.end());
  }
  return parts;
}

}  // namespace unfold
