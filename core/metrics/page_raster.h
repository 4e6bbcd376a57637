#pragma once
//! The raster figures of an atlas, as uvjudge defines them (its README, "Packing" and "Gutter"), page by
//! page: texel centers covered (coverage) and the smallest gap between two charts' touched texels (gutter).

#include <cstdint>
#include <limits>
#include <memory>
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

//! The raster figures of an atlas in steps, for a caller whose threads have other work: the raster of the
//! first page runs in bands of rows that any thread may take between start() and finish(). The thread that
//! labelled the charts starts it and helps, threads free early help, and finish() does what is left. The
//! figures are the same whoever rasterized which band. Only the part of each page inside its unit square is
//! rasterized, at `resolution` texels a side.
class PageRaster {
 public:
  PageRaster(const UvLayoutView& layout, int resolution);  //!< its arrays must outlive the raster
  ~PageRaster();
  PageRaster(const PageRaster&) = delete;
  PageRaster& operator=(const PageRaster&) = delete;

  //! With the charts labelled (`chart`: per triangle, its chart label, kNone for a triangle without UVs,
  //! which is ignored; kept until finish()): sorts the first page's triangles into bands. Once.
  void start(std::span<const std::uint32_t> chart);
  //! The starting thread gave up (an error before or after start()): helpers waiting for it stop waiting.
  void abandon();
  //! Rasterizes bands of the first page until none is left; any number of threads at once. Before start()
  //! it returns at once, or with `wait` it waits for start() or abandon(), or for the run to be stopped:
  //! only a thread that knows another one is on its way to either may wait.
  void help(const RunContext& run, bool wait = false);
  //! Once start() and every help() have returned: the remaining bands and pages (on the executor), and the
  //! figures.
  Result<RasterFigures> finish(const RunContext& run);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace unfold::metrics_detail
