#pragma once
//! Checks and small steps shared by the parameterization methods that are not LSCM's own: input validation,
//! the boundary loop of a disc chart, the single-triangle layout and the area normalization.

#include <Eigen/Core>
#include <string_view>
#include <vector>

#include "common/result.h"
#include "mesh/chart.h"

namespace unfold::param_detail {

//! invalid_argument when the chart has no triangles or an index is out of range, unprocessable when a
//! position is not finite. `method` prefixes the message.
Status check_chart_input(const Chart& chart, std::string_view method);

//! 1 for every vertex used by a triangle, 0 for the others.
std::vector<char> used_vertices(const Chart& chart);

//! The boundary loop of a disc chart, oriented like its triangles (the chart on the left), starting at its
//! smallest vertex index. unprocessable, with a message naming the problem, when the chart is not a disc:
//! no boundary (closed), several loops, a non-manifold or inconsistently oriented edge, a pinched boundary
//! vertex, several components, or an Euler characteristic other than 1 (handles).
Result<std::vector<VertexIndex>> disc_boundary_loop(const Chart& chart, std::string_view method);

//! One triangle laid out isometrically, counter-clockwise (other vertices at its first corner).
ChartUv place_single_triangle(const Chart& chart);

//! Scales the UVs about the origin so that the UV area of the triangles equals their 3D area.
void normalize_area(const Chart& chart, std::vector<Eigen::Vector2d>& uv);

//! Twice the signed area of triangle t in UV.
double twice_signed_uv_area(const std::vector<Eigen::Vector2d>& uv, const Triangle& t);

}  // namespace unfold::param_detail
