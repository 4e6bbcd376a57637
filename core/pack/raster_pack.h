#pragma once
//! The raster packer (after xatlas): each chart is rasterized conservatively at a common texel scale, for
//! several rotations; charts go largest first to the position whose top is lowest (then leftmost) on a
//! coverage bitmap of the atlas, where every placed chart is stored dilated by the gap. The scale is the
//! largest (by bisection) at which every chart finds a place. Packs the actual shapes, so thin strips and
//! L-shaped charts no longer waste their bounding boxes.

#include <vector>

#include "common/result.h"
#include "common/run_context.h"
#include "pack/pack.h"

namespace unfold {

//! Precondition: every chart has triangles with indices into its points (checked by pack()). `start`: the
//! first scale tried, in texels per chart unit (e.g. the box packer's; <= 0: from the charts' area).
Result<PackResult> raster_pack(const std::vector<PackChart>& charts, const PackOptions& options, double start,
                               RunContext& run);

//! Fixed density: every chart rasterized at options.texels_per_unit texels per chart unit, largest first, each
//! to the first page (in page order) where it finds a place, a new page when none has room; a chart that
//! does not fit an empty page is scaled down (Placement::shrink) until it does. Deterministic.
//! Precondition: as raster_pack, and options.texels_per_unit > 0.
Result<PackResult> raster_pack_pages(const std::vector<PackChart>& charts, const PackOptions& options,
                                     RunContext& run);

//! The gap kept between the texel masks of two charts (Chebyshev, texels) and from the border, for `options`.
int raster_gap(const PackOptions& options);
int raster_border(const PackOptions& options);
//! Chart origins (mask corners) are multiples of this many texels.
int raster_alignment(const PackOptions& options);

}  // namespace unfold
