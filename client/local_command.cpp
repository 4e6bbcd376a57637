#include <cstdio>
#include <string>

#include "client/commands.h"
#include "client/files.h"
#include "client/progress.h"
#include "pipeline/pipeline.h"

namespace unfold::cli {

int run_local(const Command& command) {
  auto options = parse_job_options(command.options);
  if (!options) {
    std::fprintf(stderr, "unfold: %s\n", options.error().message.c_str());
    return 2;
  }
  auto input = read_file(command.input);
  if (!input) {
    std::fprintf(stderr, "unfold: %s\n", input.error().message.c_str());
    return 1;
  }
  ProgressLine progress(!command.quiet);
  RunContext run(nullptr, [&progress](std::string_view stage, double f) { progress.update(stage, f); });
  JobRequest request{*input, *options, resolver_next_to(command.input)};
  auto result = run_job(request, run);
  progress.finish();
  if (!result) {
    const Error& e = result.error();
    std::string where = e.pointer.empty() ? "" : " (at " + e.pointer + ")";
    std::fprintf(stderr, "unfold: %s: %s%s\n", std::string(errc_name(e.code)).c_str(), e.message.c_str(),
                 where.c_str());
    return 1;
  }
  Status written = write_file(command.output, result->output);
  if (written && !command.metrics.empty()) {
    const std::string text = result->metrics.dump(2) + "\n";
    written = write_file(command.metrics, std::span(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
  }
  if (!written) {
    std::fprintf(stderr, "unfold: %s\n", written.error().message.c_str());
    return 1;
  }
  return 0;
}

}  // namespace unfold::cli
