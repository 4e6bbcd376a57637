#include "param/bff_curve.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace unfold::param_detail {
namespace {

//! Sum of the central angles of chords of lengths `chords` in a circle of radius r (each 2 asin(l / 2r)).
double central_angle_sum(const std::vector<double>& chords, double r) {
  double sum = 0.0;
  for (const double l : chords) sum += 2.0 * std::asin(std::min(1.0, l / (2.0 * r)));
  return sum;
}

//! The central angle of each chord, scaled to sum to exactly 2 pi; empty when no inscribed polygon
//! contains the centre.
std::vector<double> central_angles(const std::vector<double>& chords) {
  double total = 0.0, longest = 0.0;
  for (const double l : chords) total += l, longest = std::max(longest, l);
  // The sum decreases with r; asin(x) >= x puts the root above total / 2 pi, asin(x) <= x pi / 2 below
  // total / 4, and no chord may exceed the diameter.
  double lo = std::max(0.5 * longest, total / (2.0 * std::numbers::pi)), hi = std::max(lo, 0.25 * total);
  if (central_angle_sum(chords, lo) < 2.0 * std::numbers::pi) return {};
  for (int step = 0; step < 200; ++step) {
    const double mid = 0.5 * (lo + hi);
    if (!(mid > lo && mid < hi)) break;
    (central_angle_sum(chords, mid) >= 2.0 * std::numbers::pi ? lo : hi) = mid;
  }
  const double r = 0.5 * (lo + hi);
  std::vector<double> theta(chords.size());
  double sum = 0.0;
  for (std::size_t k = 0; k < chords.size(); ++k)
    sum += theta[k] = 2.0 * std::asin(std::min(1.0, chords[k] / (2.0 * r)));
  for (double& t : theta) t *= 2.0 * std::numbers::pi / sum;
  return theta;
}

//! Central angles proportional to the lengths: the fallback placement by arc length.
std::vector<double> arc_length_angles(const std::vector<double>& chords) {
  double total = 0.0;
  for (const double l : chords) total += l;
  std::vector<double> theta(chords.size());
  for (std::size_t k = 0; k < chords.size(); ++k) theta[k] = 2.0 * std::numbers::pi * chords[k] / total;
  return theta;
}

}  // namespace

Result<std::vector<Eigen::Vector2d>> closed_curve(const std::vector<double>& exterior_angles,
                                                  const std::vector<double>& target_lengths,
                                                  const std::vector<double>& metric_lengths) {
  const std::size_t n = exterior_angles.size();
  if (n < 3 || target_lengths.size() != n || metric_lengths.size() != n)
    return fail(Errc::internal, "bff: boundary curve data of inconsistent sizes");
  std::vector<Eigen::Vector2d> tangent(n);
  double phi = 0.0;
  Eigen::Matrix2d m = Eigen::Matrix2d::Zero();
  Eigen::Vector2d gap = Eigen::Vector2d::Zero();
  for (std::size_t k = 0; k < n; ++k) {
    if (k > 0) phi += exterior_angles[k];
    tangent[k] = Eigen::Vector2d(std::cos(phi), std::sin(phi));
    m += metric_lengths[k] * tangent[k] * tangent[k].transpose();
    gap += target_lengths[k] * tangent[k];
  }
  const double scale = m.trace();
  if (!(std::abs(m.determinant()) > 1e-12 * scale * scale))
    return fail(Errc::unprocessable, "bff: the boundary's tangents do not span the plane");
  const Eigen::Vector2d mu = m.inverse() * gap;
  std::vector<Eigen::Vector2d> curve(n);
  Eigen::Vector2d at = Eigen::Vector2d::Zero();
  for (std::size_t k = 0; k < n; ++k) {
    const double length = target_lengths[k] - metric_lengths[k] * tangent[k].dot(mu);
    if (!(length > 0.0))
      return fail(Errc::unprocessable, "bff: closing the boundary curve needs a non-positive edge length");
    curve[k] = at;
    at += length * tangent[k];
  }
  return curve;
}

std::vector<Eigen::Vector2d> inscribed_polygon(const std::vector<double>& chord_lengths) {
  std::vector<double> theta = central_angles(chord_lengths);
  double radius = 0.0;
  if (theta.empty()) {
    theta = arc_length_angles(chord_lengths);
    for (const double l : chord_lengths) radius += l;
    radius /= 2.0 * std::numbers::pi;
  } else {
    // The radius back from the angles, averaged over the chords (each gives l / (2 sin(theta / 2))).
    for (std::size_t k = 0; k < theta.size(); ++k)
      radius += chord_lengths[k] / (2.0 * std::sin(0.5 * theta[k]));
    radius /= static_cast<double>(theta.size());
  }
  std::vector<Eigen::Vector2d> polygon(theta.size());
  double angle = 0.0;
  for (std::size_t k = 0; k < theta.size(); ++k) {
    polygon[k] = radius * Eigen::Vector2d(std::cos(angle), std::sin(angle));
    angle += theta[k];
  }
  return polygon;
}

std::vector<double> inscribed_exterior_angles(const std::vector<double>& chord_lengths) {
  std::vector<double> theta = central_angles(chord_lengths);
  if (theta.empty()) theta = arc_length_angles(chord_lengths);
  const std::size_t n = theta.size();
  std::vector<double> turn(n);
  for (std::size_t k = 0; k < n; ++k) turn[k] = 0.5 * (theta[(k + n - 1) % n] + theta[k]);
  return turn;
}

}  // namespace unfold::param_detail
