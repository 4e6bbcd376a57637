#include "pack/chart_mask.h"

#include <algorithm>
#include <cmath>

namespace unfold {
namespace {

//! Marks the texels of the closed triangle abc grown by kMaskSlack (separating axes: the box axes through the
//! scan range, the three edge normals per texel).
void mark_triangle(const Eigen::Vector2d& a0, const Eigen::Vector2d& b0, const Eigen::Vector2d& c0, Bitmap& out) {
  const Eigen::Vector2d lo = a0.cwiseMin(b0).cwiseMin(c0), hi = a0.cwiseMax(b0).cwiseMax(c0);
  const int x0 = std::max(0, floor_to_int(lo.x() - kMaskSlack));
  const int y0 = std::max(0, floor_to_int(lo.y() - kMaskSlack));
  const int x1 = std::min(out.width() - 1, floor_to_int(hi.x() + kMaskSlack));
  const int y1 = std::min(out.height() - 1, floor_to_int(hi.y() + kMaskSlack));
  const double area2 = (b0 - a0).x() * (c0 - a0).y() - (b0 - a0).y() * (c0 - a0).x();
  const double longest = std::max({(b0 - a0).norm(), (c0 - b0).norm(), (a0 - c0).norm()});
  if (!(std::abs(area2) > 1e-9 * std::max(longest * longest, 1e-30))) {  // degenerate: keep its whole box
    for (int y = y0; y <= y1; ++y) out.set_run(y, x0, x1);
    return;
  }
  const Eigen::Vector2d& a = a0;
  const Eigen::Vector2d& b = area2 > 0 ? b0 : c0;
  const Eigen::Vector2d& c = area2 > 0 ? c0 : b0;
  const Eigen::Vector2d v[3] = {a, b, c};
  Eigen::Vector2d n[3];
  double off[3];
  for (int k = 0; k < 3; ++k) {  // inside: n . p + off >= 0, with |n| = 1
    const Eigen::Vector2d e = v[(k + 1) % 3] - v[k];
    n[k] = Eigen::Vector2d(-e.y(), e.x()).normalized();
    off[k] = -n[k].dot(v[k]) + kMaskSlack;
  }
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      bool touches = true;
      for (int k = 0; k < 3 && touches; ++k) {  // the texel corner furthest along n
        const double px = n[k].x() > 0 ? x + 1.0 : x, py = n[k].y() > 0 ? y + 1.0 : y;
        touches = n[k].x() * px + n[k].y() * py + off[k] >= 0.0;
      }
      if (touches) out.set(x, y);
    }
}

}  // namespace

std::array<int, 2> mask_dims(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, int max_side) {
  const Eigen::Vector2d size = hi - lo + Eigen::Vector2d::Constant(3 * kMaskSlack);
  if (!(size.x() < max_side && size.y() < max_side)) return {0, 0};
  return {floor_to_int(size.x()) + 1, floor_to_int(size.y()) + 1};
}

std::array<int, 2> mask_size(const std::vector<Eigen::Vector2d>& points, double rotation, double scale,
                             int max_side) {
  if (points.empty()) return {0, 0};
  const double c = std::cos(rotation), s = std::sin(rotation);
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(INFINITY), hi = Eigen::Vector2d::Constant(-INFINITY);
  for (const Eigen::Vector2d& p : points) {
    const Eigen::Vector2d q = turned_point(p, c, s, scale);
    lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
  }
  return mask_dims(lo, hi, max_side);
}

ChartMask rasterize_chart(const std::vector<Eigen::Vector2d>& points,
                          const std::vector<std::array<std::uint32_t, 3>>& triangles, double rotation,
                          double scale, int max_side) {
  ChartMask mask;
  const double c = std::cos(rotation), s = std::sin(rotation);
  std::vector<Eigen::Vector2d> q(points.size());
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(INFINITY), hi = Eigen::Vector2d::Constant(-INFINITY);
  for (std::size_t i = 0; i < points.size(); ++i) {
    q[i] = turned_point(points[i], c, s, scale);
    lo = lo.cwiseMin(q[i]), hi = hi.cwiseMax(q[i]);
  }
  if (points.empty()) return mask;
  mask.shift = Eigen::Vector2d::Constant(2 * kMaskSlack) - lo;
  const auto [width, height] = mask_dims(lo, hi, max_side);
  if (width == 0) return mask;
  mask.bits = Bitmap(width, height);
  for (Eigen::Vector2d& p : q) p += mask.shift;
  for (const auto& t : triangles)
    if (t[0] < q.size() && t[1] < q.size() && t[2] < q.size()) mark_triangle(q[t[0]], q[t[1]], q[t[2]], mask.bits);
  return mask;
}

}  // namespace unfold
