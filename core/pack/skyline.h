#pragma once
//! A bottom-left skyline packer for axis-aligned boxes in a fixed rectangle: each box goes to the lowest
//! position along the skyline (then the leftmost). O(boxes x skyline segments); no rotation, no backtracking.

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "common/result.h"
#include "common/run_context.h"

namespace unfold {

//! Places boxes (width, height) in [0, width] x [0, height] in the given order. The lower-left corner of
//! each box, in input order, or nullopt when a box does not fit. Polls `run` every few hundred boxes.
Result<std::optional<std::vector<Eigen::Vector2d>>> skyline_pack(const std::vector<Eigen::Vector2d>& boxes,
                                                                 const std::vector<std::size_t>& order,
                                                                 double width, double height,
                                                                 const RunContext& run);

}  // namespace unfold
