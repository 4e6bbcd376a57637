#pragma once
//! A chart as plain data: a topological disc cut out of a mesh, with the maps back to it. Parameterization
//! methods take a Chart and return a ChartUv; they never see the mesh it came from.

#include <vector>

#include <Eigen/Core>

#include "mesh/mesh.h"

namespace unfold {

struct Chart {
  std::vector<Eigen::Vector3d> positions;  //!< chart-local vertices
  std::vector<Triangle> triangles;         //!< chart-local indices, consistently oriented
  std::vector<VertexIndex> to_mesh_vertex; //!< chart vertex -> welded vertex of the Topology
  std::vector<FaceIndex> to_mesh_face;     //!< chart triangle -> face of the Topology
};

//! The result of flattening one chart: one UV per chart vertex plus what the solver did.
struct ChartUv {
  std::vector<Eigen::Vector2d> uv;  //!< per chart vertex, in 3D length units (not yet packed)
  int iterations = 0;               //!< solver iterations (1 for direct solves)
  double residual = 0.0;            //!< final relative residual of the solve
};

}  // namespace unfold
