#include <cstdio>
#include <string>

#include "client/batch.h"
#include "client/commands.h"
#include "client/files.h"
#include "common/heap_tuning.h"
#include "pipeline/pipeline.h"
#include "pool/thread_pool.h"

namespace unfold::cli {
namespace {

FileOutcome failed(const Error& e) {
  FileOutcome outcome;
  outcome.error_code = std::string(errc_name(e.code));
  const std::string where = e.pointer.empty() ? "" : " (at " + e.pointer + ")";
  outcome.error_message = outcome.error_code + ": " + e.message + where;
  if (e.code == Errc::cancelled) outcome.state = "cancelled";
  return outcome;
}

// Runs one file through the pipeline; each call owns its RunContext, so files may run on separate threads.
// `pool` may be shared by files running at once: a parallel_for that finds it busy runs serially.
FileOutcome local_file(const FileJob& file, const JobOptions& options, bool want_summary,
                       const RunContext::ProgressFn& progress, Executor& pool) {
  auto input = read_file(file.input);
  if (!input) return failed(input.error());
  RunContext run(nullptr, progress);
  run.set_executor(&pool);
  JobRequest request{*input, options, resolver_next_to(file.input)};
  auto result = run_job(request, run);
  if (!result) return failed(result.error());
  Status written = write_file(file.output, result->output);
  if (written && !file.metrics.empty()) {
    const std::string text = result->metrics.dump(2) + "\n";
    written =
        write_file(file.metrics, std::span(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
  }
  if (!written) return failed(written.error());
  FileOutcome outcome;
  outcome.state = "succeeded";
  if (want_summary && result->metrics.is_object() && result->metrics.contains("summary"))
    outcome.summary = result->metrics["summary"];
  return outcome;
}

}  // namespace

int run_local(const Command& command) {
  auto options = parse_job_options(command.options);
  if (!options) {
    std::fprintf(stderr, "unfold: %s\n", options.error().message.c_str());
    return 2;
  }
  // The helpers' arenas on 2 MiB pages too, as main() put the main heap (common/heap_tuning.h).
  ThreadPool pool(command.threads > 0 ? static_cast<std::size_t>(command.threads) : default_thread_count(),
                  [] { thread_heap_on_huge_pages(); });
  return run_files(command, [&](const FileJob& file, const RunContext::ProgressFn& progress) {
    return local_file(file, *options, command.json, progress, pool);
  });
}

}  // namespace unfold::cli
