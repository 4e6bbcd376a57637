#pragma once
//! The ASAP-ARAP hybrid of Liu et al. 2008 ("A local/global approach to mesh parameterization", section 5):
//! minimizes sum_t area_t (|J_t - L_t|_F^2 + rigidity (a_t^2 + b_t^2 - 1)^2) over the UVs and one scaled
//! rotation L_t = [a -b; b a] per triangle, from an LSCM start. rigidity 0 only asks L_t to be a similarity
//! (as-similar-as-possible: conformal, LSCM's angles); a large rigidity asks it to be a rotation (ARAP:
//! isometric). In between it trades a little angle distortion for much less area distortion.
//! Local step: per triangle the exact best (a, b), the root of a cubic in the scale. Global step: ARAP's
//! Poisson solve (target_fit.h), factored once. The energy never increases from one iteration to the next.
//! A start without flips stays without flips: an iteration that would flip a triangle is undone and ends
//! the loop, so a chart keeps its LSCM map (or its last flip-free polish) rather than being split.

#include <Eigen/Core>
#include <vector>

#include "common/result.h"
#include "common/run_context.h"
#include "mesh/chart.h"

namespace unfold {

struct HybridOptions {
  //! lambda: weight of the scale term against the similarity fit (>= 0). 0 is conformal, large is ARAP.
  //! Chosen on the corpus: lower L2 stretch than xatlas with its angle distortion kept below xatlas's.
  double rigidity = 0.1;
  int iterations = 10;  //!< at most this many local/global iterations (>= 0; 0 returns the LSCM start)
  //! Stop when an iteration lowers the energy by less than this fraction of the energy before it.
  double tolerance = 1e-5;
  //! Scale the result so that its UV area equals the chart's 3D area (texel density is then uniform).
  bool preserve_area = true;
};

//! ChartUv::iterations counts the global solves kept; ChartUv::residual is the final energy divided by the
//! chart's area (0 for an isometry), before any area rescaling. Preconditions (checked): chart.triangles
//! non-empty, indices in range; the chart is connected.
Result<ChartUv> hybrid(const Chart& chart, const HybridOptions& options, RunContext& run);

//! The start hybrid() polishes: the chart's LSCM unfolding with its area preserved. With hybrid_from, for
//! callers that polish one start several times (a shorter polish when the full one fails the gate).
Result<ChartUv> hybrid_start(const Chart& chart, RunContext& run);

//! The iterations alone, from a given start (one UV per chart vertex). When `energies` is set it receives the
//! area-normalized energy of the start and after each kept iteration (what tests and diagnostics look at);
//! `iterates` the UVs after each kept iteration, before area rescaling (what hybrid_prefix needs).
Result<ChartUv> hybrid_from(const Chart& chart, std::vector<Eigen::Vector2d> start, const HybridOptions& options,
                            RunContext& run, std::vector<double>* energies = nullptr,
                            std::vector<std::vector<Eigen::Vector2d>>* iterates = nullptr);

//! Exactly what hybrid_from(chart, start, options) returns, rebuilt without solving from the `energies` and
//! `iterates` of a hybrid_from run from the same start with the same options but at least as many iterations.
Result<ChartUv> hybrid_prefix(const Chart& chart, const std::vector<Eigen::Vector2d>& start,
                              const std::vector<double>& energies,
                              const std::vector<std::vector<Eigen::Vector2d>>& iterates,
                              const HybridOptions& options);

}  // namespace unfold
