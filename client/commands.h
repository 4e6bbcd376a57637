#pragma once
//! The two things `unfold` does; each returns the process exit status and prints at most one error line.

#include "client/cli_options.h"

namespace unfold::cli {

//! Runs the pipeline in-process.
int run_local(const Command& command);

//! Uploads to an unfold-server, waits, downloads.
int run_submit(const Command& command);

}  // namespace unfold::cli
