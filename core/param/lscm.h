#pragma once
//! Least-squares conformal maps (Lévy et al. 2002): free boundary, two pinned vertices far apart, one sparse
//! SPD solve with CHOLMOD. Exact (up to a similarity) on planar and developable charts.

#include "common/result.h"
#include "common/run_context.h"
#include "mesh/chart.h"

namespace unfold {

struct LscmOptions {
  //! Scale the result so that its UV area equals the chart's 3D area (texel density is then uniform).
  bool preserve_area = true;
};

//! Preconditions (checked): chart.triangles non-empty, indices in range.
Result<ChartUv> lscm(const Chart& chart, const LscmOptions& options, RunContext& run);

}  // namespace unfold
