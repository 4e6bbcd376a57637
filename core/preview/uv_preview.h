#pragma once
//! A picture of a UV layout: each chart filled in a colour of its own on a dark background, chart outlines
//! drawn over it. A pure function of the layout and the options (the same input gives the same pixels).

#include <cstdint>
#include <vector>

#include "common/result.h"
#include "common/run_context.h"
#include "preview/uv_layout.h"

namespace unfold {

struct Rgba {
  std::uint8_t r = 0, g = 0, b = 0, a = 255;
  bool operator==(const Rgba&) const = default;
};

//! Row-major RGBA8, row 0 at the top (UV v = 0, as glTF puts the image origin).
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgba;  //!< width * height * 4 bytes
  Rgba at(int x, int y) const;
  void set(int x, int y, Rgba colour);
};

struct PreviewOptions {
  int size = 1024;                   //!< width and height in pixels, the [0,1]^2 UV square; 1..16384
  Rgba background{18, 18, 24, 255};  //!< outside every chart
  Rgba outline{245, 245, 245, 255};  //!< chart boundaries; alpha 0: no outlines
};

//! A chart's fill colour: hues spread by the golden ratio, never close to the background or the outline.
Rgba chart_colour(std::uint32_t chart);

//! Draws `layout`: a pixel is a chart's colour when its centre lies in one of its triangles (UVs outside
//! [0,1] are clipped), and boundary edges of each chart (edges with no twin of the same UVs in that chart)
//! are drawn 1 px wide. invalid_argument for a size out of range or a layout whose arrays disagree.
Result<Image> draw_uv_preview(const PreviewLayout& layout, const PreviewOptions& options, RunContext& run);

}  // namespace unfold
