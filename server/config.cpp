#include "config.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdlib>
#include <fstream>
#include <thread>

#include "redis_client.h"

namespace unfold::server {
namespace {

//! The flags that take a value, in --help order; each is also read from UNFOLD_<FLAG>.
constexpr std::string_view kValueFlags[] = {
    "--host",        "--port",         "--workers",          "--data-dir",
    "--max-body-mb", "--queue-size",   "--max-triangles",    "--job-timeout-s",
    "--max-uploads", "--result-ttl-s", "--shutdown-grace-s", "--api-keys-file",
    "--tls-cert",    "--tls-key",      "--cors-origin",      "--redis",
    "--callback-secret", "--sync-max-triangles", "--events-heartbeat-s", "--threads-per-job"};

Result<long long> parse_integer(std::string_view flag, std::string_view text, long long lo, long long hi) {
  long long value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || text.empty())
    return fail(Errc::invalid_argument,
                std::string(flag) + " expects an integer, got '" + std::string(text) + "'");
  if (value < lo || value > hi)
    return fail(Errc::invalid_argument, std::string(flag) + " must be in [" + std::to_string(lo) + ", " +
                                            std::to_string(hi) + "], got " + std::to_string(value));
  return value;
}

//! Sets `target` from an integer flag value in [lo, hi].
template <typename T>
Status set_integer(T& target, std::string_view flag, std::string_view value, long long lo, long long hi) {
  auto parsed = parse_integer(flag, value, lo, hi);
  if (!parsed) return std::unexpected(parsed.error());
  target = static_cast<T>(*parsed);
  return {};
}

Status set_text(std::string& target, std::string_view flag, std::string_view value) {
  if (value.empty()) return fail(Errc::invalid_argument, std::string(flag) + " must not be empty");
  target = std::string(value);
  return {};
}

Status set_path(std::filesystem::path& target, std::string_view flag, std::string_view value) {
  if (value.empty()) return fail(Errc::invalid_argument, std::string(flag) + " must not be empty");
  target = std::filesystem::path(value);
  return {};
}

Status apply_flag(ServerConfig& config, std::string_view flag, std::string_view value) {
  constexpr long long kDay = 24LL * 3600;
  if (flag == "--host") return set_text(config.host, flag, value);
  if (flag == "--port") return set_integer(config.port, flag, value, 0, 65535);
  if (flag == "--workers") return set_integer(config.workers, flag, value, 0, 1024);
  if (flag == "--threads-per-job") return set_integer(config.threads_per_job, flag, value, 0, 256);
  if (flag == "--data-dir") return set_path(config.data_dir, flag, value);
  if (flag == "--max-body-mb") {
    std::size_t mb = 0;
    UNFOLD_RETURN_IF_ERROR(set_integer(mb, flag, value, 1, 1 << 20));
    config.max_body_bytes = mb << 20;
    return {};
  }
  if (flag == "--queue-size") return set_integer(config.queue_size, flag, value, 1, 1 << 20);
  if (flag == "--max-triangles") return set_integer(config.max_triangles, flag, value, 1, 1LL << 40);
  if (flag == "--job-timeout-s") return set_integer(config.job_timeout_s, flag, value, 0, 7 * kDay);
  if (flag == "--max-uploads") return set_integer(config.max_uploads, flag, value, 1, 1 << 16);
  if (flag == "--result-ttl-s") return set_integer(config.result_ttl_s, flag, value, 0, 3650 * kDay);
  if (flag == "--shutdown-grace-s") return set_integer(config.shutdown_grace_s, flag, value, 0, 3600);
  if (flag == "--api-keys-file") return set_path(config.api_keys_file, flag, value);
  if (flag == "--tls-cert") return set_path(config.tls_cert, flag, value);
  if (flag == "--tls-key") return set_path(config.tls_key, flag, value);
  if (flag == "--cors-origin") return set_text(config.cors_origin, flag, value);
  if (flag == "--redis") {
    UNFOLD_RETURN_IF_ERROR(set_text(config.redis_url, flag, value));
    if (auto url = parse_redis_url(value); !url) return std::unexpected(url.error());
    return {};
  }
  if (flag == "--events-heartbeat-s") return set_integer(config.events_heartbeat_s, flag, value, 1, 3600);
  if (flag == "--callback-secret") return set_text(config.callback_secret, flag, value);
  if (flag == "--sync-max-triangles")
    return set_integer(config.sync_max_triangles, flag, value, 1, 1LL << 40);
  return fail(Errc::invalid_argument, "unknown flag " + std::string(flag) + " (see --help)");
}

//! --max-body-mb -> UNFOLD_MAX_BODY_MB
std::string environment_name(std::string_view flag) {
  std::string name = "UNFOLD_";
  for (const char c : flag.substr(2)) name += c == '-' ? '_' : static_cast<char>(std::toupper(c));
  return name;
}

std::string trim(std::string_view text) {
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos) return {};
  const auto last = text.find_last_not_of(" \t\r\n");
  return std::string(text.substr(first, last - first + 1));
}

Status apply_environment(CommandLine& out, const Environment& env) {
  for (const std::string_view flag : kValueFlags) {
    const std::string name = environment_name(flag);
    const auto value = env(name);
    if (!value) continue;
    if (Status applied = apply_flag(out.config, flag, *value); !applied)
      return fail(Errc::invalid_argument, name + ": " + applied.error().message);
  }
  if (const auto value = env("UNFOLD_QUIET"); value && !value->empty() && *value != "0")
    out.config.log_requests = false;
  if (const auto keys = env("UNFOLD_API_KEYS")) {
    std::string_view rest = *keys;
    while (!rest.empty()) {
      const auto comma = rest.find(',');
      std::string key = trim(rest.substr(0, comma));
      rest = comma == std::string_view::npos ? std::string_view() : rest.substr(comma + 1);
      if (!key.empty()) out.config.api_keys.push_back(std::move(key));
    }
  }
  return {};
}

Status apply_arguments(CommandLine& out, std::span<const std::string_view> args) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    std::string_view flag = args[i];
    if (flag == "--help" || flag == "-h") {
      out.help = true;
      continue;
    }
    if (flag == "--quiet") {
      out.config.log_requests = false;
      continue;
    }
    std::string_view value;
    if (const auto eq = flag.find('='); flag.starts_with("--") && eq != std::string_view::npos) {
      value = flag.substr(eq + 1);
      flag = flag.substr(0, eq);
    } else if (i + 1 < args.size()) {
      value = args[++i];
    } else {
      return fail(Errc::invalid_argument, std::string(flag) + " expects a value (see --help)");
    }
    UNFOLD_RETURN_IF_ERROR(apply_flag(out.config, flag, value));
  }
  return {};
}

}  // namespace

Result<CommandLine> parse_command_line(std::span<const std::string_view> args) {
  return parse_command_line(args, [](std::string_view) { return std::optional<std::string>(); });
}

Result<CommandLine> parse_command_line(std::span<const std::string_view> args, const Environment& env) {
  CommandLine out;
  UNFOLD_RETURN_IF_ERROR(apply_environment(out, env));
  UNFOLD_RETURN_IF_ERROR(apply_arguments(out, args));
  if (out.config.tls_cert.empty() != out.config.tls_key.empty())
    return fail(Errc::invalid_argument, "--tls-cert and --tls-key must be given together");
  return out;
}

Environment process_environment() {
  return [](std::string_view name) -> std::optional<std::string> {
    const char* value = std::getenv(std::string(name).c_str());
    if (!value) return std::nullopt;
    return std::string(value);
  };
}

Result<std::vector<std::string>> read_api_keys(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) return fail(Errc::invalid_argument, "--api-keys-file: cannot open " + file.string());
  std::vector<std::string> keys;
  std::string line;
  while (std::getline(in, line)) {
    std::string key = trim(line);
    if (!key.empty() && key[0] != '#') keys.push_back(std::move(key));
  }
  if (keys.empty()) return fail(Errc::invalid_argument, "--api-keys-file: " + file.string() + " has no keys");
  return keys;
}

std::string usage() {
  return "usage: unfold-server [flags]\n"
         "\n"
         "Serves the Unfold HTTP API (proto/openapi.json): POST /v1/jobs with a GLB, glTF or Draco body,\n"
         "then poll GET /v1/jobs/{id} and fetch /result and /metrics.\n"
         "\n"
         "  --host H              address to bind (default 127.0.0.1)\n"
         "  --port P              TCP port, 0..65535; 0 picks a free port (default 8080). Once bound the\n"
         "                        server prints one line 'listening on http://HOST:PORT' to stdout.\n"
         "  --workers N           job worker threads, one job each; 0 = hardware concurrency (default 0)\n"
         "  --threads-per-job N   threads that unfold one job's charts together, 0..256; each worker starts\n"
         "                        N - 1 helpers once. 0 = the workers share hardware concurrency - 1\n"
         "                        helpers, lent to a job while no other job runs: an idle server's job uses\n"
         "                        every core, a busy one runs one thread per job (default 0). Results are\n"
         "                        byte-identical for any N.\n"
         "  --data-dir DIR        where each job gets a folder <id>/ with input.bin, options.json,\n"
         "                        request.json, status.json, result.glb (or result.gltf) and metrics.json\n"
         "                        (default ./unfold-data). On startup every job folder is reloaded:\n"
         "                        finished jobs are served again, queued and interrupted ones run again.\n"
         "  --max-body-mb M       largest accepted request body in MiB; larger bodies get 413 (default 256)\n"
         "  --queue-size Q        jobs that may wait for a worker; more get 503 with Retry-After (default "
         "64)\n"
         "  --max-triangles T     most triangles a job may have (default 5000000). GLB/glTF bodies are\n"
         "                        checked at POST from the accessor counts they declare (422 too_large);\n"
         "                        raw Draco bodies are decoded by the worker, and the job fails with\n"
         "                        error code too_large before any segmentation.\n"
         "  --job-timeout-s S     running time budget of one job; past it the job fails with error code\n"
         "                        timeout; 0 = no budget (default 600)\n"
         "  --max-uploads U       request bodies received at the same time; more get 503 with Retry-After\n"
         "                        (code too_many_uploads; default 16)\n"
         "  --result-ttl-s S      finished jobs older than S seconds are deleted, at startup and by a\n"
         "                        periodic sweep; 0 = keep forever (default 0)\n"
         "  --shutdown-grace-s S  on SIGTERM/SIGINT: stop accepting, let running jobs finish for up to S\n"
         "                        seconds, then stop them and keep them (and the queued ones) as queued on\n"
         "                        disk so that a restart runs them; exit 0 (default 30)\n"
         "  --api-keys-file F     API keys, one a line ('#' lines skipped). With keys (from this file or\n"
         "                        UNFOLD_API_KEYS=k1,k2), every endpoint but /healthz needs\n"
         "                        'Authorization: Bearer KEY', else 401 (code unauthorized)\n"
         "  --tls-cert F          PEM certificate; with --tls-key the server speaks HTTPS only\n"
         "  --tls-key F           PEM private key of --tls-cert\n"
         "  --cors-origin O       answer CORS (Access-Control-Allow-Origin: O, preflight OPTIONS 204);\n"
         "                        off unless given\n"
         "  --redis URL           redis://HOST[:PORT][/DB] (port 6379, db 0 by default): share one job\n"
         "                        queue and job index with every replica given the same URL and the same\n"
         "                        --data-dir (a shared volume). Any replica accepts, runs, answers and\n"
         "                        cancels any job; the jobs of a replica that dies are run by another.\n"
         "                        Without it (the default) the queue is this process' own. An unreachable\n"
         "                        Redis fails the start (exit 1).\n"
         "  --callback-secret S   key of the HMAC-SHA256 signature of job-end callbacks: a job submitted\n"
         "                        with ?callback_url=http(s)://... gets its final status JSON POSTed there\n"
         "                        with 'X-Unfold-Signature: sha256=<hex HMAC of the body>' (4 attempts,\n"
         "                        5 s timeout each, backoff 0.5/1/2 s); without a secret: unsigned\n"
         "  --events-heartbeat-s S  GET /v1/jobs/{id}/events sends a ': heartbeat' comment after S seconds\n"
         "                        without an event, so that proxies keep the stream open (default 5)\n"
         "  --sync-max-triangles T  largest model POST /v1/unwrap answers synchronously; larger ones get\n"
         "                        422 (code too_large): submit them to POST /v1/jobs (default 200000)\n"
         "  --quiet               no per-request log lines on stderr (they are JSON objects, one a line:\n"
         "                        time, level, request_id, method, path, status, duration_ms)\n"
         "  --help, -h            print this text and exit\n"
         "\n"
         "Every flag can also come from the environment as UNFOLD_<FLAG> (--max-body-mb: "
         "UNFOLD_MAX_BODY_MB,\n"
         "--quiet: UNFOLD_QUIET=1); a flag on the command line wins over its variable. Flags also accept "
         "the\n"
         "--flag=value form. Endpoints besides /v1/jobs...: GET /healthz (alive), GET /readyz (503 while\n"
         "loading the data dir, shutting down or with a full queue), GET /metrics (Prometheus text),\n"
         "GET /v1/jobs (listing: state, limit, offset), GET /v1/jobs/{id}/events (status as Server-Sent\n"
         "Events), GET /v1/jobs/{id}/preview.png (the UV layout), POST /v1/unwrap (small jobs answered\n"
         "in the request). Every answer carries X-Request-Id (the client's, or a generated one).\n";
}

int effective_workers(const ServerConfig& config) {
  if (config.workers > 0) return config.workers;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : static_cast<int>(hw);
}

int lone_job_threads() {
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : static_cast<int>(hw);
}

}  // namespace unfold::server
