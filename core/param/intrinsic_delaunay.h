#pragma once
//! Intrinsic Delaunay triangulation by edge flips (Bobenko & Springborn 2007): the same vertices and the same
//! piecewise flat metric as the input (the surface does not change), re-triangulated until the two angles
//! opposite every interior edge sum to at most pi. Circle patterns need it: their intersection angles are
//! those sums, and a non-Delaunay edge has no circle pattern to keep.

#include <array>
#include <vector>

#include "common/result.h"
#include "common/run_context.h"
#include "mesh/mesh.h"

namespace unfold::param_detail {

struct IntrinsicTriangulation {
  std::vector<Triangle> triangles;             //!< counter-clockwise, on the input's vertices
  std::vector<std::array<double, 3>> lengths;  //!< per triangle, intrinsic length of edge (t[k], t[(k+1)%3])
  int flips = 0;                               //!< edges flipped
};

//! Flips interior edges whose opposite angles sum to more than pi (+1e-12) until none is left, in a
//! deterministic order. Boundary edges are never flipped, and neither is an edge whose flip would join two
//! vertices already joined (the result stays a simplicial complex; such an edge stays non-Delaunay).
//! Preconditions: `triangles` is a consistently oriented manifold with lengths satisfying the triangle
//! inequality (unprocessable when a half-edge repeats).
Result<IntrinsicTriangulation> intrinsic_delaunay(std::vector<Triangle> triangles,
                                                  std::vector<std::array<double, 3>> lengths,
                                                  RunContext& run);

}  // namespace unfold::param_detail
