#include "routes.h"

#include <httplib.h>

#include <algorithm>
#include <cctype>
#include <charconv>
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

#include "callback_sender.h"
#include "content_hash.h"
#include "error_mapping.h"
#include "http_reply.h"
#include "stream_routes.h"
#include "proto/documents.h"
#include "shared_queue.h"
#include "triangle_count.h"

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

//! The inverse of rfc3339() (UTC, optional fraction); nullopt for anything else.
std::optional<JobStatus::Time> parse_rfc3339(const std::string& text) {
  std::tm tm{};
  int millis = 0;
  char fraction[16] = {0};
  const int fields = std::sscanf(text.c_str(), "%4d-%2d-%2dT%2d:%2d:%2d.%9[0-9]Z", &tm.tm_year, &tm.tm_mon,
                                 &tm.tm_mday, &tm.tm_hour, &tm.tm_min, &tm.tm_sec, fraction);
  if (fields < 6) return std::nullopt;
  if (fields == 7) {
    std::string digits = std::string(fraction).substr(0, 3);
    while (digits.size() < 3) digits += '0';
    millis = std::stoi(digits);
  }
  tm.tm_year -= 1900;
  tm.tm_mon -= 1;
  const std::time_t seconds = timegm(&tm);
  return JobStatus::Time(std::chrono::seconds(seconds)) + std::chrono::milliseconds(millis);
}

std::optional<Errc> errc_from_name(std::string_view name) {
  for (const Errc code :
       {Errc::invalid_argument, Errc::malformed_input, Errc::unsupported, Errc::unprocessable,
        Errc::too_large, Errc::cancelled, Errc::timeout, Errc::internal})
    if (errc_name(code) == name) return code;
  return std::nullopt;
}

//! A refusal that /metrics counts by its code.
void reject(const RouteContext& context, httplib::Response& res, const ApiError& error) {
  context.state->metrics.reject(error.code);
  send_error(res, error);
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

//! Any job's status: the shared queue's view with --redis (any replica's job), else the local queue's.
std::optional<JobStatus> job_status(const RouteContext& context, const std::string& id) {
  return lookup_job(context, id);
}

std::optional<JobStatus> find_job(const RouteContext& context, const httplib::Request& req,
                                  httplib::Response& res) {
  const std::string id = req.matches[1];
  if (auto bad = check_id(id)) {
    send_error(res, *bad);
    return std::nullopt;
  }
  auto status = job_status(context, id);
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

//! A raw Draco body declares no counts we can read without decoding it: the worker decodes it once more
//! here, before the pipeline's own import, and refuses it over the limit (glTF bodies were checked at POST).
Status check_decoded_triangles(std::span<const std::uint8_t> input, std::uint64_t max_triangles) {
  const std::string_view head(reinterpret_cast<const char*>(input.data()),
                              std::min<std::size_t>(input.size(), 5));
  if (head != "DRACO") return {};
  auto scene = read_scene(input, ReadOptions{});
  if (!scene) return {};  // the pipeline reports the decoding error itself
  std::uint64_t triangles = 0;
  for (const ScenePrimitive& primitive : scene->primitives) triangles += primitive.mesh_data.triangles.size();
  if (triangles <= max_triangles) return {};
  return fail(Errc::too_large, "the model has " + std::to_string(triangles) +
                                   " triangles; this server accepts at most " +
                                   std::to_string(max_triangles));
}

bool authorized(const RouteContext& context, const httplib::Request& req);

ApiError unauthorized_error() {
  return api_error(ApiErrc::unauthorized, "a valid 'Authorization: Bearer KEY' header is required");
}

void discard_body(const httplib::ContentReader& reader) {
  reader([](const char*, std::size_t) { return true; });
}

//! Counts a body being received for as long as it lives; `admitted` is false past --max-uploads.
class UploadSlot {
 public:
  explicit UploadSlot(const RouteContext& context) : state_(*context.state) {
    admitted_ = state_.uploads_in_flight.fetch_add(1) < context.max_uploads;
  }
  ~UploadSlot() { state_.uploads_in_flight.fetch_sub(1); }
  UploadSlot(const UploadSlot&) = delete;
  UploadSlot& operator=(const UploadSlot&) = delete;
  bool admitted() const { return admitted_; }

 private:
  ServiceState& state_;
  bool admitted_ = false;
};

//! Answers with an existing job (200 once finished, 202 before) for a repeated request.
void send_existing(httplib::Response& res, const JobStatus& status) {
  res.set_header("Location", "/v1/jobs/" + status.id);
  res.set_header("Idempotent-Replayed", "true");
  send_json(res, is_finished(status.state) ? kStatusOk : kStatusAccepted, status_document(status));
}

//! The job an earlier identical request created, while it is still worth returning: the Idempotency-Key's
//! job in any state; the content hash's job unless it failed or was cancelled (that one is recomputed).
std::optional<JobStatus> existing_job(const RouteContext& context, const std::string& key,
                                      const std::string& hash) {
  const SharedQueue* shared = context.shared;
  if (!key.empty())
    if (auto id = shared ? shared->find_key(key) : context.state->idempotency.find_key(key))
      if (auto status = job_status(context, *id)) return status;
  if (hash.empty()) return std::nullopt;
  auto id = shared ? shared->find_hash(hash) : context.state->idempotency.find_hash(hash);
  if (!id) return std::nullopt;
  auto status = job_status(context, *id);
  if (!status || status->state == JobState::failed || status->state == JobState::cancelled)
    return std::nullopt;
  return status;
}

std::optional<ApiError> check_triangles(const RouteContext& context, std::string_view body) {
  const auto triangles = declared_triangles(body);
  if (!triangles || *triangles <= context.max_triangles) return std::nullopt;
  return api_error(ApiErrc::too_many_triangles, "the model declares " + std::to_string(*triangles) +
                                                    " triangles; this server accepts at most " +
                                                    std::to_string(context.max_triangles));
}

//! The callback_url query parameter, taken out of the options (it is a server concern, not a core option)
//! and validated; empty when absent.
Result<std::string> take_callback_url(std::map<std::string, std::string>& pairs) {
  const auto it = pairs.find("callback_url");
  if (it == pairs.end()) return std::string();
  std::string url = it->second;
  pairs.erase(it);
  UNFOLD_RETURN_IF_ERROR(check_callback_url(url));
  return url;
}

//! A refusal of a job request: counted and answered; no job.
std::nullopt_t reject_job(const RouteContext& context, httplib::Response& res, const ApiError& error) {
  reject(context, res, error);
  return std::nullopt;
}

//! --redis: the stored job goes onto the shared queue (or, when another replica was first with the same
//! request, is dropped in favour of that one). Answers refusals itself (and returns nullopt).
std::optional<AdmittedJob> admit_shared(const RouteContext& context, httplib::Response& res,
                                        const JobStatus& initial, const std::string& hash, const std::string& key) {
  auto admission = context.shared->submit(initial.id, hash, key);
  if (!admission || admission->kind != SharedQueue::Admission::Kind::queued) context.store.remove(initial.id);
  if (!admission) {
    res.set_header("Retry-After", kRetryAfterSeconds);
    return reject_job(context, res, api_error(ApiErrc::unavailable, admission.error().message));
  }
  if (admission->kind == SharedQueue::Admission::Kind::full) {
    res.set_header("Retry-After", kRetryAfterSeconds);
    return reject_job(context, res, api_error(ApiErrc::queue_full, "the job queue is full; retry later"));
  }
  if (admission->kind == SharedQueue::Admission::Kind::replayed) {
    if (auto existing = job_status(context, admission->existing_id)) return AdmittedJob{*existing, true};
    send_error(res, api_error(ApiErrc::not_found, "the job of an identical request vanished; retry"));
    return std::nullopt;
  }
  return AdmittedJob{initial, false};
}

}  // namespace

std::optional<AdmittedJob> admit_job(const RouteContext& context, const httplib::Request& req,
                                     httplib::Response& res, const httplib::ContentReader& reader,
                                     const BodyCheck& extra_check) {
  // Refusals before the body is read still drain it (bounded by the payload limit): closing a socket with
  // unread data resets the connection, and the client would never see the answer.
  if (!context.api_keys.empty() && !authorized(context, req)) {
    discard_body(reader);
    res.set_header("WWW-Authenticate", "Bearer");
    return reject_job(context, res, unauthorized_error());
  }
  UploadSlot slot(context);
  if (!slot.admitted()) {
    discard_body(reader);
    res.set_header("Retry-After", kRetryAfterSeconds);
    return reject_job(context, res,
                  api_error(ApiErrc::too_many_uploads, "too many uploads in progress; retry later"));
  }
  std::string body;
  if (auto error = read_body(context, reader, res, body)) return reject_job(context, res, *error);
  context.state->metrics.add_bytes_in(body.size());
  if (Status input = check_input(body, req.get_header_value("Content-Type")); !input)
    return reject_job(context, res, api_error(input.error()));
  auto pairs = query_options(req);
  if (!pairs) return reject_job(context, res, api_error(pairs.error()));
  auto callback_url = take_callback_url(*pairs);
  if (!callback_url) return reject_job(context, res, api_error(callback_url.error()));
  auto options = parse_job_options(*pairs);
  if (!options) return reject_job(context, res, api_error(options.error()));
  if (auto error = check_triangles(context, body)) return reject_job(context, res, *error);
  if (extra_check)
    if (auto error = extra_check(body)) return reject_job(context, res, *error);

  const auto* bytes = reinterpret_cast<const std::uint8_t*>(body.data());
  const nlohmann::json canonical = to_json(*options);
  // A callback URL is part of what identifies the request: the same model and options with another URL (or
  // none) is a job of its own, whose end must reach its own URL.
  const std::string identity =
      callback_url->empty() ? canonical.dump() : canonical.dump() + "\ncallback_url=" + *callback_url;
  const std::string hash = content_hash({bytes, body.size()}, identity);
  const std::string key = req.get_header_value("Idempotency-Key");
  std::lock_guard admission(context.state->admission);
  if (auto existing = existing_job(context, key, hash)) return AdmittedJob{*existing, true};

  JobStatus initial;
  initial.id = new_job_id();
  initial.created_at = std::chrono::system_clock::now();
  nlohmann::json request = {{"content_hash", hash}, {"idempotency_key", key}};
  if (!callback_url->empty()) request["callback_url"] = *callback_url;
  if (Status stored = context.store.create(initial.id, {bytes, body.size()}, canonical,
                                           status_document(initial), request);
      !stored)
    return send_error(res, api_error(stored.error())), std::nullopt;
  if (context.shared) return admit_shared(context, res, initial, hash, key);
  auto submitted =
      context.queue.submit(initial.id, make_job_work(context, initial.id, *options), initial.created_at);
  if (!submitted) {
    context.store.remove(initial.id);
    res.set_header("Retry-After", kRetryAfterSeconds);
    return reject_job(context, res, api_error(ApiErrc::queue_full, "the job queue is full; retry later"));
  }
  context.state->idempotency.insert(initial.id, hash, key);
  return AdmittedJob{*submitted, false};
}

namespace {

void post_job(const RouteContext& context, const httplib::Request& req, httplib::Response& res,
              const httplib::ContentReader& reader) {
  auto admitted = admit_job(context, req, res, reader, {});
  if (!admitted) return;
  if (admitted->replayed) return send_existing(res, admitted->status);
  res.set_header("Location", "/v1/jobs/" + admitted->status.id);
  send_json(res, kStatusAccepted, status_document(admitted->status));
}

//! GET /v1/jobs?state=&limit=&offset=: jobs by creation time, a page at a time.
void list_jobs(const RouteContext& context, const httplib::Request& req, httplib::Response& res) {
  auto pairs = query_options(req);
  if (!pairs) return send_error(res, api_error(pairs.error()));
  std::size_t limit = 100;
  std::size_t offset = 0;
  std::string state;
  for (const auto& [name, value] : *pairs) {
    if (name == "state") {
      state = value;
      bool known = false;
      for (const JobState s :
           {JobState::queued, JobState::running, JobState::succeeded, JobState::failed, JobState::cancelled})
        known = known || job_state_name(s) == state;
      if (!known)
        return send_error(
            res, api_error(Error{Errc::invalid_argument,
                                 "state must be queued, running, succeeded, failed or cancelled", "/state"}));
    } else if (name == "limit" || name == "offset") {
      std::size_t parsed = 0;
      const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), parsed);
      const bool ok = ec == std::errc() && end == value.data() + value.size() && !value.empty() &&
                      (name == "offset" || (parsed >= 1 && parsed <= 1000));
      if (!ok)
        return send_error(res, api_error(Error{Errc::invalid_argument,
                                               name == "limit" ? "limit must be an integer in [1, 1000]"
                                                               : "offset must be a non-negative integer",
                                               "/" + name}));
      (name == "limit" ? limit : offset) = parsed;
    } else {
      return send_error(res, api_error(Error{Errc::invalid_argument, "unknown query parameter '" + name + "'",
                                             "/" + name}));
    }
  }
  std::vector<JobStatus> jobs = context.shared ? context.shared->list() : context.queue.list();
  if (!state.empty())
    std::erase_if(jobs, [&](const JobStatus& job) { return job_state_name(job.state) != state; });
  nlohmann::json page = nlohmann::json::array();
  for (std::size_t i = offset; i < jobs.size() && page.size() < limit; ++i)
    page.push_back(status_document(jobs[i]));
  nlohmann::json out = {{"jobs", page}, {"total", jobs.size()}, {"offset", offset}, {"limit", limit}};
  if (offset + page.size() < jobs.size()) out["next_offset"] = offset + page.size();
  send_json(res, kStatusOk, out);
}

void get_readyz(const RouteContext& context, httplib::Response& res) {
  std::string reason;
  if (!context.state->ready)
    reason = "the server is starting or shutting down";
  else if (context.queue.queued_count() >= context.queue.capacity())
    reason = "the job queue is full";
  else if (context.shared && !context.shared->healthy())
    reason = "the shared Redis queue is unreachable";
  if (reason.empty()) return send_json(res, kStatusOk, {{"status", "ready"}});
  res.set_header("Retry-After", kRetryAfterSeconds);
  send_error(res, api_error(ApiErrc::unavailable, reason));
}

void get_prometheus(const RouteContext& context, httplib::Response& res) {
  res.status = kStatusOk;
  res.set_content(
      context.state->metrics.prometheus(context.queue.list(), context.queue.queued_count(),
                                        context.queue.capacity(), context.state->uploads_in_flight.load()),
      "text/plain; version=0.0.4; charset=utf-8");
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
  context.state->metrics.add_bytes_out(result->bytes.size());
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
  context.state->metrics.add_bytes_out(res.body.size());
}

void delete_job(const RouteContext& context, const httplib::Request& req, httplib::Response& res) {
  const std::string id = req.matches[1];
  if (auto bad = check_id(id)) return send_error(res, *bad);
  std::optional<JobStatus> status;
  if (context.shared) {
    auto cancelled = context.shared->cancel(id);
    if (!cancelled) {
      res.set_header("Retry-After", kRetryAfterSeconds);
      return send_error(res, api_error(ApiErrc::unavailable, cancelled.error().message));
    }
    status = *cancelled;
  } else {
    status = context.queue.cancel(id);
  }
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

//! When the current request started, per listener thread: httplib runs a request's pre-routing handler, its
//! route and its logger on one thread, one request at a time, and offers no per-request slot of its own.
thread_local std::chrono::steady_clock::time_point request_started;

//! The client's X-Request-Id when it is short and printable, else a fresh random one.
std::string request_id(const httplib::Request& req) {
  const std::string given = req.get_header_value("X-Request-Id");
  bool usable = !given.empty() && given.size() <= 128;
  for (const char c : given) usable = usable && c > ' ' && c < 127 && c != '"' && c != '\\';
  return usable ? given : new_job_id();
}

bool authorized(const RouteContext& context, const httplib::Request& req) {
  const std::string header = req.get_header_value("Authorization");
  constexpr std::string_view kBearer = "Bearer ";
  if (!header.starts_with(kBearer)) return false;
  const std::string_view presented = std::string_view(header).substr(kBearer.size());
  bool match = false;
  for (const std::string& key : context.api_keys) match = constant_time_equal(presented, key) || match;
  return match;
}

//! Request id, CORS and API keys, before any route (and before a body is read).
httplib::Server::HandlerResponse pre_route(const RouteContext& context, const httplib::Request& req,
                                           httplib::Response& res) {
  request_started = std::chrono::steady_clock::now();
  res.set_header("X-Request-Id", request_id(req));
  if (!context.cors_origin.empty()) {
    res.set_header("Access-Control-Allow-Origin", context.cors_origin);
    res.set_header("Vary", "Origin");
    res.set_header("Access-Control-Expose-Headers", "Link, Location, Retry-After, X-Request-Id");
    if (req.method == "OPTIONS") {
      res.set_header("Access-Control-Allow-Methods", "GET, POST, DELETE, OPTIONS");
      res.set_header("Access-Control-Allow-Headers",
                     "Authorization, Content-Type, Idempotency-Key, X-Request-Id");
      res.set_header("Access-Control-Max-Age", "600");
      res.status = 204;
      return httplib::Server::HandlerResponse::Handled;
    }
  }
  // POST /v1/jobs and /v1/unwrap check the key themselves, once it can drain the body it refuses.
  const bool checked_later = req.method == "POST" && (req.path == "/v1/jobs" || req.path == "/v1/unwrap");
  const bool open_path = req.path == "/healthz";  // liveness probes carry no key
  if (context.api_keys.empty() || open_path || checked_later || authorized(context, req))
    return httplib::Server::HandlerResponse::Unhandled;
  res.set_header("WWW-Authenticate", "Bearer");
  reject(context, res, unauthorized_error());
  return httplib::Server::HandlerResponse::Handled;
}

//! One JSON object a line on stderr, written with a single call so that lines never interleave.
void log_request(const httplib::Request& req, const httplib::Response& res) {
  const auto elapsed = std::chrono::steady_clock::now() - request_started;
  const nlohmann::json line = {
      {"time", rfc3339(std::chrono::system_clock::now())},
      {"level", res.status >= 500 ? "error" : (res.status >= 400 ? "warn" : "info")},
      {"request_id", res.get_header_value("X-Request-Id")},
      {"method", req.method},
      {"path", req.path},
      {"status", res.status},
      {"duration_ms", std::chrono::duration<double, std::milli>(elapsed).count()},
      {"remote_addr", req.remote_addr},
  };
  const std::string text = line.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  std::fwrite(text.data(), 1, text.size(), stderr);
}

}  // namespace

Result<JobStatus> status_from_document(const nlohmann::json& document) {
  if (!document.is_object()) return fail(Errc::internal, "status.json is not an object");
  JobStatus status;
  status.id = document.value("id", "");
  if (!is_valid_job_id(status.id)) return fail(Errc::internal, "status.json has no valid id");
  const std::string state = document.value("state", "");
  bool known = false;
  for (const JobState s :
       {JobState::queued, JobState::running, JobState::succeeded, JobState::failed, JobState::cancelled})
    if (job_state_name(s) == state) {
      status.state = s;
      known = true;
    }
  if (!known) return fail(Errc::internal, "status.json has an unknown state '" + state + "'");
  status.stage = document.value("stage", "");
  status.progress = document.value("progress", 0.0);
  const auto created = parse_rfc3339(document.value("created_at", ""));
  if (!created) return fail(Errc::internal, "status.json has no valid created_at");
  status.created_at = *created;
  if (document.contains("started_at")) status.started_at = parse_rfc3339(document.value("started_at", ""));
  if (document.contains("finished_at")) status.finished_at = parse_rfc3339(document.value("finished_at", ""));
  if (const auto it = document.find("error"); it != document.end() && it->is_object()) {
    const auto code = errc_from_name(it->value("code", ""));
    status.error = Error{code.value_or(Errc::internal), it->value("message", ""), it->value("pointer", "")};
  }
  return status;
}

JobQueue::Work make_job_work(const RouteContext& context, const std::string& id, const JobOptions& options) {
  const JobStore& store = context.store;
  JobRunner runner = context.runner;
  std::shared_ptr<ServiceState> state = context.state;
  const std::uint64_t max_triangles = context.max_triangles;
  const char* result_name =
      options.output.container == OutputContainer::gltf_embedded ? "result.gltf" : "result.glb";
  return [&store, runner, state, max_triangles, id, options, result_name](RunContext& run) -> Status {
    auto input = store.read_input(id);
    if (!input) return std::unexpected(input.error());
    UNFOLD_RETURN_IF_ERROR(check_decoded_triangles(*input, max_triangles));
    UNFOLD_RETURN_IF_ERROR(run.check());
    JobRequest request{*input, options, {}};
    auto result = runner(request, run);
    if (!result) return std::unexpected(result.error());
    UNFOLD_RETURN_IF_ERROR(store.write_result(id, result_name, result->output, result->metrics));
    if (result->metrics.is_object() && result->metrics.contains("timings"))
      state->metrics.observe_timings(result->metrics["timings"]);
    return {};
  };
}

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
  http.set_pre_routing_handler([ctx](const httplib::Request& req, httplib::Response& res) {
    try {
      return pre_route(*ctx, req, res);
    } catch (...) {
      send_error(res, api_error(Error{Errc::internal, "unexpected failure", {}}));
      return httplib::Server::HandlerResponse::Handled;
    }
  });
  if (context.log_requests) http.set_logger(log_request);
  http.Get("/v1/jobs", guarded([ctx](const auto& req, auto& res) { list_jobs(*ctx, req, res); }));
  http.Get("/readyz", guarded([ctx](const auto&, auto& res) { get_readyz(*ctx, res); }));
  http.Get("/metrics", guarded([ctx](const auto&, auto& res) { get_prometheus(*ctx, res); }));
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
  install_stream_routes(http, context);

  // Anything else: 405 on a known path with another method, 404 elsewhere (httplib alone answers 400 for a
  // method that has no handlers at all).
  const auto unrouted = [job](const httplib::Request& req, httplib::Response& res) {
    const std::vector<std::pair<std::regex, const char*>> known = {
        {std::regex("/v1/jobs"), "GET, POST"},
        {std::regex(job), "GET, DELETE"},
        {std::regex(job + "/(result|metrics|events|preview\\.png)"), "GET"},
        {std::regex("/v1/unwrap"), "POST"},
        {std::regex("/healthz|/readyz|/metrics|/v1/openapi\\.json"), "GET"},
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
