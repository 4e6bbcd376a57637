#pragma once
//! Segmentation: cut a mesh into charts that are topological discs.

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "common/result.h"
#include "common/run_context.h"
#include "mesh/chart.h"
#include "mesh/topology.h"

namespace unfold {

//! How a mesh is cut into charts: grown by normal deviation, or one chart per connected component.
enum class SegmentationMode { grow, none };

struct SegmentOptions {
  //! "segmentation": `grow` (default, "auto" in requests) or `none`: one chart per connected component, cut
  //! only where its topology requires (handles, several boundary loops) and, on closed genus-0 components,
  //! along shortest paths through `cones` cone vertices so that a sphere-like object unfolds as one chart.
  SegmentationMode mode = SegmentationMode::grow;
  //! Cone vertices on each closed genus-0 component with mode `none` (>= 2).
  int cones = 8;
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
  int small_chart_faces = 16;
  //! 0: no limit. Otherwise, while there are more charts, the absorption above is repeated with doubling
  //! size thresholds and no normal-deviation bound (hard edges and the disc rule still hold), so the count
  //! falls towards this; the quality gate then stops splitting for distortion at this many charts.
  std::uint32_t max_charts = 0;
  //! Charts that share an edge and lie in one plane, every face within this many degrees of their mean
  //! normal, are joined into one chart, cut to a disc where the join has holes (see coplanar_charts.h).
  //! 0 disables.
  double coplanar_degrees = 0.5;
  //! Charts joined across edges that are not hard while the joined chart's total curvature (radians, the
  //! sum of |2 pi - angle sum| over its inner vertices) stays within this and it stays a compact disc:
  //! developable pieces, such as a cylinder's that growth cut by normal deviation, become fewer charts that
  //! unroll isometrically (see flat_charts.h). 0 disables.
  double flat_curvature = 1e-3;
};

//! Charts as lists of Topology faces; every non-degenerate face is in exactly one chart, degenerate faces
//! in none. Charts are ordered deterministically (by their smallest face index).
struct Atlas {
  std::vector<std::vector<FaceIndex>> charts;
  //! Empty, or per chart the seams inside it (half-edges 3 * face + i, both halves, sorted): such charts
  //! are built with make_chart(topology, faces, cut), which splits their vertices along the seams. With
  //! mode `grow` only joined coplanar charts have a cut; the entries of the others are empty.
  std::vector<std::vector<std::uint32_t>> cuts;
  std::uint64_t cones = 0;       //!< cone vertices placed by mode `none`
  std::uint64_t flat_joins = 0;  //!< developable charts joined into a neighbour (flat_curvature)
};

//! Region growing by normal deviation from seeds (the lowest-index free face), in order of angle to the
//! chart's mean normal plus compactness * distance to the seed; each chart grows only by moves that keep it a
//! disc (see disc_rule.h) and never across a hard edge. Charts smaller than small_chart_faces are then
//! dissolved into their neighbours under the same rules (with max_normal_deviation relaxed by 35 degrees),
//! and the boundary teeth and zigzags that growth leaves on noisy surfaces are worn away (a face sharing two
//! edges with another chart, or a vertex's fan, moves there when that shortens the boundary and both stay
//! discs; see smooth_boundaries.h). Last, coplanar charts are
//! joined, then developable ones (flat_curvature); a joined coplanar chart that is not a disc gets the cut
//! that makes it one in Atlas::cuts (empty entries for the other charts, and no entries at all when no chart
//! needs a cut). Polls run.check() every few thousand
//! faces of work and reports progress at each poll.
//! With mode `none`: one chart per connected component (faces linked through topology.neighbor, ordered by
//! their smallest face), each with the cut that makes it a disc; Atlas::cuts then has one entry per chart.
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
//! The same for a chart with seams inside it: vertices are split wherever a seam or a pinched (non-manifold)
//! vertex separates the faces around them. `cut` is sorted (see Atlas::cuts).
Chart make_chart(const Topology& topology, std::span<const FaceIndex> faces, std::span<const std::uint32_t> cut);

bool is_disc(const Topology& topology, std::span<const FaceIndex> faces);

//! The seams (half-edges as in Atlas::cuts) that make `faces` a disc: empty when they are one. `faces`:
//! connected through topology.neighbor, sorted, no degenerate face.
Result<std::vector<std::uint32_t>> disc_cut(const Topology& topology, std::span<const FaceIndex> faces,
                                            RunContext& run);

//! A planar chart's faces (sorted) split across the middle of the long side of the chart's minimum-area box
//! in its plane, as connected parts, each sorted, in order of their first face. Nothing when the box is
//! longer than max_aspect times its width, or when a side would be empty.
std::optional<std::vector<std::vector<FaceIndex>>> halve_planar_chart(const Topology& topology,
                                                                      std::span<const FaceIndex> faces,
                                                                      double max_aspect);

}  // namespace unfold
