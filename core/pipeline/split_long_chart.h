#pragma once
//! Long thin charts cut across their length before packing. Every chart of an atlas is packed at one common
//! scale, so a single strip of aspect ratio A (an unrolled thin cylinder) limits the whole atlas to about
//! 1/A of the square; k pieces of aspect A/k stack into a square instead. Lives in the pipeline because it
//! works on flattened charts (segmentation knows no UVs) and uses the packer's minimum-area box.

#include <vector>

#include <Eigen/Core>

#include "pipeline/flat_chart.h"

namespace unfold {

struct LongChartOptions {
  //! Charts whose minimum-area UV box is more than this many times as long as it is wide (aspect A) are cut
  //! across its long axis into ceil(sqrt(A)) pieces of aspect about sqrt(A), which stack into a square;
  //! 0 never cuts.
  double max_aspect = 8.0;
  //! Charts (and pieces) whose box is at most this long (UV units) are never cut: a short strip fits between
  //! the other charts, and cutting it only adds seams and padding. The pipeline passes a fraction of the
  //! side of the square the atlas's charts would fill.
  double min_length = 0.0;
  //! A chart that fills at least this fraction of its minimum-area box (a rectangle: a CAD part's wall) is
  //! cut only when it is longer than rectangle_min_length. A long rectangle lies flush along a row of the
  //! atlas, so cutting it buys no packing and adds seams and charts.
  double rectangle_fill = 0.9;
  double rectangle_min_length = 0.0;
};

//! Length over width of the minimum-area bounding rectangle of `points` (>= 1); 0 when the points have no
//! area (fewer than 3, or collinear).
double min_box_aspect(const std::vector<Eigen::Vector2d>& points);

//! The pieces of a flattened chart: the chart itself (one element) when its aspect is within
//! options.max_aspect or it is no longer than options.min_length (rectangle_min_length for a rectangle), else
//! two or more pieces cut across the long axis of its minimum-area box. A face goes to the band its UV
//! centroid projects into, and each band's edge-connected components become pieces, so every face is in
//! exactly one piece and each keeps its UVs exactly (no re-solve; a flat strip stays flip- and overlap-free).
//! Pieces much longer than sqrt(A) (bands across a curved strip) are cut again. The chart is kept whole when
//! some piece would not be a topological disc. Pieces are ordered by band, then by their first triangle;
//! their vertices and triangles keep the chart's order.
std::vector<FlatChart> split_long_chart(const FlatChart& flat, const LongChartOptions& options);

}  // namespace unfold
