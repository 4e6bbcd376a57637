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
};

nlohmann::json make_report(std::span<const PrimitiveReport> primitives, const JobOptions& options,
                           const StageTimes& times, double total_seconds);

}  // namespace unfold
