#pragma once
//! The only place the stages are chained: bytes in, UV-augmented glTF and metrics out.

#include <cstdint>
#include <span>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/result.h"
#include "common/run_context.h"
#include "io/scene.h"
#include "pipeline/job_options.h"

namespace unfold {

struct JobRequest {
  std::span<const std::uint8_t> input;
  JobOptions options;
  ResourceResolver resolver;  //!< for `.gltf` files with external buffers (CLI local mode); may be empty
};

struct JobResult {
  std::vector<std::uint8_t> output;  //!< GLB (or .gltf with embedded buffers)
  nlohmann::json metrics;            //!< proto/schemas/metrics.schema.json
};

//! Stage names reported through RunContext::progress, in order.
inline constexpr const char* kStages[] = {"import", "segment", "unfold", "pack", "export", "metrics"};

Result<JobResult> run_job(const JobRequest& request, RunContext& run);

}  // namespace unfold
