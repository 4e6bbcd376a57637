#pragma once
//! The raster figures of an atlas, as uvjudge defines them (its README, "Packing" and "Gutter"), page by
//! page: texel centers covered (coverage) and the smallest gap between two charts' touched texels (gutter).

#include <cstdint>
#include <limits>
#include <span>

#include "common/result.h"
#include "common/run_context.h"
#include "metrics/metrics.h"

namespace unfold::metrics_detail {

struct RasterFigures {
  std::uint32_t pages = 1;
  std::uint64_t covered = 0;  //!< texel centers covered by at least one triangle, summed over pages
  double gutter = std::numeric_limits<double>::quiet_NaN();  //!< min over pages; NaN: no page has two charts
  bool capped = false;        //!< the gutter is kGutterCap because no two charts came closer
};

//! `chart`: per triangle, its chart label (kNone: the triangle has no UV and is ignored). Only the part of
//! each page inside its unit square is rasterized, at `resolution` texels a side.
Result<RasterFigures> raster_figures(const UvLayout& layout, std::span<const std::uint32_t> chart, int resolution,
                                     const RunContext& run);

}  // namespace unfold::metrics_detail
