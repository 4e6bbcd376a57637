#pragma once
//! Conservative rasterization of a chart: every texel its closed triangles touch, at a given scale and
//! rotation, with the chart's bounding box starting just inside texel (0, 0).

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "pack/bitmap.h"

namespace unfold {

//! Texels are marked when they come within this distance (texels) of a triangle, so that float rounding of
//! the final UVs (float32 at up to 8192 texels) never reaches a texel the mask does not hold.
inline constexpr double kMaskSlack = 2e-3;

struct ChartMask {
  Bitmap bits;
  Eigen::Vector2d shift = Eigen::Vector2d::Zero();  //!< texel coordinates = scale * R(rotation) * uv + shift
};

//! The mask of `triangles` over `points`, turned by `rotation` and scaled to `scale` texels per chart unit.
//! An empty bitmap (width 0) when a side would exceed `max_side` texels.
ChartMask rasterize_chart(const std::vector<Eigen::Vector2d>& points,
                          const std::vector<std::array<std::uint32_t, 3>>& triangles, double rotation,
                          double scale, int max_side);

}  // namespace unfold
