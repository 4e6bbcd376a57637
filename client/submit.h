#pragma once
//! One input through an unfold-server: upload (POST /v1/jobs), poll, download result and metrics, each
//! request repeated under a RetryPolicy on 502/503/504 and connection failures.

#include "client/batch.h"
#include "client/cli_options.h"
#include "client/retry.h"
#include "common/run_context.h"

namespace unfold::cli {

//! Submits `file` to `command.server` with `command.options` and `command.api_key` (as a Bearer token).
//! Downloads the metrics (to `file.metrics` when set) when `file.metrics` is set or `command.json` is on,
//! and fills the outcome's summary from them. Never throws; errors are in the outcome.
FileOutcome submit_file(const FileJob& file, const Command& command, const RetryPolicy& retry,
                        const RunContext::ProgressFn& progress);

}  // namespace unfold::cli
