#pragma once
//! A chart reduced to its outline for fast rasterization: the union of a chart's triangles, when they all
//! turn the same way, is the set of points its boundary winds around, so the conservative mask is the texels
//! the boundary touches plus the texels whose centers it winds around. That costs the boundary's length,
//! not the triangle count (a scan's chart has thousands of triangles under a texel each).

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "pack/chart_mask.h"

namespace unfold {

struct ChartOutline {
  std::vector<Eigen::Vector2d> points;            //!< the chart points the boundary passes through
  std::vector<std::array<std::uint32_t, 2>> edges;  //!< directed boundary edges into `points`
  //! False when the chart has triangles turning both ways (or none): its union is not what the boundary
  //! winds around, so it must be rasterized triangle by triangle.
  bool usable = false;
};

//! The directed edges of `triangles` that no opposite edge cancels, over the points they use. Triangles
//! with an index out of range are ignored; triangles of (nearly) zero area count for either orientation.
ChartOutline outline_of(const std::vector<Eigen::Vector2d>& points,
                        const std::vector<std::array<std::uint32_t, 3>>& triangles);

//! The same mask rasterize_chart gives for the chart's triangles, up to texels within kMaskSlack of the
//! boundary (a superset: never a texel less). Precondition: outline.usable.
ChartMask rasterize_outline(const ChartOutline& outline, double rotation, double scale, int max_side);

//! A stretch of texels on one row of a mask: row, first and last texel (none when b < a).
struct MaskChord {
  int row = 0, a = 0, b = -1;
  int length() const { return b - a + 1; }
};

//! Stretches of texels that rasterize_outline's mask surely holds, found without rasterizing: on up to `rows`
//! rows spread over the mask, the longest chord of the chart at the row's center, a little inside the
//! outline, longest first. The mask holds every chord texel, so a spot for the mask is one for its chords
//! (chord_mask). Costs the outline's edges, a small part of a rasterization when the
//! outline has few edges for its mask's height. Precondition: outline.usable.
struct MaskChords {
  int width = 0, height = 0;  //!< the mask's size (0 x 0: the turned chart fits no atlas)
  std::vector<MaskChord> chords;
};
MaskChords mask_chords(const ChartOutline& outline, double rotation, double scale, int max_side, int rows);

}  // namespace unfold
