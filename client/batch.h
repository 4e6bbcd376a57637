#pragma once
//! Several inputs in one invocation: where each one's outputs go, what happened to each, and a small
//! thread fan-out that processes them `jobs` at a time.

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "client/cli_options.h"
#include "common/result.h"
#include "common/run_context.h"

namespace unfold::cli {

//! One input and the files it produces.
struct FileJob {
  std::size_t index = 0;  //!< position among the command's inputs
  std::string input;      //!< the input path as given
  std::string output;     //!< the result file
  std::string metrics;    //!< the metrics JSON file; empty = not written
};

//! What happened to one input; `state` is "succeeded", "failed" or "cancelled" (the job's own state).
struct FileOutcome {
  std::string job_id;  //!< the server's job id (submit mode, once accepted)
  std::string state = "failed";
  std::string error_code;     //!< the server's or client's error code when not succeeded
  std::string error_message;  //!< one line
  nlohmann::json summary;     //!< the metrics document's `summary` when succeeded, else null

  bool succeeded() const { return state == "succeeded"; }
};

//! Where every input's outputs go. One input: `output`/`metrics` are files. Several: they are directories
//! and the names are DIR/<stem>.glb (or .gltf with format=gltf) and DIR/<stem>.metrics.json; two inputs
//! with the same stem are an invalid_argument error. `metrics_dir` always means a directory.
Result<std::vector<FileJob>> plan_files(const Command& command);

//! Creates the output (and metrics) directories that plan_files' names live in, when missing.
Status make_output_directories(const std::vector<FileJob>& files);

//! The --json object of one input, its keys in the documented order.
nlohmann::ordered_json outcome_json(const FileJob& file, const FileOutcome& outcome, bool with_job_id);

//! The stderr line of one failed input, without "unfold: " and the newline: "IN: reason".
std::string failure_line(const FileJob& file, const FileOutcome& outcome);

//! Runs `work` over every file with up to `jobs` threads (files are taken in order); `done` is called
//! under a lock as each finishes. Returns the outcomes in input order.
std::vector<FileOutcome> run_batch(const std::vector<FileJob>& files, int jobs,
                                   const std::function<FileOutcome(const FileJob&)>& work,
                                   const std::function<void(const FileJob&, const FileOutcome&)>& done);

//! How one input is processed (submit or local); `progress` takes the file's stage and fraction.
using FileWork = std::function<FileOutcome(const FileJob&, const RunContext::ProgressFn& progress)>;

//! The whole command: plans the files, creates the directories, runs `work` over them `command.jobs` at a
//! time with the progress line, prints each outcome (a JSON line on stdout with --json; a line on stderr
//! per failure) and returns the exit status: 0 all succeeded, 1 any failed, 2 a usage error.
int run_files(const Command& command, const FileWork& work);

}  // namespace unfold::cli
