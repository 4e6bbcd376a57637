#pragma once
//! Discrete conformal maps via circle patterns (Kharevych, Springborn & Schröder 2006). Every triangle gets
//! a circle (in the plane: its circumcircle); two triangles sharing an edge e meet at an intersection angle
//! theta_e (in 3D: the sum of the two angles opposite e, which is < pi exactly when e is Delaunay). Steps:
//!  1. theta: the least-squares closest angles to the 3D ones subject to the flatness constraints, the kite
//!     angles pi - theta_e summing to 2pi around every interior vertex, and sum theta = pi #triangles (the
//!     radii problem below has a solution only then). Solved as one sparse SPD system (A A^T) lambda = r,
//!     theta = theta* + A^T lambda. SIMPLIFICATION of the paper's bounded QP: the bounds
//!     min_angle <= theta_e, pi - theta_e are enforced by clamping the targets and then by an active set that
//!     only grows (an edge that leaves the bounds is fixed on its bound and the system re-solved); the paper
//!     solves the QP with bounds exactly. Non-Delaunay edges (theta* >= pi) are the ones clamped.
//!  2. radii: rho = log r per triangle minimizes the paper's convex energy (Im Li2 terms), whose gradient is
//!     pi minus the triangle's angle sum, the angle at the corner opposite an interior edge being the kite
//!     half-angle phi(rho_other - rho_own, theta_e) and opposite a boundary edge theta_e itself. Newton with
//!     a backtracking line search, one radius held fixed (the energy only sees differences).
//!  3. layout: triangle angles from (rho, theta), lengths l_e = 2 r sin(angle opposite), layout_from_lengths.
//!
//! Guarantees: every triangle angle lies in (0, pi) by construction, so the converged metric has no
//! degenerate or flipped triangle and the layout of a disc is flip-free; interior angle sums are 2pi; a
//! planar chart whose edges are all strictly Delaunay maps to itself. Free boundary: boundary vertices have
//! no constraint. Does not guarantee: a solution when the clamped angles admit none (unprocessable), global
//! injectivity of the boundary, or exactness on charts with non-Delaunay or cocircular (theta* = pi) edges,
//! whose clamped angles are a small distortion of order min_angle.
//! Cost: one SPD solve per active-set round (2-3 on smooth meshes) for the angles, then Newton on one radius
//! per triangle (9-20 steps from the 3D circumradii, the first ones damped): a 1M-triangle disc takes ~25 s
//! of CPU (74 s wall on the loaded test machine) against LSCM's 6 s.

#include "common/result.h"
#include "common/run_context.h"
#include "mesh/chart.h"

namespace unfold {

struct CirclePatternsOptions {
  //! Scale the result so that its UV area equals the chart's 3D area (texel density is then uniform).
  bool preserve_area = true;
  //! At most this many Newton steps for the radii (each one sparse Cholesky factorization).
  int max_iterations = 50;
  //! Stop when every triangle's angle sum is within this of pi (radians).
  double tolerance = 1e-10;
  //! Intersection angles and kite angles are kept at least this far from 0 (radians, in (0, pi/4)): the
  //! margin from the degenerate kites of cocircular or non-Delaunay edges. Smaller is closer to the 3D angles
  //! but makes the radii energy stiffer (spot_head_open: 1e-3 -> qc 1.0795 in 43 Newton steps, 1e-2 -> 1.0797
  //! in 19, 1e-1 -> 1.0860 in 7).
  double min_angle = 1e-2;
};

//! ChartUv::iterations are the radii's Newton steps, ChartUv::residual the final max |pi - angle sum| over
//! triangles. Preconditions (checked): the chart is a disc (one boundary loop) with >= 1 triangle, no
//! degenerate 3D triangle, options in range. One triangle is laid out isometrically.
Result<ChartUv> circle_patterns(const Chart& chart, const CirclePatternsOptions& options, RunContext& run);

}  // namespace unfold
