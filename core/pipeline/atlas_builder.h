#pragma once
//! One primitive's atlas: topology, charts, flattening behind the quality gate, packing, corner UVs.

#include <cstdint>

#include "common/result.h"
#include "common/run_context.h"
#include "io/scene.h"
#include "mesh/topology.h"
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
  std::uint64_t presplit_ragged = 0;   //!< big charts with ragged boundaries split before any unfolding
  std::uint64_t fallback_slim = 0;     //!< charts LSCM flipped that SLIM then unfolded whole within the gate
  std::uint64_t cones = 0;             //!< cone vertices the cuts of segmentation `none` pass through
  std::uint64_t solver_iterations = 0;     //!< iterations of the method over the output's charts (1 per direct solve)
  std::uint64_t solver_iterations_max = 0; //!< the most any one output chart took
  double solver_residual_max = 0.0;        //!< the largest final residual the method reported for an output chart
};

struct PrimitiveAtlas {
  PrimitiveUv uv;  //!< 3 corner UVs per triangle, in [0,1]^2, v pointing down the image (glTF convention)
  TopologyRepairs repairs;
  GateReport gate;
};

//! Builds the atlas of one triangle primitive in its own unit square.
Result<PrimitiveAtlas> build_atlas(const TriangleMesh& mesh, const JobOptions& options, RunContext& run,
                                   StageTimes& times);

}  // namespace unfold
