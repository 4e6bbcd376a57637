#pragma once
//! The server's configuration: every flag, its default, its UNFOLD_<FLAG> environment variable, and the help
//! text that documents them.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "common/result.h"

namespace unfold::server {

struct ServerConfig {
  std::string host = "127.0.0.1";                    //!< --host: address to bind
  int port = 8080;                                   //!< --port: TCP port; 0 picks an ephemeral one
  int workers = 0;                                   //!< --workers: job threads; 0 = hardware concurrency
  //! --threads-per-job: threads that unfold one job's charts together (the job's worker plus helpers of its
  //! own, started once); 0 = the hardware concurrency divided by the workers, at least 1, so that all the
  //! workers busy never run more threads than cores. Results do not depend on it.
  int threads_per_job = 0;
  std::filesystem::path data_dir = "./unfold-data";  //!< --data-dir: per-job folders live here
  std::size_t max_body_bytes = 256u << 20;           //!< --max-body-mb: request bodies above this get 413
  std::size_t queue_size = 64;  //!< --queue-size: queued (not yet running) jobs before 503
  //! --max-triangles: a job whose declared (glTF) or decoded (Draco) triangle count exceeds this is refused
  std::uint64_t max_triangles = 5'000'000;
  int job_timeout_s = 600;     //!< --job-timeout-s: running time budget per job; 0 = none
  int max_uploads = 16;        //!< --max-uploads: request bodies received at once before 503
  long long result_ttl_s = 0;  //!< --result-ttl-s: finished jobs older than this are deleted; 0 = never
  int shutdown_grace_s = 30;   //!< --shutdown-grace-s: on SIGTERM, how long running jobs may finish
  std::filesystem::path api_keys_file;  //!< --api-keys-file: one key a line; empty = none
  std::vector<std::string> api_keys;    //!< UNFOLD_API_KEYS (comma-separated) plus the file's keys
  std::filesystem::path tls_cert;       //!< --tls-cert: PEM certificate; with --tls-key, serve HTTPS
  std::filesystem::path tls_key;        //!< --tls-key: PEM private key
  std::string cors_origin;              //!< --cors-origin: the allowed origin; empty = no CORS headers
  std::string redis_url;                //!< --redis: redis://host[:port][/db] shared queue; empty = none
  //! --callback-secret: HMAC-SHA256 key of the X-Unfold-Signature header on job-end callbacks; empty =
  //! callbacks are sent unsigned
  std::string callback_secret;
  int events_heartbeat_s = 5;  //!< --events-heartbeat-s: /events sends a comment after this much silence
  //! --sync-max-triangles: POST /v1/unwrap refuses models that declare more triangles (use /v1/jobs)
  std::uint64_t sync_max_triangles = 200'000;
  bool log_requests = true;             //!< --quiet turns the per-request JSON log lines off
};

struct CommandLine {
  ServerConfig config;
  bool help = false;  //!< --help / -h was given: print usage() and exit 0
};

//! Looks up an environment variable; nullopt when unset.
using Environment = std::function<std::optional<std::string>(std::string_view name)>;

//! Parses the arguments after the program name; unknown flags, missing or out-of-range values are
//! invalid_argument errors naming the flag.
Result<CommandLine> parse_command_line(std::span<const std::string_view> args);

//! The same, with every flag first taken from `env` as UNFOLD_<FLAG> (--max-body-mb: UNFOLD_MAX_BODY_MB),
//! plus UNFOLD_API_KEYS (comma-separated keys); flags on the command line win. Bad environment values are
//! invalid_argument errors naming the variable.
Result<CommandLine> parse_command_line(std::span<const std::string_view> args, const Environment& env);

//! The process environment (getenv).
Environment process_environment();

//! The keys of an API key file: one a line, surrounding blanks trimmed, empty lines and '#' lines skipped.
Result<std::vector<std::string>> read_api_keys(const std::filesystem::path& file);

//! The --help text.
std::string usage();

//! The worker count to use: config.workers, or the hardware concurrency (at least 1) when 0.
int effective_workers(const ServerConfig& config);

//! With --threads-per-job 0, the threads a job runs on while it is the only one running: every core (at
//! least 1).
int lone_job_threads();

}  // namespace unfold::server
