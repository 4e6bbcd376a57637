#pragma once
//! The UV layout of an unwrapped mesh as plain data (corner UVs and a chart per triangle), the input of the
//! preview drawing. Built from a result Scene (a UV set of each primitive) or from corner UVs directly.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "common/result.h"
#include "io/scene.h"
#include "mesh/mesh.h"

namespace unfold {

struct PreviewLayout {
  std::vector<Eigen::Vector2d> corner_uv;  //!< 3 per triangle, in corner order; glTF UV space ((0,0) top left)
  std::vector<std::uint32_t> chart;        //!< per triangle, numbered 0.. in order of first appearance
  std::uint32_t charts = 0;                //!< number of distinct charts
};

//! Charts from connectivity: triangles are in one chart when they share an edge whose two vertices have the
//! same UVs on both sides. Precondition: corner_uv.size() == 3 * mesh.triangles.size().
PreviewLayout preview_layout_from_corners(const TriangleMesh& mesh, std::vector<Eigen::Vector2d> corner_uv);

//! The layout of every triangle primitive's TEXCOORD_<uv_set> (uv_set < 0: each primitive's highest-numbered
//! set, which is the one an "auto" job wrote unless the input's sets had gaps). The writer splits vertices at
//! seams, so triangles sharing a vertex are in one chart; primitives never share charts. Errors:
//! unprocessable when a primitive lacks the set or its count does not match its vertices.
Result<PreviewLayout> preview_layout(const Scene& scene, int uv_set);

}  // namespace unfold
