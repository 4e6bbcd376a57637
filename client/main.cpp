// unfold: the command-line client (submit to a server, or run locally).
#include <cstddef>
#include <cstdio>

#include "client/cli_options.h"
#include "client/commands.h"
#include "common/heap_tuning.h"

int main(int argc, char** argv) {
  // One job and exit: keep everything freed for reuse, on huge pages (common/heap_tuning.h).
  unfold::keep_freed_memory_for_reuse(std::size_t{2} << 30);
  unfold::reserve_heap_on_huge_pages(std::size_t{1} << 30);
  auto command = unfold::cli::parse_command_line(argc, argv);
  if (!command) {
    std::fprintf(stderr, "unfold: %s\n", command.error().message.c_str());
    return 2;
  }
  switch (command->mode) {
    case unfold::cli::Mode::help: std::fputs(unfold::cli::usage(), stdout); return argc < 2 ? 2 : 0;
    case unfold::cli::Mode::local: return unfold::cli::run_local(*command);
    case unfold::cli::Mode::submit: return unfold::cli::run_submit(*command);
  }
  return 2;
}
