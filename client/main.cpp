// unfold: the command-line client (run locally, or submit to a server through unfold-submit).
#include <unistd.h>

#include <cerrno>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <system_error>

#include "client/cli_options.h"
#include "client/commands.h"
#include "common/heap_tuning.h"

namespace {

//! Runs unfold-submit from this executable's folder with the same arguments (from PATH when the folder is
//! unknown); returns only when it cannot.
int hand_over_to_submit(char** argv) {
  std::error_code error;
  std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
  if (error) self = argv[0];
  const std::string helper =
      self.has_parent_path() ? (self.parent_path() / "unfold-submit").string() : std::string("unfold-submit");
  ::execvp(helper.c_str(), argv);
  std::fprintf(stderr, "unfold: submit runs %s, which is missing or cannot run: %s\n", helper.c_str(),
               std::strerror(errno));
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  auto command = unfold::cli::parse_command_line(argc, argv);
  if (!command) {
    std::fprintf(stderr, "unfold: %s\n", command.error().message.c_str());
    return 2;
  }
  switch (command->mode) {
    case unfold::cli::Mode::help: std::fputs(unfold::cli::usage(), stdout); return argc < 2 ? 2 : 0;
    case unfold::cli::Mode::submit:
      return hand_over_to_submit(argv);
    case unfold::cli::Mode::local:
      break;
  }
  // One job and exit: keep everything freed for reuse, on huge pages (common/heap_tuning.h).
  unfold::keep_freed_memory_for_reuse(std::size_t{2} << 30);
  unfold::reserve_heap_on_huge_pages(std::size_t{1} << 30);
  return unfold::cli::run_local(*command);
}
