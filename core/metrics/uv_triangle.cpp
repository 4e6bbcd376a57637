#include "metrics/uv_triangle.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace unfold::metrics_detail {
namespace {

double angle_3d(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

double angle_2d(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return std::atan2(std::abs(a.x() * b.y() - a.y() * b.x()), a.dot(b));
}

//! Does the normal of edge (e0 -> e1) separate the triangles, i.e. do their projections overlap by no
//! more than tol × |normal|?
bool separates(const Eigen::Vector2d& e0, const Eigen::Vector2d& e1, const UvCorners& a, const UvCorners& b,
               double tol) {
  const Eigen::Vector2d n(e0.y() - e1.y(), e1.x() - e0.x());
  double amin = n.dot(a[0]), amax = amin, bmin = n.dot(b[0]), bmax = bmin;
  for (int k = 1; k < 3; ++k) {
    const double pa = n.dot(a[k]), pb = n.dot(b[k]);
    amin = std::min(amin, pa);
    amax = std::max(amax, pa);
    bmin = std::min(bmin, pb);
    bmax = std::max(bmax, pb);
  }
  return std::min(amax, bmax) - std::max(amin, bmin) <= tol * n.norm();
}

bool separates_on_axis(int axis, const UvCorners& a, const UvCorners& b, double tol) {
  const auto lo = [axis](const UvCorners& t) { return std::min({t[0][axis], t[1][axis], t[2][axis]}); };
  const auto hi = [axis](const UvCorners& t) { return std::max({t[0][axis], t[1][axis], t[2][axis]}); };
  return std::min(hi(a), hi(b)) - std::max(lo(a), lo(b)) <= tol;
}

bool edges_separate(const UvCorners& t, const UvCorners& a, const UvCorners& b, double tol) {
  for (int k = 0; k < 3; ++k)
    if (separates(t[k], t[(k + 1) % 3], a, b, tol)) return true;
  return false;
}

}  // namespace

double js_round(double x) { return std::floor(x + 0.5); }

double signed_uv_area(const UvCorners& uv) {
  return 0.5 * ((uv[1].x() - uv[0].x()) * (uv[2].y() - uv[0].y()) -
                (uv[1].y() - uv[0].y()) * (uv[2].x() - uv[0].x()));
}

double area_3d(const Corners3d& p) {
  const double a = 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).norm();
  return std::isfinite(a) ? a : 0.0;
}

TriangleDistortion triangle_stretch(const Corners3d& q, const UvCorners& uv, double a3) {
  const double s1 = uv[0].x(), t1 = uv[0].y(), s2 = uv[1].x(), t2 = uv[1].y(), s3 = uv[2].x(), t3 = uv[2].y();
  const double twice_a2 = (s2 - s1) * (t3 - t1) - (s3 - s1) * (t2 - t1);
  const double inv = 1.0 / twice_a2;
  const Eigen::Vector3d ss = (q[0] * (t2 - t3) + q[1] * (t3 - t1) + q[2] * (t1 - t2)) * inv;
  const Eigen::Vector3d st = (q[0] * (s3 - s2) + q[1] * (s1 - s3) + q[2] * (s2 - s1)) * inv;
  const double a = ss.squaredNorm(), b = ss.dot(st), c = st.squaredNorm();
  TriangleDistortion d;
  d.big = 0.5 * (a + c + std::sqrt((a - c) * (a - c) + 4 * b * b));
  // Γ·γ = A3/|A2| exactly, which gives γ² stably.
  const double ratio = a3 / std::abs(0.5 * twice_a2);
  d.small = d.big > 0 ? ratio * ratio / d.big : 0.0;
  d.qc = d.small > 0 ? std::sqrt(d.big / d.small) : INFINITY;
  return d;
}

TriangleDistortion triangle_distortion(const Corners3d& q, const UvCorners& uv, double a3) {
  TriangleDistortion d = triangle_stretch(q, uv, a3);
  const double a0 = angle_3d(q[1] - q[0], q[2] - q[0]);
  const double a1 = angle_3d(q[0] - q[1], q[2] - q[1]);
  const double b0 = angle_2d(uv[1] - uv[0], uv[2] - uv[0]);
  const double b1 = angle_2d(uv[0] - uv[1], uv[2] - uv[1]);
  const double a2 = std::numbers::pi - a0 - a1, b2 = std::numbers::pi - b0 - b1;
  d.angle_error_deg =
      (std::abs(a0 - b0) + std::abs(a1 - b1) + std::abs(a2 - b2)) * (180.0 / std::numbers::pi / 3);
  return d;
}

bool uv_triangles_overlap(const UvCorners& a, const UvCorners& b, double rel) {
  double m = 0;
  for (int k = 0; k < 3; ++k)
    m = std::max({m, std::abs(a[k].x()), std::abs(a[k].y()), std::abs(b[k].x()), std::abs(b[k].y())});
  const double tol = rel * m;
  if (separates_on_axis(0, a, b, tol) || separates_on_axis(1, a, b, tol)) return false;
  return !edges_separate(a, a, b, tol) && !edges_separate(b, a, b, tol);
}

}  // namespace unfold::metrics_detail
