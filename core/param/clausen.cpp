#include "param/clausen.h"

#include <array>
#include <cmath>
#include <numbers>

namespace unfold::param_detail {
namespace {

constexpr int kTerms = 30;  //!< series terms: (theta / 2pi)^2 <= 1/4 on [0, pi], so 4^-30 is below rounding

//! zeta(2k) / (k (2k + 1)) for k = 1..kTerms: closed forms for k <= 5, direct sums beyond (tail < 1e-17).
std::array<double, kTerms + 1> series_coefficients() {
  constexpr double pi = std::numbers::pi;
  std::array<double, kTerms + 1> c{};
  const double closed[6] = {0,
                            std::pow(pi, 2) / 6,
                            std::pow(pi, 4) / 90,
                            std::pow(pi, 6) / 945,
                            std::pow(pi, 8) / 9450,
                            std::pow(pi, 10) / 93555};
  for (int k = 1; k <= kTerms; ++k) {
    double zeta = 0.0;
    if (k <= 5) {
      zeta = closed[k];
    } else {
      for (int n = 40; n >= 1; --n) zeta += std::pow(static_cast<double>(n), -2.0 * k);
    }
    c[k] = zeta / (k * (2.0 * k + 1.0));
  }
  return c;
}

//! Cl2 on [0, pi]: theta - theta ln theta + sum_k zeta(2k) / (k (2k+1)) theta (theta / 2pi)^(2k).
double clausen_principal(double theta) {
  static const std::array<double, kTerms + 1> coefficients = series_coefficients();
  if (theta <= 0.0) return 0.0;
  const double q = (theta / (2.0 * std::numbers::pi)) * (theta / (2.0 * std::numbers::pi));
  double sum = 0.0;
  for (int k = kTerms; k >= 1; --k) sum = (sum + coefficients[k]) * q;  // Horner in q
  return theta - theta * std::log(theta) + theta * sum;
}

}  // namespace

double clausen2(double theta) {
  constexpr double two_pi = 2.0 * std::numbers::pi;
  double t = std::fmod(theta, two_pi);
  if (t < 0.0) t += two_pi;
  if (t <= std::numbers::pi) return clausen_principal(t);
  return -clausen_principal(two_pi - t);
}

double lobachevsky(double x) { return 0.5 * clausen2(2.0 * x); }

double im_dilog(double r, double alpha) {
  // Kummer's formula: Im Li2(r e^{ia}) = w ln r + (Cl2(2a) + Cl2(2w) - Cl2(2a + 2w)) / 2 with w = -arg(1 - r
  // e^{ia}), the angle at 1 of the triangle (0, 1, r e^{ia}); no branch cut for alpha in (0, pi).
  const double w = std::atan2(r * std::sin(alpha), 1.0 - r * std::cos(alpha));
  return w * std::log(r) +
         0.5 * (clausen2(2.0 * alpha) + clausen2(2.0 * w) - clausen2(2.0 * alpha + 2.0 * w));
}

}  // namespace unfold::param_detail
