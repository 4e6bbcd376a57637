#include "routes.h"

#include <httplib.h>

#include <cctype>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <map>
#include <optional>
#include <regex>
#include <string>
#include <utility>
#include <vector>

#include "error_mapping.h"
#include "proto/documents.h"

namespace unfold::server {
namespace {

constexpr const char* kJson = "application/json";
constexpr const char* kRetryAfterSeconds = "2";
//! The id segment of a job path; anything else is validated again by is_valid_job_id.
constexpr const char* kIdPattern = "([^/]+)";

std::string rfc3339(JobStatus::Time time) {
  const auto since_epoch = time.time_since_epoch();
  const auto seconds = std::chrono::duration_cast<std::chrono::seconds>(since_epoch);
  const auto millis = std::chrono::duration_cast<std::chrono::milliseconds>(since_epoch - seconds).count();
  const std::time_t t = static_cast<std::time_t>(seconds.count());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char text[80];
  std::snprintf(text, sizeof text, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900, tm.tm_mon + 1,
                tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(millis));
  return text;
}

void send_json(httplib::Response& res, int status, const nlohmann::json& body) {
  res.status = status;
  res.set_content(body.dump(), kJson);
}

void send_error(httplib::Response& res, const ApiError& error) {
  send_json(res, error.status, error_body(error));
}

//! The media type of a Content-Type value, lowercased, without parameters.
std::string media_type(std::string_view content_type) {
  std::string type(content_type.substr(0, content_type.find(';')));
  while (!type.empty() && type.back() == ' ') type.pop_back();
  for (char& c : type) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return type;
}

std::uint32_t read_u32_le(std::string_view bytes, std::size_t offset) {
  std::uint32_t value = 0;
  for (int i = 3; i >= 0; --i) value = (value << 8) | static_cast<unsigned char>(bytes[offset + i]);
  return value;
}

Status check_glb_header(std::string_view body) {
  if (body.size() < 12) return fail(Errc::malformed_input, "the GLB header is truncated");
  if (read_u32_le(body, 4) != 2) return fail(Errc::unsupported, "only GLB version 2 is supported");
  if (read_u32_le(body, 8) != body.size())
    return fail(Errc::malformed_input, "the GLB header's length (" + std::to_string(read_u32_le(body, 8)) +
                                           ") differs from the body size (" + std::to_string(body.size()) +
                                           ")");
  return {};
}

bool starts_json_object(std::string_view body) {
  if (body.starts_with("\xEF\xBB\xBF")) body.remove_prefix(3);  // a UTF-8 byte-order mark
  const auto first = body.find_first_not_of(" \t\r\n");
  return first != std::string_view::npos && body[first] == '{';
}

//! A path segment that is not a job id names no job.
std::optional<ApiError> check_id(const std::string& id) {
  if (is_valid_job_id(id)) return std::nullopt;
  return api_error(ApiErrc::not_found, "no job with that id (ids are 32 lowercase hex digits)");
}

std::optional<JobStatus> find_job(const RouteContext& context, const httplib::Request& req,
                                  httplib::Response& res) {
  const std::string id = req.matches[1];
  if (auto bad = check_id(id)) {
    send_error(res, *bad);
    return std::nullopt;
  }
  auto status = context.queue.status(id);
  if (!status) send_error(res, api_error(ApiErrc::not_found, "no job with id " + id));
  return status;
}

//! The error to answer for a job that is not (successfully) finished, or nullopt when it has succeeded.
std::optional<ApiError> not_succeeded(const JobStatus& status) {
  if (status.state == JobState::succeeded) return std::nullopt;
  if (is_finished(status.state) && status.error) return job_failed_error(*status.error);
  return api_error(ApiErrc::not_ready, "the job is " + std::string(job_state_name(status.state)));
}

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

//! Percent-decoding of one query component ('+' is a space).
std::string url_decode(std::string_view text) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '+') {
      out += ' ';
    } else if (text[i] == '%' && i + 2 < text.size() && hex_value(text[i + 1]) >= 0 &&
               hex_value(text[i + 2]) >= 0) {
      out += static_cast<char>(hex_value(text[i + 1]) * 16 + hex_value(text[i + 2]));
      i += 2;
    } else {
      out += text[i];
    }
  }
  return out;
}

//! The options from the URL's query string only: httplib also merges form-encoded bodies into req.params,
//! and a model posted with curl's default Content-Type would otherwise be read as options.
Result<std::map<std::string, std::string>> query_options(const httplib::Request& req) {
  std::map<std::string, std::string> pairs;
  const auto question = req.target.find('?');
  if (question == std::string::npos) return pairs;
  std::string_view query = std::string_view(req.target).substr(question + 1);
  while (!query.empty()) {
    const auto amp = query.find('&');
    const std::string_view item = query.substr(0, amp);
    query = amp == std::string_view::npos ? std::string_view() : query.substr(amp + 1);
    if (item.empty()) continue;
    const auto eq = item.find('=');
    const std::string key = url_decode(item.substr(0, eq));
    const std::string value = eq == std::string_view::npos ? "" : url_decode(item.substr(eq + 1));
    if (!pairs.emplace(key, value).second)
      return fail(Errc::invalid_argument, "query parameter '" + key + "' is given more than once");
  }
  return pairs;
}

JobQueue::Work make_work(const RouteContext& context, const std::string& id, const JobOptions& options) {
  const JobStore& store = context.store;
  JobRunner runner = context.runner;
  const char* result_name =
      options.output.container == OutputContainer::gltf_embedded ? "result.gltf" : "result.glb";
  return [&store, runner, id, options, result_name](RunContext& run) -> Status {
    auto input = store.read_input(id);
    if (!input) return std::unexpected(input.error());
    JobRequest request{*input, options, {}};
    auto result = runner(request, run);
    if (!result) return std::unexpected(result.error());
    return store.write_result(id, result_name, result->output, result->metrics);
  };
}

//! Reads the body through httplib's content reader: that path applies our size limit but skips httplib's
//! own handling of form-encoded bodies (an 8 KiB cap and parsing into params), which would otherwise hit
//! every model posted with curl's default Content-Type.
std::optional<ApiError> read_body(const RouteContext& context, const httplib::ContentReader& reader,
                                  httplib::Response& res, std::string& body) {
  bool too_large = false;
  const bool complete = reader([&](const char* data, std::size_t length) {
    if (body.size() + length > context.max_body_bytes) {
      too_large = true;
      return false;
    }
    body.append(data, length);
    return true;
  });
  // httplib itself refuses a Content-Length over its payload limit (set to ours) before our receiver sees a
  // byte, and drains the body so that the client reads the answer.
  if (too_large || body.size() > context.max_body_bytes || res.status == kStatusPayloadTooLarge)
    return error_for_status(kStatusPayloadTooLarge);
  if (!complete) return api_error(ApiErrc::bad_request, "the request body could not be read");
  return std::nullopt;
}

void post_job(const RouteContext& context, const httplib::Request& req, httplib::Response& res,
              const httplib::ContentReader& reader) {
  std::string body;
  if (auto error = read_body(context, reader, res, body)) return send_error(res, *error);
  if (Status input = check_input(body, req.get_header_value("Content-Type")); !input)
    return send_error(res, api_error(input.error()));
  auto pairs = query_options(req);
  if (!pairs) return send_error(res, api_error(pairs.error()));
  auto options = parse_job_options(*pairs);
  if (!options) return send_error(res, api_error(options.error()));

  JobStatus initial;
  initial.id = new_job_id();
  initial.created_at = std::chrono::system_clock::now();
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(body.data());
  if (Status stored =
          context.store.create(initial.id, {bytes, body.size()}, to_json(*options), status_document(initial));
      !stored)
    return send_error(res, api_error(stored.error()));
  auto submitted =
      context.queue.submit(initial.id, make_work(context, initial.id, *options), initial.created_at);
  if (!submitted) {
    context.store.remove(initial.id);
    res.set_header("Retry-After", kRetryAfterSeconds);
    return send_error(res, api_error(ApiErrc::queue_full, "the job queue is full; retry later"));
  }
  res.set_header("Location", "/v1/jobs/" + initial.id);
  send_json(res, kStatusAccepted, status_document(*submitted));
}

void get_job(const RouteContext& context, const httplib::Request& req, httplib::Response& res) {
  if (auto status = find_job(context, req, res)) send_json(res, kStatusOk, status_document(*status));
}

void get_result(const RouteContext& context, const httplib::Request& req, httplib::Response& res) {
  auto status = find_job(context, req, res);
  if (!status) return;
  if (auto error = not_succeeded(*status)) return send_error(res, *error);
  auto result = context.store.read_result(status->id);
  if (!result) return send_error(res, api_error(result.error()));
  res.status = kStatusOk;
  res.set_content(std::move(result->bytes),
                  result->name == "result.gltf" ? "model/gltf+json" : "model/gltf-binary");
}

void get_metrics(const RouteContext& context, const httplib::Request& req, httplib::Response& res) {
  auto status = find_job(context, req, res);
  if (!status) return;
  if (auto error = not_succeeded(*status)) return send_error(res, *error);
  auto metrics = context.store.read_metrics(status->id);
  if (!metrics) return send_error(res, api_error(metrics.error()));
  send_json(res, kStatusOk, *metrics);
}

void delete_job(const RouteContext& context, const httplib::Request& req, httplib::Response& res) {
  const std::string id = req.matches[1];
  if (auto bad = check_id(id)) return send_error(res, *bad);
  auto status = context.queue.cancel(id);
  if (!status) return send_error(res, api_error(ApiErrc::not_found, "no job with id " + id));
  send_json(res, kStatusOk, status_document(*status));
}

void get_openapi(const httplib::Request&, httplib::Response& res) {
  const std::string_view text = proto::document("openapi.json");
  if (text.empty())
    return send_error(res, api_error(Error{Errc::internal, "the OpenAPI document is not embedded", {}}));
  res.status = kStatusOk;
  res.set_content(std::string(text), kJson);
}

//! Wraps a handler so that nothing escapes it, even if the exception handler were bypassed.
httplib::Server::Handler guarded(std::function<void(const httplib::Request&, httplib::Response&)> handler) {
  return [handler = std::move(handler)](const httplib::Request& req, httplib::Response& res) {
    try {
      handler(req, res);
    } catch (const std::exception& e) {
      send_error(res, api_error(Error{Errc::internal, std::string("unexpected failure: ") + e.what(), {}}));
    } catch (...) {
      send_error(res, api_error(Error{Errc::internal, "unexpected failure", {}}));
    }
  };
}

}  // namespace

nlohmann::json status_document(const JobStatus& status) {
  const std::string self = "/v1/jobs/" + status.id;
  nlohmann::json out = {
      {"id", status.id},
      {"state", job_state_name(status.state)},
      {"stage", status.stage},
      {"progress", status.progress},
      {"created_at", rfc3339(status.created_at)},
      {"links", {{"self", self}, {"result", self + "/result"}, {"metrics", self + "/metrics"}}},
  };
  if (status.error) {
    nlohmann::json error = {{"code", errc_name(status.error->code)}, {"message", status.error->message}};
    if (!status.error->pointer.empty()) error["pointer"] = status.error->pointer;
    out["error"] = std::move(error);
  }
  if (status.started_at) out["started_at"] = rfc3339(*status.started_at);
  if (status.finished_at) out["finished_at"] = rfc3339(*status.finished_at);
  return out;
}

Status check_input(std::string_view body, std::string_view content_type) {
  if (body.empty())
    return fail(Errc::invalid_argument, "the request body is empty; send a GLB, glTF or Draco file");
  if (body.starts_with("glTF")) return check_glb_header(body);
  if (body.starts_with("DRACO") || starts_json_object(body)) return {};
  const std::string type = media_type(content_type);
  if (type == "model/gltf-binary" || type == "model/gltf+json" || type == "application/octet-stream")
    return fail(Errc::malformed_input,
                "the body is not a GLB, glTF JSON or Draco file (no known magic bytes)");
  return fail(Errc::unsupported,
              "unsupported body: expected model/gltf-binary, model/gltf+json or a Draco file"
              " (got Content-Type '" +
                  type + "')");
}

void install_routes(httplib::Server& http, const RouteContext& context) {
  const RouteContext* ctx = &context;
  const std::string job = std::string("/v1/jobs/") + kIdPattern;
  http.Post("/v1/jobs",
            [ctx](const httplib::Request& req, httplib::Response& res, const httplib::ContentReader& reader) {
              guarded([&](const auto&, auto&) { post_job(*ctx, req, res, reader); })(req, res);
            });
  http.Get(job, guarded([ctx](const auto& req, auto& res) { get_job(*ctx, req, res); }));
  http.Get(job + "/result", guarded([ctx](const auto& req, auto& res) { get_result(*ctx, req, res); }));
  http.Get(job + "/metrics", guarded([ctx](const auto& req, auto& res) { get_metrics(*ctx, req, res); }));
  http.Delete(job, guarded([ctx](const auto& req, auto& res) { delete_job(*ctx, req, res); }));
  http.Get("/healthz", guarded([](const auto&, auto& res) {
             send_json(res, kStatusOk, {{"status", "ok"}});
           }));
  http.Get("/v1/openapi.json", guarded(get_openapi));

  // Anything else: 405 on a known path with another method, 404 elsewhere (httplib alone answers 400 for a
  // method that has no handlers at all).
  const auto unrouted = [job](const httplib::Request& req, httplib::Response& res) {
    const std::vector<std::pair<std::regex, const char*>> known = {
        {std::regex("/v1/jobs"), "POST"},
        {std::regex(job), "GET, DELETE"},
        {std::regex(job + "/(result|metrics)"), "GET"},
        {std::regex("/healthz|/v1/openapi\\.json"), "GET"},
    };
    for (const auto& [pattern, allow] : known) {
      if (!std::regex_match(req.path, pattern)) continue;
      res.set_header("Allow", allow);
      return send_error(
          res, api_error(ApiErrc::method_not_allowed,
                         req.method + " is not allowed on " + req.path + " (allowed: " + allow + ")"));
    }
    send_error(res, api_error(ApiErrc::not_found, "no route " + req.method + " " + req.path));
  };
  http.Get(".*", unrouted);
  http.Post(".*", unrouted);
  http.Put(".*", unrouted);
  http.Patch(".*", unrouted);
  http.Delete(".*", unrouted);
  http.Options(".*", unrouted);

  http.set_error_handler(
      httplib::Server::HandlerWithResponse([](const httplib::Request&, httplib::Response& res) {
        if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;  // a handler's own error
        const int status = res.status;
        send_error(res, error_for_status(status));
        return httplib::Server::HandlerResponse::Handled;
      }));
  http.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr) {
    send_error(res, api_error(Error{Errc::internal, "unexpected failure while handling the request", {}}));
  });
}

}  // namespace unfold::server
