#pragma once
//! The metrics document of a job (proto/schemas/metrics.schema.json).

#include <span>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/scene.h"
#include "metrics/metrics.h"
#include "pipeline/atlas_builder.h"
#include "pipeline/job_options.h"

namespace unfold {

struct PrimitiveReport {
  const ScenePrimitive* primitive = nullptr;
  WrittenPrimitive written;
  AtlasMetrics metrics;
  TopologyRepairs repairs;
  GateReport gate;
  std::uint64_t charts_scaled_down = 0;  //!< charts scaled down to fit a page at the fixed texel density
};

//! A shared atlas (options "atlas": "mesh" | "file"): its members and the metrics of all of them together.
struct AtlasReport {
  std::vector<std::size_t> primitives;  //!< indices into the report's primitives
  AtlasMetrics metrics;
};

//! With shared atlases the summary combines the atlases (as `uvjudge --atlas mesh|file`), else the primitives.
nlohmann::json make_report(std::span<const PrimitiveReport> primitives, std::span<const AtlasReport> atlases,
                           const JobOptions& options,
                           const StageTimes& times, double total_seconds);

}  // namespace unfold
