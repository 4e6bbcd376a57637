#pragma once
//! Dominant flat charts halved for packing. A plate's two sides are two big planar charts of one shape:
//! they share a square atlas only side by side, leaving half of it empty (xatlas crops its atlas to a
//! rectangle instead). Their four halves fill up to 8/9 of a square. Whether halving pays depends on the
//! other charts, so the packer lays out both and keeps the tighter (atlas_packer.cpp).

#include <cstdint>
#include <optional>
#include <vector>

#include "common/result.h"
#include "common/run_context.h"
#include "mesh/topology.h"
#include "pipeline/flat_chart.h"

namespace unfold {

struct HalveOptions {
  double min_share = 0.25;  //!< planar charts holding more than this fraction of the charts' 3D area,
  double max_share = 0.75;  //!< but not nearly all of it (alone, a chart fills the square by itself),
  double max_aspect = 1.5;  //!< and about square (two 2:1 sides stack into a square already), are halved
};

struct HalvedCharts {
  std::vector<FlatChart> charts;
  std::uint64_t halved = 0;  //!< charts replaced by their halves
};

//! `charts` with each dominant planar chart (param/planar_projection.h) replaced by its halves
//! (halve_planar_chart), each cut to a disc where it needs it and projected, in the chart's place. Nothing
//! when no chart was halved.
Result<std::optional<HalvedCharts>> halve_dominant_planes(const Topology& topology,
                                                          const std::vector<FlatChart>& charts,
                                                          const HalveOptions& options, RunContext& run);

}  // namespace unfold
