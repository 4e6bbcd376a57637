#pragma once
//! The `unfold` command line: `unfold submit|local IN... -o OUT [options]`.

#include <map>
#include <string>
#include <vector>

#include "common/result.h"

namespace unfold::cli {

enum class Mode { submit, local, help };

struct Command {
  Mode mode = Mode::help;
  std::vector<std::string> inputs;  //!< one or more input files, in command-line order
  std::string output;               //!< the output file; a directory when there are several inputs
  std::string metrics;              //!< the metrics JSON file (a directory with several inputs); empty = none
  std::string metrics_dir;          //!< write DIR/<stem>.metrics.json per input; overrides `metrics`
  std::string server = "http://127.0.0.1:8080";  //!< submit mode only
  std::string api_key;  //!< sent as `Authorization: Bearer KEY`; --api-key or UNFOLD_API_KEY
  std::map<std::string, std::string> options;  //!< job options by their request names (method, padding, ...)
  int retries = 5;                             //!< retries per request on 503/502/504 and connection failures
  int jobs = 1;                                //!< files processed at once (threads), 1..64
  //! local mode: threads that unfold one file's charts at once, 1..256; 0 = the hardware concurrency. The
  //! output does not depend on it.
  int threads = 0;
  bool json = false;                           //!< one JSON object per input file on stdout
  bool quiet = false;                          //!< no progress line even on a terminal
};

//! Parses argv; unknown flags, missing or malformed values and missing IN/-o are invalid_argument errors.
//! Without --api-key, the key comes from the UNFOLD_API_KEY environment variable when it is set.
Result<Command> parse_command_line(int argc, const char* const* argv);

//! The --help text.
const char* usage();

}  // namespace unfold::cli
