#pragma once
//! Clausen's integral Cl2 and Lobachevsky's function, the closed forms of the angle integrals in the convex
//! energies of discrete conformal maps (cetm: sum of Lobachevsky terms; circle_patterns: Im Li2 of the kite).

namespace unfold::param_detail {

//! Cl2(theta) = -integral_0^theta log|2 sin(t/2)| dt, 2pi-periodic and odd; accurate to ~1e-15 everywhere.
double clausen2(double theta);

//! Lobachevsky's function L(x) = -integral_0^x log|2 sin t| dt = Cl2(2x) / 2.
double lobachevsky(double x);

//! Im Li2(r e^{i alpha}) for r > 0, from Clausen values (no series in r): its x-derivative at r = e^x is
//! -arg(1 - r e^{i alpha}), the kite angle of the circle-pattern energy.
double im_dilog(double r, double alpha);

}  // namespace unfold::param_detail
