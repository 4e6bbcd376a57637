#pragma once
//! Smoothing the ragged boundaries that region growing leaves on noisy surfaces (internal header of segment).

#include <cstdint>
#include <vector>

#include "common/result.h"
#include "common/run_context.h"
#include "mesh/topology.h"
#include "segment/segment.h"

namespace unfold {

//! chart_of: per face, its chart id (kNone for degenerate faces), every chart a disc; chart_count: ids in
//! use. Moves every face that shares two edges with one other chart and at most one with its own into that
//! other chart, when the move keeps it a disc, crosses no hard edge and stays within max_normal_deviation of
//! its mean normal. Then, at every inner vertex where exactly two charts meet, one fan each, moves the fan
//! of up to 4 faces whose move shortens their boundary most (in 3D length) to the other chart, under the
//! same rules (the vertices between its faces inside its chart, so both stay discs). A few passes of both,
//! over ascending faces and vertices. Every move shortens the boundary, so the teeth and zigzags of a
//! ragged boundary wear away; every chart stays a disc (a chart may lose its last face, leaving its id
//! unused). Ragged boundaries make free-boundary unfoldings overlap, and cost seams and packing space.
Status smooth_boundaries(const Topology& topology, const SegmentOptions& options,
                         std::vector<FaceIndex>& chart_of, std::uint32_t chart_count, RunContext& run);

}  // namespace unfold
