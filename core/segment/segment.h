#pragma once
//! Segmentation: cut a mesh into charts that are topological discs.

#include <span>
#include <vector>

#include "common/result.h"
#include "common/run_context.h"
#include "mesh/chart.h"
#include "mesh/topology.h"

namespace unfold {

struct SegmentOptions {
  //! Largest angle (degrees) between a face normal and its chart's mean normal while growing.
  double max_normal_deviation = 55.0;
  //! Edges whose dihedral angle (between face normals, degrees) exceeds this always become seams.
  double hard_angle = 89.0;
  //! Weight of the distance to the chart's seed (in units of sqrt(total area)) against the normal angle (radians)
  //! in the growth order: keeps charts round instead of long and thin. 0 grows by normal angle alone.
  double compactness = 0.5;
  //! Charts with fewer faces are dissolved into their neighbours after growing, face by face, wherever the
  //! disc rule, hard_angle and max_normal_deviation allow (what cannot move stays, regrouped into discs).
  //! Tiny charts cost seams and packing space. 0 disables.
  int small_chart_faces = 8;
};

//! Charts as lists of Topology faces; every non-degenerate face is in exactly one chart, degenerate faces
//! in none. Charts are ordered deterministically (by their smallest face index).
struct Atlas {
  std::vector<std::vector<FaceIndex>> charts;
};

//! Region growing by normal deviation from seeds (the lowest-index free face), in order of angle to the chart's
//! mean normal plus compactness * distance to the seed; each chart grows only by moves that keep it a disc
//! (see disc_rule.h) and never across a hard edge. Charts smaller than small_chart_faces are then dissolved
//! into their neighbours under the same rules (with max_normal_deviation relaxed by 35 degrees), and the
//! boundary teeth that growth leaves on noisy surfaces are worn away (a face sharing two edges with another
//! chart moves there when both stay discs; see smooth_boundaries.h). Polls run.check() every few thousand
//! faces of work and reports progress at each poll.
Result<Atlas> segment(const Topology& topology, const SegmentOptions& options, RunContext& run);

//! Splits a chart (a disc, as produced by segment) into two or more smaller discs, e.g. when its unfolding
//! failed the quality gate. Precondition: faces.size() >= 2. Every face of the input is in exactly one
//! output chart; the result has at least two charts.
Result<std::vector<std::vector<FaceIndex>>> split_chart(const Topology& topology,
                                                        std::span<const FaceIndex> faces, RunContext& run);

//! The chart as plain data (chart-local vertices, consistently oriented triangles, maps back).
//! Precondition: faces form a disc linked through topology.neighbor.
Chart make_chart(const Topology& topology, std::span<const FaceIndex> faces);

//! True when the faces (linked through topology.neighbor) form one topological disc: connected, every
//! vertex a single fan, Euler characteristic 1.
bool is_disc(const Topology& topology, std::span<const FaceIndex> faces);

}  // namespace unfold
