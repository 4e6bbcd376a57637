#pragma once
//! UVs from corner angles (ABF++, Sheffer et al. 2005, section 4): LSCM's conformal energy E_D - A where
//! every triangle's shape comes from its angles alone (the Dirichlet energy's cotangent weights are the
//! cotangents of the given angles; the signed area term is the same for every shape), minimized with two
//! boundary vertices pinned far apart, one sparse SPD solve. The system has LSCM's structure and cost (u and
//! v coupled on the boundary only). When the angles are those of a valid planar triangulation (triangle
//! sums, vertex sums and wheel conditions hold) the energy reaches zero and the layout reproduces the angles
//! exactly; otherwise it is their closest layout in the conformal least-squares sense, and may flip where
//! the angles are far from consistent.

#include <string_view>
#include <vector>

#include "common/result.h"
#include "common/run_context.h"
#include "mesh/chart.h"

namespace unfold::param_detail {

//! `angles[3f+k]` is the angle at corner k of triangle f (finite, in (0, pi); each triangle's angles are
//! rescaled to sum to pi first, which changes nothing for consistent angles and keeps every triangle's
//! energy positive semi-definite otherwise); `boundary` the chart's boundary loop (disc_boundary_loop). The
//! UVs are defined up to a similarity: the pins are set at their 3D distance. ChartUv::iterations is 1,
//! ChartUv::residual the relative residual of the solve.
Result<ChartUv> layout_from_angles(const Chart& chart, const std::vector<double>& angles,
                                   const std::vector<VertexIndex>& boundary, std::string_view method,
                                   RunContext& run);

}  // namespace unfold::param_detail
