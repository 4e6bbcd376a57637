#pragma once
//! Absorbing tiny charts into their neighbours after region growing (internal header of segment).

#include <vector>

#include "common/result.h"
#include "common/run_context.h"
#include "mesh/topology.h"
#include "segment/segment.h"

namespace unfold {

//! chart_of: per face, its chart id (kNone for degenerate faces), every chart a disc; chart_count: ids in
//! use. Moves the faces of charts smaller than options.small_chart_faces into adjacent charts by
//! disc-preserving moves; the faces that stay are regrouped into discs (possibly under new ids, raising
//! chart_count).
Status absorb_small_charts(const Topology& topology, const SegmentOptions& options,
                           std::vector<FaceIndex>& chart_of, std::uint32_t& chart_count, RunContext& run);

}  // namespace unfold
