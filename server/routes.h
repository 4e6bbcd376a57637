#pragma once
//! The HTTP routes of proto/openapi.json. Handlers are thin: validate, store, enqueue, answer. They never
//! throw; every error is the JSON of proto/schemas/error.schema.json with a status from error_mapping.h.

#include <cstddef>
#include <cstdint>
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "common/result.h"
#include "common/run_context.h"
#include "error_mapping.h"
#include "job_events.h"
#include "job_queue.h"
#include "job_store.h"
#include "pipeline/pipeline.h"
#include "service_state.h"

namespace httplib {
class Server;
class ContentReader;
struct Request;
struct Response;
}

namespace unfold::server {

class SharedQueue;

//! Runs one job; the real one is unfold::run_job, tests pass fakes.
using JobRunner = std::function<Result<JobResult>(const JobRequest& request, RunContext& run)>;

//! What the routes need, passed in; the owner keeps all of it alive for as long as the HTTP server runs.
struct RouteContext {
  JobQueue& queue;
  const JobStore& store;
  JobRunner runner;
  std::size_t max_body_bytes = 256u << 20;  //!< larger bodies are refused with too_large
  std::uint64_t max_triangles = 5'000'000;  //!< larger models: 422 at POST (glTF) or a too_large job (Draco)
  int max_uploads = 16;                     //!< bodies received at once; more get 503 too_many_uploads
  std::vector<std::string> api_keys;        //!< non-empty: Bearer auth on all but /healthz and /readyz
  std::string cors_origin;                  //!< non-empty: CORS headers for this origin, OPTIONS 204
  bool log_requests = false;                //!< one JSON line per request on stderr
  std::shared_ptr<ServiceState> state = std::make_shared<ServiceState>();  //!< readiness, counters, index
  //! --redis: the queue and index shared with other replicas (jobs are looked up, admitted, listed and
  //! cancelled through it); null = the embedded queue alone
  SharedQueue* shared = nullptr;
  //! status changes, published by the queue's observer: what /events streams and /v1/unwrap waits for
  std::shared_ptr<JobEvents> events = std::make_shared<JobEvents>();
  std::chrono::milliseconds heartbeat{5000};  //!< /events: a comment line after this much silence
  //! /events samples a running job's stage and progress this often (the queue reports only state changes)
  std::chrono::milliseconds progress_interval{250};
  std::uint64_t sync_max_triangles = 200'000;  //!< POST /v1/unwrap refuses models that declare more
  int max_preview_size = 4096;                 //!< largest /preview.png side, in pixels
};

//! A job request that was admitted: a new job (queued) or, for a repeated request, the job it made before.
struct AdmittedJob {
  JobStatus status;
  bool replayed = false;  //!< an earlier identical request (content hash or Idempotency-Key) made it
};

//! An extra check of a request body before a job is made (POST /v1/unwrap's triangle limit).
using BodyCheck = std::function<std::optional<ApiError>(std::string_view body)>;

//! The admission of POST /v1/jobs, shared with POST /v1/unwrap: API key, upload slot, body, input sniffing,
//! options (plus the server's own `callback_url` query parameter), triangle limits, `extra_check`, then
//! idempotency, storage and the queue. Answers refusals itself (and returns nullopt).
std::optional<AdmittedJob> admit_job(const RouteContext& context, const httplib::Request& req,
                                     httplib::Response& res, const httplib::ContentReader& reader,
                                     const BodyCheck& extra_check);

//! The status document of proto/schemas/job_status.schema.json (also what status.json holds).
nlohmann::json status_document(const JobStatus& status);

//! The inverse of status_document (for status.json files reloaded at startup); internal error when the
//! document lacks the id, a known state or the creation time.
Result<JobStatus> status_from_document(const nlohmann::json& document);

//! The work of one stored job: reads its input, runs it (refusing a Draco model over max_triangles once
//! decoded, before any segmentation), writes the result and records the stage timings.
JobQueue::Work make_job_work(const RouteContext& context, const std::string& id, const JobOptions& options);

//! Which input a request body holds, from its magic bytes and, failing that, its Content-Type. Errors:
//! invalid_argument for an empty body, unsupported for anything that is not GLB, glTF JSON or Draco,
//! malformed_input for a GLB whose header contradicts the body.
Status check_input(std::string_view body, std::string_view content_type);

//! Registers every route, plus the JSON error and exception handlers, on `http`. `context` must outlive it.
//! It ends with catch-all routes (404 / 405), so routes added to `http` afterwards are never reached.
void install_routes(httplib::Server& http, const RouteContext& context);

}  // namespace unfold::server
