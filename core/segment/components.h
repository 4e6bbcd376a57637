#pragma once
//! segment() with mode `none` (internal header).

#include "segment/segment.h"

namespace unfold {

//! One chart per connected component with the cut that makes it a disc. Options and topology are checked.
Result<Atlas> segment_components(const Topology& topology, const SegmentOptions& options, RunContext& run);

}  // namespace unfold
