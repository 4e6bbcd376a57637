// unfold-submit: `unfold submit`, which runs it with its own arguments (see client/CMakeLists.txt).
#include <cstdio>

#include "client/cli_options.h"
#include "client/commands.h"

int main(int argc, char** argv) {
  auto command = unfold::cli::parse_command_line(argc, argv);
  if (!command) {
    std::fprintf(stderr, "unfold: %s\n", command.error().message.c_str());
    return 2;
  }
  if (command->mode != unfold::cli::Mode::submit) {
    std::fprintf(stderr, "unfold: unfold-submit only submits; run it as: unfold submit IN... -o OUT\n");
    return 2;
  }
  return unfold::cli::run_submit(*command);
}
