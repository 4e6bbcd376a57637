#pragma once
//! The machinery shared by the fixed-boundary methods (tutte, floater, harmonic): the boundary loop placed on
//! a convex shape by arc length, and the linear system that puts every interior vertex at the weighted
//! average of its neighbours, sum_j w_ij (x_j - x_i) = 0. With positive weights and a convex boundary the
//! result is an embedding (Tutte 1963, Floater 2003): no triangle flips.

#include <Eigen/Core>
#include <functional>
#include <string_view>
#include <vector>

#include "common/result.h"
#include "common/run_context.h"
#include "mesh/chart.h"
#include "param/tutte.h"

namespace unfold::param_detail {

//! The weight w_ij of neighbour j in the equation of vertex i (only rows of interior vertices are used).
//! Several entries for the same pair add up.
struct DirectedWeight {
  VertexIndex from = 0;  //!< i
  VertexIndex to = 0;    //!< j
  double weight = 0.0;   //!< w_ij
};

enum class WeightSymmetry {
  symmetric,  //!< w_ij == w_ji for every pair: the system is SPD and solved with CHOLMOD
  general,    //!< e.g. mean-value weights: solved with a sparse LU (UMFPACK)
};

//! Positions of loop[k] on the shape, counter-clockwise, at the fraction of the loop's 3D arc length where
//! they sit (loop[0] at angle 0 of the unit circle, or at the corner (0, 0) of the square [0, 1]^2). On the
//! square the four corners are the loop vertices nearest to the quarter points of the arc length, and each
//! side is parameterized by arc length between its corners (three vertices: three corners). Boundary edges
//! shorter than 1e-9 of the mean one count as that long, so that no two vertices coincide.
std::vector<Eigen::Vector2d> place_on_shape(const Chart& chart, const std::vector<VertexIndex>& loop,
                                            BoundaryShape shape);

//! Solves for the interior vertices with loop[k] fixed at boundary_uv[k]; vertices used by no triangle go to
//! the mean of the boundary. iterations = 1 + refinement steps, residual = relative residual of the system.
Result<ChartUv> solve_fixed_boundary(const Chart& chart, const std::vector<VertexIndex>& loop,
                                     const std::vector<Eigen::Vector2d>& boundary_uv,
                                     const std::vector<DirectedWeight>& weights, WeightSymmetry symmetry,
                                     std::string_view method, RunContext& run);

//! The whole method: input checks, the disc's boundary loop, its placement on `shape`, the weights, the solve
//! and (with preserve_area) the scale to the chart's 3D area.
using WeightFn = std::function<std::vector<DirectedWeight>(const Chart&)>;
Result<ChartUv> fixed_boundary_map(const Chart& chart, BoundaryShape shape, bool preserve_area,
                                   WeightSymmetry symmetry, const WeightFn& weights, std::string_view method,
                                   RunContext& run);

//! The methods' weights (defined with the methods), exposed so that tests can drive the solve directly.
std::vector<DirectedWeight> tutte_weights(const Chart& chart);
std::vector<DirectedWeight> floater_weights(const Chart& chart);
std::vector<DirectedWeight> harmonic_weights(const Chart& chart);

}  // namespace unfold::param_detail
