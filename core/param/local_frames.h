#pragma once
//! What the distortion-driven methods (ARAP, SLIM) share: each triangle's gradient operator in its own
//! orthonormal 2D frame, so that the Jacobian of a UV map on a triangle is one 2x2 product, plus the input
//! check they share (the generic chart helpers are in chart_util.h). Internal to core/param.

#include <Eigen/Core>
#include <cstdint>
#include <string_view>
#include <vector>

#include "common/result.h"
#include "mesh/chart.h"

namespace unfold {

//! One triangle's linear map from its corner values to their gradient, in a frame where the triangle is
//! counter-clockwise (the frame's normal is the triangle's own, so det J > 0 exactly when the UV triangle is
//! counter-clockwise too).
struct TriangleFrame {
  //! Column k: the gradient of corner k's hat function.
  Eigen::Matrix<double, 2, 3> grad = Eigen::Matrix<double, 2, 3>::Zero();
  //! The triangle's 3D area, its weight in the energies. Needle triangles (twice the area below 1e-8 of the
  //! summed squared edge lengths) get their apex lifted to that height, so J stays a true Jacobian; a
  //! triangle whose corners coincide gets weight 0 and no gradient.
  double area = 0.0;
};

std::vector<TriangleFrame> triangle_frames(const Chart& chart);

//! The unknowns of a free-boundary solve: every used vertex but one, which is pinned (its UV stays where the
//! start put it) to remove the translation.
struct FreeVertices {
  std::vector<std::int64_t> index;  //!< chart vertex -> unknown number, or -1 when pinned or unused
  std::int64_t count = 0;           //!< number of unknowns
  VertexIndex pin = 0;              //!< the pinned vertex: the first used one
};

FreeVertices number_free_vertices(const Chart& chart);

//! The 2x2 Jacobian [du/dx du/dy; dv/dx dv/dy] of the UV map on triangle t.
inline Eigen::Matrix2d jacobian(const TriangleFrame& frame, const Triangle& t,
                                const std::vector<Eigen::Vector2d>& uv) {
  Eigen::Matrix<double, 2, 3> corners;
  corners << uv[t[0]], uv[t[1]], uv[t[2]];
  return corners * frame.grad.transpose();
}

//! chart checks (param_detail::check_chart_input) plus: invalid_argument when `uv` has the wrong size,
//! unprocessable when a UV is not finite. `method` prefixes the message.
Status check_chart_and_uv(const Chart& chart, const std::vector<Eigen::Vector2d>& uv,
                          std::string_view method);

}  // namespace unfold
