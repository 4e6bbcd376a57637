#pragma once
//! All overlapping pairs among many UV triangles: a bounding-volume hierarchy over Morton-sorted triangles
//! traversed against itself, so each candidate pair is tested once with the exact test of uv_triangle.h.
//! Used by the atlas metrics (count every pair) and by the chart gate (stop at the first).

#include <cstdint>
#include <span>

#include "common/result.h"
#include "common/run_context.h"
#include "metrics/uv_triangle.h"

namespace unfold::metrics_detail {

struct OverlapSearchOptions {
  std::uint64_t max_tests =
      50'000'000;              //!< cap on exact pair tests (uvjudge's default); counts become lower bounds
  bool stop_at_first = false;  //!< return as soon as one overlapping pair is found
};

struct OverlapSearchResult {
  std::uint64_t pairs = 0;  //!< overlapping pairs found
  std::uint64_t tests = 0;  //!< exact tests run
  bool truncated = false;   //!< max_tests was hit: pairs is a lower bound
};

//! Triangles must be non-degenerate in UV. `run` may be null (no cancellation polling).
Result<OverlapSearchResult> find_overlapping_pairs(std::span<const UvCorners> triangles,
                                                   const OverlapSearchOptions& options,
                                                   const RunContext* run);

}  // namespace unfold::metrics_detail
