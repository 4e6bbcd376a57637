#pragma once
//! Spectral conformal parameterization (Mullen, Tong, Alliez & Desbrun 2008): free boundary and no pins. The
//! UVs x minimize the LSCM conformal energy E_C(x) = E_D(x) - A(x) (Dirichlet energy minus signed UV area)
//! subject to x^T B x = 1 and a B-weighted boundary centroid at the origin, B the lumped boundary-length
//! mass: x is the smallest non-trivial generalized eigenvector of (L_C, B). Unlike `lscm` the result does not
//! depend on which vertices are pinned; it is exact (up to a similarity) on planar charts.
//!
//! Solved by inverse power iteration on one CHOLMOD factorization of L_C + sigma B (a tiny shift that makes
//! the matrix definite without moving the eigenvectors), with the translations (the null space of L_C)
//! projected out after every step. `iterations` and `residual` (the eigenpair's backward error) report it.

#include "common/result.h"
#include "common/run_context.h"
#include "mesh/chart.h"

namespace unfold {

struct ScpOptions {
  //! Scale the result so that its UV area equals the chart's 3D area (texel density is then uniform).
  bool preserve_area = true;
  //! At most this many inverse power iterations (each one back-substitution with the same factorization).
  int max_iterations = 200;
  //! Stop once the backward error |L x - lambda B x| / ((|L| + lambda |B|) |x|) is at most this and the last
  //! step no longer halved it.
  double tolerance = 1e-12;
};

//! Preconditions (checked): chart is a disc (one boundary loop) with >= 1 triangle. One triangle is laid out
//! isometrically.
Result<ChartUv> scp(const Chart& chart, const ScpOptions& options, RunContext& run);

}  // namespace unfold
