#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>

#include "client/commands.h"
#include "client/event_stream.h"
#include "client/files.h"
#include "client/submit.h"

// Last: httplib pulls in <resolv.h>, whose `_res` macro breaks Eigen headers included after it.
#include <httplib.h>

namespace unfold::cli {
namespace {

using nlohmann::json;

// A client-side or server-side failure, as the outcome reports it.
struct Failure {
  std::string code;
  std::string message;
};

// The last response of a request that may have been repeated, and how many retries it took.
struct Sent {
  httplib::Result response;
  int retries = 0;
};

// Why a response is not what we wanted: the server's JSON error, the raw status, or the transport error.
Failure server_failure(const Sent& sent) {
  const std::string after = sent.retries > 0 ? " (after " + std::to_string(sent.retries) + " retr" +
                                                   (sent.retries == 1 ? "y)" : "ies)")
                                             : "";
  if (!sent.response)
    return {"unreachable", "cannot reach the server: " + httplib::to_string(sent.response.error()) + after};
  const httplib::Response& r = *sent.response;
  json body = json::parse(r.body, nullptr, false);
  Failure failure{"http_" + std::to_string(r.status), "HTTP " + std::to_string(r.status)};
  if (body.is_object() && body.contains("error") && body["error"].is_object()) {
    const json& error = body["error"];
    if (error.contains("code") && error["code"].is_string()) failure.code = error["code"].get<std::string>();
    failure.message +=
        ": " + failure.code + ": " +
        (error.contains("message") && error["message"].is_string() ? error["message"].get<std::string>()
                                                                   : std::string());
  }
  if (r.status == 401) failure.message += " (check --api-key or UNFOLD_API_KEY)";
  if (r.status == 503 && sent.retries > 0) failure.message += " — the server is still busy";
  failure.message += after;
  return failure;
}

// Repeats `attempt` while it fails to connect or answers 502/503/504, at most policy.retries times.
template <class Attempt>
Sent send(const RetryPolicy& policy, Attempt&& attempt) {
  Sent sent{attempt(), 0};
  while (sent.retries < policy.retries) {
    std::optional<int> retry_after;
    if (sent.response) {
      if (!is_retryable_status(sent.response->status)) break;
      if (sent.response->has_header("Retry-After"))
        retry_after = parse_retry_after(sent.response->get_header_value("Retry-After"));
    }
    policy.sleep(retry_delay(policy, sent.retries, retry_after));
    ++sent.retries;
    sent.response = attempt();
  }
  return sent;
}

bool answered(const Sent& sent, int status) { return sent.response && sent.response->status == status; }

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

// 32 hex digits from the input bytes and the query: repeating a POST whose answer was lost (a connection
// failure) then finds the job it created instead of starting another, on servers that honour the header.
std::string idempotency_key(const std::vector<std::uint8_t>& bytes, const std::string& query) {
  auto fnv = [&](std::uint64_t h) {
    for (std::uint8_t b : bytes) h = (h ^ b) * 0x100000001b3ull;
    for (char c : query) h = (h ^ static_cast<std::uint8_t>(c)) * 0x100000001b3ull;
    return h;
  };
  char text[33];
  std::snprintf(text, sizeof text, "%016llx%016llx",
                static_cast<unsigned long long>(fnv(0xcbf29ce484222325ull)),
                static_cast<unsigned long long>(fnv(0x84222325cbf29ce4ull)));
  return text;
}

// Whether `status` is a job status document (an object with a string "state").
bool is_status(const json& status) {
  return status.is_object() && status.contains("state") && status["state"].is_string();
}

bool is_finished(const json& status) {
  const std::string state = status["state"].get<std::string>();
  return state == "succeeded" || state == "failed" || state == "cancelled";
}

void report_progress(const json& status, const RunContext::ProgressFn& progress) {
  if (!progress) return;
  const double fraction =
      status.contains("progress") && status["progress"].is_number() ? status["progress"].get<double>() : 0.0;
  const std::string stage =
      status.contains("stage") && status["stage"].is_string() ? status["stage"].get<std::string>() : "";
  progress(stage.empty() ? status["state"].get<std::string>() : stage, fraction);
}

// Follows the job's event stream until it sends a finished status, and returns that status: the end is seen
// the moment it happens, where polling sleeps out its delay (on a 0.4 s job, polling returned after 0.8 s).
// Nothing when the stream cannot be had (a server or proxy without it) or ends first; the caller then polls.
std::optional<json> follow_events(httplib::Client& http, const std::string& location,
                                  const RunContext::ProgressFn& progress) {
  EventStreamParser parser;
  std::optional<json> finished;
  auto on_event = [&](const ServerEvent& event) {
    if (event.name != "status") return true;
    json status = json::parse(event.data, nullptr, false);
    if (!is_status(status)) return true;
    if (is_finished(status)) {
      finished = std::move(status);
      return false;  // done: the rest of the stream is not needed
    }
    report_progress(status, progress);
    return true;
  };
  http.Get(
      location + "/events", [](const httplib::Response& response) { return response.status == 200; },
      [&](const char* data, std::size_t size) {
        return parser.feed({data, size}, on_event);
      });
  return finished;
}

// Waits for the job to end (its event stream, else polling); the final status document.
Result<json> wait_for_job(httplib::Client& http, const std::string& location, const RetryPolicy& policy,
                          const RunContext::ProgressFn& progress, Failure& failure) {
  if (auto finished = follow_events(http, location, progress)) return std::move(*finished);
  auto delay = std::chrono::milliseconds(50);
  while (true) {
    Sent sent = send(policy, [&] { return http.Get(location); });
    if (!answered(sent, 200)) {
      failure = server_failure(sent);
      return fail(Errc::internal, failure.message);
    }
    json status = json::parse(sent.response->body, nullptr, false);
    if (!is_status(status)) {
      failure = {"bad_response", "the server sent a status that is not a job status"};
      return fail(Errc::internal, failure.message);
    }
    if (is_finished(status)) return status;
    report_progress(status, progress);
    std::this_thread::sleep_for(delay);
    delay = std::min(delay * 2, std::chrono::milliseconds(500));
  }
}

// GETs `path`; its body, or the failure.
Result<std::string> fetch(httplib::Client& http, const std::string& path, const RetryPolicy& policy,
                          Failure& failure) {
  Sent sent = send(policy, [&] { return http.Get(path); });
  if (!answered(sent, 200)) {
    failure = server_failure(sent);
    return fail(Errc::internal, failure.message);
  }
  return std::move(sent.response->body);
}

Status write_text(const std::string& path, const std::string& body) {
  return write_file(path, std::span(reinterpret_cast<const std::uint8_t*>(body.data()), body.size()));
}

FileOutcome failed(FileOutcome outcome, Failure failure) {
  outcome.state = "failed";
  outcome.error_code = std::move(failure.code);
  outcome.error_message = std::move(failure.message);
  return outcome;
}

FileOutcome submit_or_fail(const FileJob& file, const Command& command, const RetryPolicy& retry,
                           const RunContext::ProgressFn& progress) {
  FileOutcome outcome;
  auto input = read_file(file.input);
  if (!input) return failed(outcome, {std::string(errc_name(input.error().code)), input.error().message});
  httplib::Client http(command.server);
  if (!http.is_valid())
    return failed(outcome, {"invalid_argument", "invalid server URL '" + command.server + "'"});
  http.set_connection_timeout(std::chrono::seconds(10));
  http.set_read_timeout(std::chrono::seconds(300));
  http.set_write_timeout(std::chrono::seconds(300));
  if (!command.api_key.empty()) http.set_bearer_token_auth(command.api_key);

  const std::string query = query_string(command);
  const httplib::Headers headers = {{"Idempotency-Key", idempotency_key(*input, query)}};
  Sent posted = send(retry, [&] {
    return http.Post(("/v1/jobs" + query).c_str(), headers, reinterpret_cast<const char*>(input->data()),
                     input->size(), content_type_for(file.input).c_str());
  });
  // 202 for a new job; 200 when an idempotent server returns the existing one.
  if (!answered(posted, 202) && !answered(posted, 200)) return failed(outcome, server_failure(posted));
  json accepted = json::parse(posted.response->body, nullptr, false);
  if (accepted.is_object() && accepted.contains("id") && accepted["id"].is_string())
    outcome.job_id = accepted["id"].get<std::string>();
  if (outcome.job_id.empty())
    return failed(outcome, {"bad_response", "the server accepted the job but sent no job id"});
  const std::string job = "/v1/jobs/" + outcome.job_id;

  Failure failure;
  auto status = wait_for_job(http, job, retry, progress, failure);
  if (!status) return failed(outcome, failure);
  if ((*status)["state"] != "succeeded") {
    const json error =
        status->contains("error") && (*status)["error"].is_object() ? (*status)["error"] : json::object();
    outcome = failed(
        outcome, {error.value("code", std::string("unknown")),
                  "job " + outcome.job_id + " " + (*status)["state"].get<std::string>() + ": " +
                      error.value("code", std::string("?")) + ": " + error.value("message", std::string())});
    outcome.state = (*status)["state"].get<std::string>();
    return outcome;
  }
  auto result = fetch(http, job + "/result", retry, failure);
  if (!result) return failed(outcome, failure);
  if (auto s = write_text(file.output, *result); !s) return failed(outcome, {"io", s.error().message});
  if (!file.metrics.empty() || command.json) {
    auto metrics = fetch(http, job + "/metrics", retry, failure);
    if (!metrics) return failed(outcome, failure);
    if (!file.metrics.empty())
      if (auto s = write_text(file.metrics, *metrics); !s) return failed(outcome, {"io", s.error().message});
    json document = json::parse(*metrics, nullptr, false);
    if (document.is_object() && document.contains("summary")) outcome.summary = document["summary"];
  }
  outcome.state = "succeeded";
  return outcome;
}

}  // namespace

FileOutcome submit_file(const FileJob& file, const Command& command, const RetryPolicy& retry,
                        const RunContext::ProgressFn& progress) {
  try {
    return submit_or_fail(file, command, retry, progress);
  } catch (const std::exception& e) {  // httplib or a std::bad_alloc: report, never escape a worker thread
    FileOutcome outcome;
    return failed(outcome, {"internal", std::string("unexpected error: ") + e.what()});
  }
}

int run_submit(const Command& command) {
  return run_files(command, [&command](const FileJob& file, const RunContext::ProgressFn& progress) {
    RetryPolicy retry;
    retry.retries = command.retries;
    retry.jitter_seed = file.index;
    return submit_file(file, command, retry, progress);
  });
}

}  // namespace unfold::cli
