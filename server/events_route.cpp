// GET /v1/jobs/{id}/events: the job's status as Server-Sent Events until it has finished.
#include <chrono>
#include <memory>
#include <string>

#include "http_reply.h"
#include "stream_routes.h"

namespace unfold::server {
namespace {

//! What one stream has sent so far; the chunked provider is called again and again on one thread.
struct StreamState {
  std::string id;
  nlohmann::json last;  //!< the status document sent last (null before the first)
  std::chrono::steady_clock::time_point last_write;
};

bool write(httplib::DataSink& sink, const std::string& text, StreamState& state) {
  state.last_write = std::chrono::steady_clock::now();
  return sink.write(text.data(), text.size());
}

//! One step of the stream: the status when it changed, the end once finished, else a wait for the next
//! change (bounded by the progress interval while running and by the heartbeat), and a heartbeat comment
//! after a silence. False when the client went away.
bool stream_step(const RouteContext& context, StreamState& state, httplib::DataSink& sink) {
  const std::uint64_t sequence = context.events->sequence();
  const auto status = lookup_job(context, state.id);
  if (!status) {  // forgotten (the TTL sweep): nothing more will happen
    sink.done();
    return true;
  }
  nlohmann::json document = status_document(*status);
  if (document != state.last) {
    if (!write(sink, status_event(document), state)) return false;
    state.last = std::move(document);
  }
  if (is_finished(status->state) || context.events->closed()) {
    sink.done();
    return true;
  }
  const auto now = std::chrono::steady_clock::now();
  auto wait =
      std::chrono::duration_cast<std::chrono::milliseconds>(state.last_write + context.heartbeat - now);
  // Another replica's changes (--redis) publish nothing here: sample them like a running job's progress.
  if (status->state == JobState::running || context.shared) wait = std::min(wait, context.progress_interval);
  if (wait.count() > 0) context.events->wait(sequence, wait);
  if (std::chrono::steady_clock::now() >= state.last_write + context.heartbeat)
    return write(sink, ": heartbeat\n\n", state);
  return true;
}

void get_events(const RouteContext& context, const httplib::Request& req, httplib::Response& res) {
  const auto status = job_of_path(context, req, res);
  if (!status) return;
  auto state = std::make_shared<StreamState>();
  state->id = status->id;
  state->last_write = std::chrono::steady_clock::now();
  const RouteContext* ctx = &context;
  res.status = kStatusOk;
  res.set_header("Cache-Control", "no-cache");
  res.set_header("X-Accel-Buffering", "no");  // proxies must not buffer the stream
  res.set_chunked_content_provider("text/event-stream", [ctx, state](std::size_t, httplib::DataSink& sink) {
    try {
      return stream_step(*ctx, *state, sink);
    } catch (...) {
      return false;  // ends the connection; the client reconnects
    }
  });
}

}  // namespace

std::string status_event(const nlohmann::json& status) {
  return "event: status\ndata: " + status.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) +
         "\n\n";
}

void install_events_route(httplib::Server& http, const RouteContext& context) {
  const RouteContext* ctx = &context;
  http.Get("/v1/jobs/([^/]+)/events", [ctx](const httplib::Request& req, httplib::Response& res) {
    try {
      get_events(*ctx, req, res);
    } catch (...) {
      send_error(res, api_error(Error{Errc::internal, "unexpected failure", {}}));
    }
  });
}

void install_stream_routes(httplib::Server& http, const RouteContext& context) {
  install_events_route(http, context);
  install_unwrap_route(http, context);
  install_preview_route(http, context);
}

}  // namespace unfold::server
