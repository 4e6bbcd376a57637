#pragma once
//! The server's command line: every flag, its default, and the help text that documents them.

#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>

#include "common/result.h"

namespace unfold::server {

struct ServerConfig {
  std::string host = "127.0.0.1";                    //!< --host: address to bind
  int port = 8080;                                   //!< --port: TCP port; 0 picks an ephemeral one
  int workers = 0;                                   //!< --workers: job threads; 0 = hardware concurrency
  std::filesystem::path data_dir = "./unfold-data";  //!< --data-dir: per-job folders live here
  std::size_t max_body_bytes = 256u << 20;           //!< --max-body-mb: request bodies above this get 413
  std::size_t queue_size = 64;  //!< --queue-size: queued (not yet running) jobs before 503
};

struct CommandLine {
  ServerConfig config;
  bool help = false;  //!< --help / -h was given: print usage() and exit 0
};

//! Parses the arguments after the program name; unknown flags, missing or out-of-range values are
//! invalid_argument errors naming the flag.
Result<CommandLine> parse_command_line(std::span<const std::string_view> args);

//! The --help text.
std::string usage();

//! The worker count to use: config.workers, or the hardware concurrency (at least 1) when 0.
int effective_workers(const ServerConfig& config);

}  // namespace unfold::server
