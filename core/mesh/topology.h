#pragma once
//! Real edges of a glTF primitive: corners welded by position, faces linked across manifold,
//! consistently wound edges only. Non-manifold and inconsistent edges are cut (treated as boundary), which
//! splits non-manifold vertices as a side effect; degenerate faces are kept but marked and linked to nothing.

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "common/result.h"
#include "common/run_context.h"
#include "mesh/mesh.h"

namespace unfold {

//! What topology building had to repair, reported in the job metrics (`repairs`).
struct TopologyRepairs {
  std::uint64_t welded_vertices = 0;       //!< input vertices merged into another with the same position
  std::uint64_t degenerate_faces = 0;      //!< repeated vertex or zero area: kept in output, not in charts
  std::uint64_t nonmanifold_edges = 0;     //!< edges with 3+ faces: cut
  std::uint64_t inconsistent_edges = 0;    //!< 2-face edges traversed the same way by both faces: cut
};

struct Topology {
  std::vector<VertexIndex> weld;               //!< input vertex -> welded vertex
  std::vector<Eigen::Vector3d> positions;      //!< per welded vertex
  std::vector<Triangle> faces;                 //!< per input face, welded vertex indices, same order as input
  //! neighbor[f][i]: the face across edge i = (faces[f][i], faces[f][(i+1)%3]), or kNone when that edge is a
  //! boundary, non-manifold, inconsistently wound, or f is degenerate. Symmetric: if neighbor[f][i] = g then
  //! g links back to f.
  std::vector<std::array<FaceIndex, 3>> neighbor;
  std::vector<Eigen::Vector3d> normals;        //!< unit face normals (zero for degenerate faces)
  std::vector<double> areas;                   //!< face areas (0 for degenerate faces)
  std::vector<std::uint8_t> degenerate;        //!< 1 when the face is excluded from charts
  TopologyRepairs repairs;
};

//! Welds vertices with bit-identical positions (after conversion to double), then links faces.
//! Preconditions (checked): every index < mesh.positions.size(), every position finite.
Result<Topology> build_topology(const TriangleMesh& mesh, RunContext& run);

}  // namespace unfold
