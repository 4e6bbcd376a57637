#pragma once
//! Discrete conformal maps via circle patterns (Kharevych, Springborn & Schröder 2006). Every triangle gets
//! a circle (in the plane: its circumcircle); two triangles sharing an edge e meet at an intersection angle
//! theta_e (in 3D: the sum of the two angles opposite e, which is < pi exactly when e is Delaunay). Steps:
//!  0. the chart's intrinsic Delaunay triangulation (intrinsic_delaunay.h: same vertices and metric, edges
//!     flipped until Delaunay), so that no 3D angle sum is >= pi; steps 1-3 work on its triangles.
//!  1. theta: the least-squares closest angles to the 3D ones subject to the flatness constraints, the kite
//!     angles pi - theta_e summing to 2pi around every interior vertex, and the boundary: by default every
//!     boundary vertex's angle sum (a linear function of theta) set to that of cetm's flat metric, else
//!     (free boundary) only sum theta = pi #triangles, without which the radii problem has no solution.
//!     Solved as one sparse SPD system (A A^T) lambda = r, theta = theta* + A^T lambda, with residual
//!     refinement. SIMPLIFICATION of the paper's bounded QP: the bounds min_angle <= theta_e, pi - theta_e
//!     are enforced by clamping the targets and then by an active set that only grows (an edge that leaves
//!     the bounds is fixed on its bound and the system re-solved); the paper solves the QP with bounds
//!     exactly. After step 0 only nearly cocircular edges reach the upper bound pi - min_angle; such an
//!     interior edge is not clamped there but set to pi: its two triangles are cocircular and share one
//!     circle (the paper's merged faces; every quad of a regular grid is such a pair). Clamped instead,
//!     its kite is degenerate, the radii energy 1/min_angle stiff, and Newton stalled on regular grids.
//!  2. radii: rho = log r per circle (a triangle, or a cyclic polygon of merged triangles) minimizes the
//!     paper's convex energy (Im Li2 terms), whose gradient is pi minus the circle's angle sum, the angle at
//!     the corner opposite an edge between two circles being the kite half-angle
//!     phi(rho_other - rho_own, theta_e) and opposite a boundary edge theta_e itself. Newton with a
//!     backtracking line search from the circumradii, one radius held fixed (the energy sees differences),
//!     the Hessian's pattern analysed once.
//!  3. layout: triangle angles from (rho, theta) (inside a polygon from the triangle sums, ear by ear),
//!     lengths l_e = 2 r sin(angle opposite), layout_from_lengths of the (intrinsic) triangles; the chart's
//!     triangles take the UVs of their vertices.
//!
//! Guarantees: every angle of the working triangles lies in (0, pi) by construction, so the converged metric
//! has no degenerate or flipped triangle and its layout is flip-free; interior angle sums are 2pi; a planar
//! chart maps to itself up to the clamping of nearly cocircular edges (L2 stretch 1 to 1e-6 on a jittered
//! grid; exact when every kite angle exceeds min_angle or is cocircular to 1e-4: regular rectangle grids,
//! cylinder and cone patches, in floats too). Boundary: cetm's turning angles (so the map is close
//! to cetm's: L2 within 1 % on scan charts), or free. Does not guarantee: a solution when the clamped angles
//! admit none (unprocessable), global injectivity of the boundary, or flip-free chart triangles where the
//! intrinsic triangulation differs from the chart's (a chart triangle is then not a union of laid-out ones;
//! on smooth charts none flipped). Cost: one cetm solve (boundary), the flips, one SPD factorization per
//! active-set round (1-4, one analysis) for the angles, then Newton on one radius per circle (2-15 steps,
//! one analysis). 1M-triangle bump lattice (DISABLED_MillionTriangleDisc, same load for both): 22.1 s, was
//! 22.5 s, where LSCM takes 4.9 s; bump_1m.glb (a height field over a regular grid, whole run of the debug
//! driver): 23.2 s, was 25.6 s (flips 1.5 s, cetm 4.6 s, angles 12 s in 4 rounds, radii 5 s in 2 steps,
//! layout 0.9 s). The two sparse factorizations dominate; earlier figures (30-49 s) were a loaded machine.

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
  //! margin from the degenerate kites of nearly cocircular edges (and of non-Delaunay ones when
  //! intrinsic_delaunay is off). Smaller keeps more of the 3D angles but makes the radii energy stiffer
  //! (1e-6 fails to converge on a jittered hemisphere; 1e-2 leaves 1e-2 edge-length errors on a planar grid).
  double min_angle = 1e-3;
  //! Work on the chart's intrinsic Delaunay triangulation (same vertices and metric, edges flipped until
  //! Delaunay) instead of its own triangles: without it, non-Delaunay edges are clamped and distort.
  bool intrinsic_delaunay = true;
  //! Prescribe every boundary vertex's angle sum from cetm's flat metric (the conformal map whose scale is 1
  //! along the boundary) instead of leaving the boundary free. Free, the least-squares angles put the
  //! curvature's turning wherever it changes theta least, which on irregular charts gives L2 stretch of
  //! several times LSCM's; prescribed, the map follows cetm's boundary. Costs one cetm solve. Where cetm
  //! finds no metric (unprocessable: strong noise), the boundary is left free.
  bool boundary_from_cetm = true;
};

//! ChartUv::iterations are the radii's Newton steps, ChartUv::residual the final max |pi - angle sum| over
//! triangles. Preconditions (checked): the chart is a disc (one boundary loop) with >= 1 triangle, no
//! degenerate 3D triangle, options in range. One triangle is laid out isometrically.
Result<ChartUv> circle_patterns(const Chart& chart, const CirclePatternsOptions& options, RunContext& run);

}  // namespace unfold
