#include "pack/min_area_box.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace unfold {
namespace {

double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

//! Width and height of the points rotated by `angle`.
Eigen::Vector2d extent(const std::vector<Eigen::Vector2d>& points, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(INFINITY), hi = Eigen::Vector2d::Constant(-INFINITY);
  for (const Eigen::Vector2d& p : points) {
    const Eigen::Vector2d q(c * p.x() - s * p.y(), s * p.x() + c * p.y());
    lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
  }
  return hi - lo;
}

//! Turns the rotation by a quarter turn when the rotated box would be taller than wide.
double lay_flat(const std::vector<Eigen::Vector2d>& hull, double angle) {
  const Eigen::Vector2d e = extent(hull, angle);
  return e.y() > e.x() ? angle + std::numbers::pi / 2 : angle;
}

//! Whether p is certainly strictly left of o -> a (beyond the rounding of the cross product).
bool certainly_left(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& p) {
  const double ax = a.x() - o.x(), ay = a.y() - o.y(), px = p.x() - o.x(), py = p.y() - o.y();
  return ax * py - ay * px > 1e-12 * (std::abs(ax * py) + std::abs(ay * px));
}

//! Drops the points certainly inside the polygon of the eight extreme points (along x, y and the diagonals),
//! which cannot be hull vertices (Akl and Toussaint 1978): on a chart's vertices most of them, so that the
//! sort of the monotone chain sees a fraction of the points. The hull is the same.
void drop_inner_points(std::vector<Eigen::Vector2d>& points) {
  constexpr double kDirections[8][2] = {{-1, 0}, {-1, -1}, {0, -1}, {1, -1}, {1, 0}, {1, 1}, {0, 1}, {-1, 1}};
  std::vector<Eigen::Vector2d> corners;  // counter-clockwise: support points of directions turning that way
  for (const auto& d : kDirections) {
    const auto best = std::max_element(points.begin(), points.end(), [&](const auto& a, const auto& b) {
      return d[0] * a.x() + d[1] * a.y() < d[0] * b.x() + d[1] * b.y();
    });
    if (corners.empty() || *best != corners.back()) corners.push_back(*best);
  }
  while (corners.size() > 1 && corners.back() == corners.front()) corners.pop_back();
  if (corners.size() < 3) return;
  std::erase_if(points, [&](const Eigen::Vector2d& p) {
    for (std::size_t i = 0; i < corners.size(); ++i)
      if (!certainly_left(corners[i], corners[(i + 1) % corners.size()], p)) return false;
    return true;
  });
}

}  // namespace

std::vector<Eigen::Vector2d> convex_hull(std::vector<Eigen::Vector2d> points) {
  if (points.size() > 64) drop_inner_points(points);
  std::sort(points.begin(), points.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() != b.x() ? a.x() < b.x() : a.y() < b.y();
  });
  points.erase(std::unique(points.begin(), points.end()), points.end());
  if (points.size() < 3) return points;
  std::vector<Eigen::Vector2d> hull(2 * points.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {  // lower hull
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], points[i]) <= 0) --k;
    hull[k++] = points[i];
  }
  for (std::size_t i = points.size() - 1, lower = k + 1; i-- > 0;) {  // upper hull
    while (k >= lower && cross(hull[k - 2], hull[k - 1], points[i]) <= 0) --k;
    hull[k++] = points[i];
  }
  hull.resize(k - 1);  // the last point repeats the first
  return hull;
}

double min_area_rotation(const std::vector<Eigen::Vector2d>& points) {
  const std::vector<Eigen::Vector2d> hull = convex_hull(points);
  if (hull.size() < 2) return 0.0;
  if (hull.size() == 2) {  // collinear input: lay the segment on the x axis
    const Eigen::Vector2d d = hull[1] - hull[0];
    return -std::atan2(d.y(), d.x());
  }
  const std::size_t n = hull.size();
  // Calipers: for edge i with unit direction d and outward normal, the farthest points along d, along -d and
  // along the inward normal move monotonically around the hull as i advances.
  std::size_t right = 0, top = 0, left = 0;
  double best_area = INFINITY, best_angle = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& p = hull[i];
    const Eigen::Vector2d d = (hull[(i + 1) % n] - p).normalized();
    const Eigen::Vector2d normal(-d.y(), d.x());  // points into the hull (counter-clockwise order)
    if (i == 0) right = top = left = 1 % n;
    auto along = [&](std::size_t j) { return (hull[j] - p).dot(d); };
    auto up = [&](std::size_t j) { return (hull[j] - p).dot(normal); };
    while (along((right + 1) % n) > along(right)) right = (right + 1) % n;
    if (i == 0) top = right;
    while (up((top + 1) % n) > up(top)) top = (top + 1) % n;
    if (i == 0) left = top;
    while (along((left + 1) % n) < along(left)) left = (left + 1) % n;
    const double area = (along(right) - along(left)) * up(top);
    if (area < best_area) best_area = area, best_angle = -std::atan2(d.y(), d.x());
  }
  return lay_flat(hull, best_angle);
}

}  // namespace unfold
