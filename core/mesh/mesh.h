#pragma once
//! The plain triangle mesh every algorithm works on: positions and triangles, nothing else.

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace unfold {

using VertexIndex = std::uint32_t;  //!< index into TriangleMesh::positions (or a chart's positions)
using FaceIndex = std::uint32_t;    //!< index into TriangleMesh::triangles
using Triangle = std::array<VertexIndex, 3>;

inline constexpr std::uint32_t kNone = 0xFFFFFFFFu;  //!< "no index" for VertexIndex/FaceIndex fields

//! Positions in object space (glTF units), triangles counter-clockwise seen from the front.
struct TriangleMesh {
  std::vector<Eigen::Vector3d> positions;
  std::vector<Triangle> triangles;
};

}  // namespace unfold
