#pragma once
//! The two things `unfold` does, over one input or several; each returns the process exit status and prints
//! at most one error line per failed input (plus, with --json, one JSON line per input on stdout).

#include "client/cli_options.h"

namespace unfold::cli {

//! Runs the pipeline in-process (`command.jobs` files at a time).
int run_local(const Command& command);

//! Uploads to an unfold-server, waits, downloads (`command.jobs` files at a time, retrying as configured).
int run_submit(const Command& command);

}  // namespace unfold::cli
