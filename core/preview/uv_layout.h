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
  std::vector<Eigen::Vector2d>
      corner_uv;                     //!< 3 per triangle, in corner order; glTF UV space ((0,0) top left)
  std::vector<std::uint32_t> chart;  //!< per triangle, numbered 0.. in order of first appearance
  std::uint32_t charts = 0;          //!< number of distinct charts
};

//! Charts from connectivity: triangles are in one chart when they share an edge whose two vertices have the
//! same UVs on both sides. Precondition: corner_uv.size() == 3 * mesh.triangles.size().
PreviewLayout preview_layout_from_corners(const TriangleMesh& mesh, std::vector<Eigen::Vector2d> corner_uv);

struct PreviewLayoutOptions {
  //! per primitive (Scene::primitives order), the TEXCOORD_n to draw; a missing entry or -1: that
  //! primitive's highest-numbered set (the one an "auto" job wrote, unless the input's sets had gaps)
  std::vector<int> uv_sets;
  int primitive = -1;  //!< draw only this primitive (an index into Scene::primitives); -1: all, overlaid
};

//! The layout of the scene's triangle primitives. The writer splits vertices at seams, so triangles sharing
//! a vertex are in one chart; primitives never share charts. Errors: invalid_argument for a primitive index
//! out of range; unprocessable when a primitive lacks its set or the set's count differs from its vertices.
Result<PreviewLayout> preview_layout(const Scene& scene, const PreviewLayoutOptions& options);

}  // namespace unfold
