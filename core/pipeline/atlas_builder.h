#pragma once
//! One primitive's atlas: topology, charts, flattening behind the quality gate, packing, corner UVs.

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "common/result.h"
#include "common/run_context.h"
#include "io/scene.h"
#include "mesh/chart.h"
#include "mesh/topology.h"
#include "param/param.h"
#include "pipeline/flat_chart.h"
#include "pipeline/job_options.h"

namespace unfold {

//! Seconds spent per stage, accumulated over primitives.
struct StageTimes {
  double import = 0, segment = 0, unfold = 0, pack = 0, exporting = 0, metrics = 0;
};

//! How the quality gate steered the flattening of one primitive.
struct GateReport {
  std::uint64_t charts_segmented = 0;  //!< charts the segmentation produced
  std::uint64_t charts_final = 0;      //!< charts in the output
  std::uint64_t split_flipped = 0;     //!< charts split because their unfolding had flipped or zero-area triangles
  std::uint64_t split_overlap = 0;     //!< ... because it overlapped itself
  std::uint64_t split_stretch = 0;     //!< ... because its L2 stretch or mean angle distortion exceeded the bound
  std::uint64_t split_failed = 0;      //!< ... because the method returned an error
  std::uint64_t merged = 0;            //!< small charts merged into a neighbour after the gate (merge_charts.h)
  std::uint64_t split_long = 0;        //!< flattened charts cut across their length for their aspect ratio
  std::uint64_t presplit_ragged = 0;   //!< big charts with ragged boundaries split before any unfolding
  std::uint64_t fallback_slim = 0;     //!< charts the method flipped that SLIM then unfolded whole within the gate
  std::uint64_t fallback_lscm = 0;     //!< charts the method could not unfold at all that LSCM then unfolded
  std::uint64_t planar = 0;            //!< planar charts laid flat by projection instead of the method
  std::uint64_t halved = 0;            //!< big planar charts halved because their halves packed tighter
  std::uint64_t polish_shortened = 0;  //!< charts whose hybrid polish failed the gate and kept a shorter one
  std::uint64_t cones = 0;             //!< cone vertices the cuts of segmentation `none` pass through
  std::uint64_t flat_joined = 0;       //!< developable charts joined into a neighbour by segmentation
  ForcedSeams forced_seams;            //!< edges made chart boundaries by the `seams` option, per kind
  std::uint64_t solver_iterations = 0;     //!< iterations of the method over the output's charts (1 per direct solve)
  std::uint64_t solver_iterations_max = 0; //!< the most any one output chart took
  double solver_residual_max = 0.0;        //!< the largest final residual the method reported for an output chart
};

struct PrimitiveAtlas {
  //! 3 corner UVs per triangle, v pointing down the image (glTF convention), in [0,1]^2 of the chart's page,
  //! shifted by the page index in u with pages "udim"
  PrimitiveUv uv;
  TopologyRepairs repairs;
  GateReport gate;
  std::vector<std::uint32_t> page;       //!< per triangle: the page it lies on
  std::uint32_t pages = 1;               //!< pages of the atlas this primitive is packed in
  std::uint64_t charts_scaled_down = 0;  //!< this primitive's charts scaled down to fit a page
};

//! Builds the atlas of one triangle primitive in its own unit square (unfold_primitive + pack_primitives).
Result<PrimitiveAtlas> build_atlas(const TriangleMesh& mesh, const JobOptions& options, RunContext& run,
                                   StageTimes& times, const VertexAttributes& attributes = {});

//! One primitive segmented and unfolded, before packing.
struct UnfoldedPrimitive {
  const TriangleMesh* mesh = nullptr;
  Topology topology;
  std::vector<FlatChart> charts;
  TopologyRepairs repairs;
  GateReport gate;
  double world_scale = 1.0;  //!< object to world length factor (ScenePrimitive::world_scale)
  //! `charts` with their dominant flat charts halved (halve_planar_charts.h), when any: packed too, and
  //! kept instead when they pack tighter.
  std::optional<std::vector<FlatChart>> halved;
  std::uint64_t halved_charts = 0;  //!< charts of `charts` that `halved` replaces by their halves
};

//! Topology, charts and flattening behind the quality gate of one primitive. `attributes` (per vertex of
//! `mesh`) are read for the seam kinds options.seams asks for; without them a kind finds no seams. The
//! seams are cut in the returned topology.
Result<UnfoldedPrimitive> unfold_primitive(const TriangleMesh& mesh, const JobOptions& options, RunContext& run,
                                           StageTimes& times, const VertexAttributes& attributes = {});

//! Packs the charts of every member together into one atlas (their UVs scaled to world units first, so that
//! one texel density holds across members) and writes each member's corner UVs. One result per member.
Result<std::vector<PrimitiveAtlas>> pack_primitives(std::span<const UnfoldedPrimitive> members,
                                                    const JobOptions& options, RunContext& run,
                                                    StageTimes& times);

}  // namespace unfold
