#pragma once
//! The `unfold` command line: `unfold submit|local IN -o OUT [options]`.

#include <map>
#include <string>

#include "common/result.h"

namespace unfold::cli {

enum class Mode { submit, local, help };

struct Command {
  Mode mode = Mode::help;
  std::string input;
  std::string output;
  std::string metrics;                            //!< where to write the metrics JSON; empty = don't
  std::string server = "http://127.0.0.1:8080";  //!< submit mode only
  std::map<std::string, std::string> options;     //!< job options by their request names (method, padding, ...)
  bool quiet = false;                             //!< no progress line even on a terminal
};

//! Parses argv; unknown flags, missing values and missing IN/-o are invalid_argument errors.
Result<Command> parse_command_line(int argc, const char* const* argv);

//! The --help text.
const char* usage();

}  // namespace unfold::cli
