#pragma once
//! Small flattened charts merged into a neighbour when the merged chart still unfolds within the quality
//! gate. Segmentation dissolves small charts by normal-deviation rules alone, before any unfolding; this
//! step judges by the unfolding itself, so crumbs that the gate's splits or the growth left next to a
//! chart they fit in stop costing seams and packing padding.

#include <cstdint>
#include <vector>

#include "common/result.h"
#include "common/run_context.h"
#include "mesh/topology.h"
#include "param/param.h"
#include "pipeline/flat_chart.h"

namespace unfold {

struct MergeOptions {
  MethodOptions method = BffOptions{};  //!< unfolds merged charts: the job's method, as the gate uses it
  double max_stretch = 1.25;   //!< the gate's L2 stretch bound (GateOptions::max_stretch)
  double max_qc = 1.2;         //!< the gate's bound on the mean quasi-conformal ratio
  double hard_angle = 89.0;    //!< edges with a larger dihedral angle (degrees) stay seams (SegmentOptions)
  //! A chart is small when its 3D area is below this fraction of the primitive's charts' area. With the
  //! shared-boundary rule below, 0.2% and 0.5% merge the same crumbs on armadillo; the bound only keeps big
  //! charts from being re-unfolded. (Without that rule 0.1% already cost armadillo 0.013 packing.)
  double small_fraction = 0.005;
  int max_tries = 2;           //!< neighbours unfolded with each small chart at most
  //! Neighbours are tried only when the union has at most max_growth times the small chart's faces plus
  //! max_extra_faces: every merge re-unfolds its neighbour, and a huge one per crumb would cost more than
  //! the first unfold (2048: armadillo's unfold 0.61 -> 0.92 s; 8192 also merges 9 of the bunny's crumbs into
  //! big charts, +0.15 to 0.25 s).
  double max_growth = 4.0;
  std::size_t max_extra_faces = 2048;
  //! Only neighbours sharing at least this fraction of the small chart's boundary length are tried: a crumb
  //! mostly enclosed by its neighbour fills a dent, while one merged along a short boundary leaves a bump
  //! that packs worse than the crumb did. Measured with the packer's promoted search: 0.6 -> 0.5 cuts
  //! armadillo's seams 38.9 -> 36.5 (178 -> 151 charts) and spot's 12.6 -> 12.2, packing within 0.01 on
  //! the corpus but genus3 (-0.023); 0.4 cut more (armadillo 33.7) but cost WaterBottle 0.044 and genus3
  //! 0.033 of packing.
  double min_shared = 0.5;
};

struct MergeResult {
  std::vector<FlatChart> charts;
  std::uint64_t merged = 0;  //!< small charts merged into a neighbour
};

//! Tries the small charts from the smallest (3D area; ties by position in `charts`) up with their neighbours
//! — charts linked to them through topology.neighbor, longest shared boundary (3D length) first, none across
//! a hard edge, sharing at least min_shared of the small chart's boundary — whose union with them is a disc
//! within the size bound. The union is built with make_chart (faces sorted), unfolded with options.method and
//! kept when it has no flipped or degenerate triangle, does not overlap itself, its L2 stretch is at most
//! max(max_stretch, 1.01 x the area-weighted L2 of the two parts) and (methods that do not fix the boundary)
//! its mean qc at most max_qc. The merged chart takes the neighbour's place in the order; the small chart's
//! place is removed. Pairs are tried in rounds on run's executor (pairs sharing no chart, chosen from the
//! state before the round, outcomes applied in order), so the output is the same for any number of threads.
//! Precondition: every chart is a disc of `topology` faces with no inner seams (segmentation `grow`).
//! Polls run.check() before each round.
Result<MergeResult> merge_small_charts(const Topology& topology, std::vector<FlatChart> charts,
                                       const MergeOptions& options, RunContext& run);

}  // namespace unfold
