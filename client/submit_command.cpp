#include <chrono>
#include <cstdio>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "client/commands.h"
#include "client/files.h"
#include "client/progress.h"

// Last: httplib pulls in <resolv.h>, whose `_res` macro breaks Eigen headers included after it.
#include <httplib.h>

namespace unfold::cli {
namespace {

using nlohmann::json;

int report_error(const std::string& message) {
  std::fprintf(stderr, "unfold: %s\n", message.c_str());
  return 1;
}

// The server's JSON error message, or the raw status when the body is not ours.
std::string server_error(const httplib::Result& response) {
  if (!response) return "cannot reach the server: " + httplib::to_string(response.error());
  json body = json::parse(response->body, nullptr, false);
  std::string message = "HTTP " + std::to_string(response->status);
  if (body.is_object() && body.contains("error") && body["error"].is_object())
    message += ": " + body["error"].value("code", std::string()) + ": " + body["error"].value("message", std::string());
  return message;
}

std::string content_type_for(const std::string& path) {
  if (path.ends_with(".gltf")) return "model/gltf+json";
  if (path.ends_with(".glb")) return "model/gltf-binary";
  return "application/octet-stream";
}

std::string query_string(const Command& command) {
  httplib::Params params(command.options.begin(), command.options.end());
  std::string query;
  if (!params.empty()) query.append("?").append(httplib::detail::params_to_query_str(params));
  return query;
}

// Polls the job until it ends; returns the final status document or an error line.
Result<json> wait_for_job(httplib::Client& http, const std::string& location, ProgressLine& progress) {
  auto delay = std::chrono::milliseconds(50);
  while (true) {
    auto response = http.Get(location);
    if (!response || response->status != 200) return fail(Errc::internal, server_error(response));
    json status = json::parse(response->body, nullptr, false);
    if (!status.is_object()) return fail(Errc::internal, "the server sent a status that is not JSON");
    const std::string state = status.value("state", "");
    if (state == "succeeded" || state == "failed" || state == "cancelled") return status;
    progress.update(status.value("stage", state), status.value("progress", 0.0));
    std::this_thread::sleep_for(delay);
    delay = std::min(delay * 2, std::chrono::milliseconds(500));
  }
}

Status download(httplib::Client& http, const std::string& path, const std::string& target) {
  auto response = http.Get(path);
  if (!response || response->status != 200) return fail(Errc::internal, server_error(response));
  return write_file(target, std::span(reinterpret_cast<const std::uint8_t*>(response->body.data()),
                                      response->body.size()));
}

}  // namespace

int run_submit(const Command& command) {
  auto input = read_file(command.input);
  if (!input) return report_error(input.error().message);
  httplib::Client http(command.server);
  if (!http.is_valid()) return report_error("invalid server URL '" + command.server + "'");
  http.set_read_timeout(std::chrono::seconds(300));
  http.set_write_timeout(std::chrono::seconds(300));

  auto posted = http.Post("/v1/jobs" + query_string(command), reinterpret_cast<const char*>(input->data()),
                          input->size(), content_type_for(command.input));
  if (!posted || posted->status != 202) return report_error(server_error(posted));
  json accepted = json::parse(posted->body, nullptr, false);
  const std::string id = accepted.is_object() ? accepted.value("id", "") : "";
  if (id.empty()) return report_error("the server accepted the job but sent no job id");
  const std::string job = "/v1/jobs/" + id;

  ProgressLine progress(!command.quiet);
  auto status = wait_for_job(http, job, progress);
  progress.finish();
  if (!status) return report_error(status.error().message);
  if ((*status)["state"] != "succeeded") {
    const json& error = (*status).value("error", json::object());
    return report_error("job " + id + " " + (*status)["state"].get<std::string>() + ": " +
                        error.value("code", std::string("?")) + ": " + error.value("message", std::string()));
  }
  if (auto s = download(http, job + "/result", command.output); !s) return report_error(s.error().message);
  if (!command.metrics.empty())
    if (auto s = download(http, job + "/metrics", command.metrics); !s) return report_error(s.error().message);
  return 0;
}

}  // namespace unfold::cli
