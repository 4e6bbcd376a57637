#pragma once
//! Per-triangle UV geometry shared by the atlas metrics and the chart gate, with uvjudge's exact formulas
//! (../shared/tools/uvjudge/lib/metrics.mjs, overlap.mjs), so both report the same figures.

#include <Eigen/Core>
#include <array>

namespace unfold::metrics_detail {

using UvCorners = std::array<Eigen::Vector2d, 3>;
using Corners3d = std::array<Eigen::Vector3d, 3>;

inline constexpr double kRelZero = 1e-12;    //!< relative area threshold for "zero" / "degenerate"
inline constexpr double kWeldRel = 1e-6;     //!< quantisation step relative to bbox diagonal / UV extent
inline constexpr double kInsideTol = 1e-6;   //!< tolerance of "UV inside [0,1]^2"
inline constexpr double kOverlapRel = 1e-6;  //!< overlap tolerance relative to the pair's largest |UV|

//! Signed UV area ½((u1−u0)(v2−v0)−(v1−v0)(u2−u0)); positive for counter-clockwise corners.
double signed_uv_area(const UvCorners& uv);

//! 3D area ½|(p1−p0)×(p2−p0)|; 0 when non-finite.
double area_3d(const Corners3d& p);

//! Sander's singular values of the UV -> 3D Jacobian (squared) and the angle error of one triangle.
struct TriangleDistortion {
  double big = 0;              //!< Γ² (largest singular value squared), unnormalised
  double small = 0;            //!< γ² (smallest singular value squared), unnormalised
  double qc = 1;               //!< Γ/γ (infinite when γ = 0)
  double angle_error_deg = 0;  //!< mean |3D angle − UV angle| over the corners
};

//! Precondition: the UV triangle has nonzero area and a3 > 0.
TriangleDistortion triangle_distortion(const Corners3d& p, const UvCorners& uv, double a3);

//! triangle_distortion without the angle error (its atan2s): the same big, small and qc, for the chart gate.
TriangleDistortion triangle_stretch(const Corners3d& p, const UvCorners& uv, double a3);

//! uvjudge's exact overlap test: separating axes (x, y, the six edge normals), the pair overlaps only when
//! every axis overlaps by more than rel × (largest |coordinate| of the two triangles). Both non-degenerate.
bool uv_triangles_overlap(const UvCorners& a, const UvCorners& b, double rel = kOverlapRel);

//! JavaScript's Math.round (halves towards +∞), which uvjudge's quantisation uses.
double js_round(double x);

}  // namespace unfold::metrics_detail
