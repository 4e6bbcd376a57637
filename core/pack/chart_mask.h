#pragma once
//! Conservative rasterization of a chart: every texel its closed triangles touch, at a given scale and
//! rotation, with the chart's bounding box starting just inside texel (0, 0).

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "common/int_rounding.h"
#include "pack/bitmap.h"

namespace unfold {

//! Texels are marked when they come within this distance (texels) of a triangle, so that float rounding of
//! the final UVs (float32 at up to 8192 texels) never reaches a texel the mask does not hold.
inline constexpr double kMaskSlack = 2e-3;

struct ChartMask {
  Bitmap bits;
  Eigen::Vector2d shift = Eigen::Vector2d::Zero();  //!< texel coordinates = scale * R(rotation) * uv + shift
};

//! A chart point turned by the angle of cosine c and sine s and scaled: the arithmetic of Placement::apply,
//! which every mask of a chart and its size use.
inline Eigen::Vector2d turned_point(const Eigen::Vector2d& p, double c, double s, double scale) {
  return scale * Eigen::Vector2d(c * p.x() - s * p.y(), s * p.x() + c * p.y());
}

//! The (width, height) of a mask whose turned, scaled points span [lo, hi]: the box plus the slack on both
//! sides, {0, 0} when a side would reach `max_side` texels. mask_size and both rasterizers size masks by it,
//! so that they agree. Precondition: lo <= hi (some points).
std::array<int, 2> mask_dims(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, int max_side);

//! The (width, height) of the mask of `points` turned by `rotation` and scaled (rasterize_chart's, and
//! rasterize_outline's with the outline's points), without rasterizing it: {0, 0} when a side would reach
//! `max_side` texels.
std::array<int, 2> mask_size(const std::vector<Eigen::Vector2d>& points, double rotation, double scale,
                             int max_side);

//! The mask of `triangles` over `points`, turned by `rotation` and scaled to `scale` texels per chart unit.
//! An empty bitmap (width 0) when a side would exceed `max_side` texels.
ChartMask rasterize_chart(const std::vector<Eigen::Vector2d>& points,
                          const std::vector<std::array<std::uint32_t, 3>>& triangles, double rotation,
                          double scale, int max_side);

}  // namespace unfold
