#pragma once
//! Metrics as the JSON document of proto/schemas/metrics.schema.json.

#include <nlohmann/json.hpp>

#include "metrics/metrics.h"

namespace unfold {

//! The `summary`-style object of one atlas (or of the combined file total).
nlohmann::json to_json(const AtlasMetrics& metrics);

}  // namespace unfold
