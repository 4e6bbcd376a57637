#include "config.h"

#include <charconv>
#include <thread>

namespace unfold::server {
namespace {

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

Status apply_flag(ServerConfig& config, std::string_view flag, std::string_view value) {
  if (flag == "--host") {
    if (value.empty()) return fail(Errc::invalid_argument, "--host must not be empty");
    config.host = std::string(value);
  } else if (flag == "--port") {
    auto port = parse_integer(flag, value, 0, 65535);
    if (!port) return std::unexpected(port.error());
    config.port = static_cast<int>(*port);
  } else if (flag == "--workers") {
    auto workers = parse_integer(flag, value, 0, 1024);
    if (!workers) return std::unexpected(workers.error());
    config.workers = static_cast<int>(*workers);
  } else if (flag == "--data-dir") {
    if (value.empty()) return fail(Errc::invalid_argument, "--data-dir must not be empty");
    config.data_dir = std::filesystem::path(value);
  } else if (flag == "--max-body-mb") {
    auto mb = parse_integer(flag, value, 1, 1 << 20);
    if (!mb) return std::unexpected(mb.error());
    config.max_body_bytes = static_cast<std::size_t>(*mb) << 20;
  } else if (flag == "--queue-size") {
    auto size = parse_integer(flag, value, 1, 1 << 20);
    if (!size) return std::unexpected(size.error());
    config.queue_size = static_cast<std::size_t>(*size);
  } else {
    return fail(Errc::invalid_argument, "unknown flag " + std::string(flag) + " (see --help)");
  }
  return {};
}

}  // namespace

Result<CommandLine> parse_command_line(std::span<const std::string_view> args) {
  CommandLine out;
  for (std::size_t i = 0; i < args.size(); ++i) {
    std::string_view flag = args[i];
    if (flag == "--help" || flag == "-h") {
      out.help = true;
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
  return out;
}

std::string usage() {
  return "usage: unfold-server [flags]\n"
         "\n"
         "Serves the Unfold HTTP API (proto/openapi.json): POST /v1/jobs with a GLB, glTF or Draco body,\n"
         "then poll GET /v1/jobs/{id} and fetch /result and /metrics.\n"
         "\n"
         "  --host H          address to bind (default 127.0.0.1)\n"
         "  --port P          TCP port, 0..65535; 0 picks a free port (default 8080). Once bound the server\n"
         "                    prints one line 'listening on http://HOST:PORT' to stdout.\n"
         "  --workers N       job worker threads, one job each; 0 = hardware concurrency (default 0)\n"
         "  --data-dir DIR    where each job gets a folder <id>/ with input.bin, options.json, status.json,\n"
         "                    result.glb (or result.gltf) and metrics.json (default ./unfold-data)\n"
         "  --max-body-mb M   largest accepted request body in MiB; larger bodies get 413 (default 256)\n"
         "  --queue-size Q    jobs that may wait for a worker; more get 503 with Retry-After (default 64)\n"
         "  --help, -h        print this text and exit\n"
         "\n"
         "Flags also accept the --flag=value form. SIGINT or SIGTERM stops the listener, cancels queued and\n"
         "running jobs, and exits 0.\n";
}

int effective_workers(const ServerConfig& config) {
  if (config.workers > 0) return config.workers;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : static_cast<int>(hw);
}

}  // namespace unfold::server
