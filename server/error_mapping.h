#pragma once
//! The only place HTTP status codes live: core error codes and the server's own conditions become a status
//! and the JSON error body of proto/schemas/error.schema.json.

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "common/result.h"

namespace unfold::server {

//! Conditions the server adds to the core's Errc; their names are error codes of the API too.
enum class ApiErrc {
  not_found,           //!< unknown job id or route
  not_ready,           //!< the job has not finished (or failed: the body then carries the job's own error)
  queue_full,          //!< the bounded queue has no room; retry later
  method_not_allowed,  //!< a known path with the wrong method
  bad_request,         //!< an HTTP-level problem (unreadable request) that is not about the payload
  unauthorized,        //!< API keys are on and the request has no valid `Authorization: Bearer KEY`
  too_many_uploads,    //!< --max-uploads bodies are being received already; retry later
  unavailable,         //!< not ready: loading the data directory or shutting down
  too_many_triangles,  //!< the model declares more triangles than --max-triangles (code too_large, 422)
};

//! An error as the API reports it: a status, a stable code, a one-line message, an optional JSON pointer.
struct ApiError {
  int status = 500;
  std::string code;
  std::string message;
  std::string pointer;
};

//! Successful statuses, so handlers name no numbers either.
inline constexpr int kStatusOk = 200;
inline constexpr int kStatusAccepted = 202;
//! The status httplib sets on its own when a body exceeds its payload limit.
inline constexpr int kStatusPayloadTooLarge = 413;

//! The status of a core error when it is the answer to a request (invalid_argument and malformed_input 400,
//! unsupported 415, unprocessable 422, too_large 413; cancelled, timeout and internal 500: they are
//! job-failure reasons, not request errors).
int http_status(Errc code);
int http_status(ApiErrc code);
std::string_view api_errc_name(ApiErrc code);

ApiError api_error(const Error& error);
ApiError api_error(ApiErrc code, std::string message);
//! The error of a finished-but-failed job, reported with the not_ready status (409) and the job's own code.
ApiError job_failed_error(const Error& job_error);
//! The error for a status the HTTP layer produced on its own (unknown route 404, payload over the limit 413,
//! unreadable request 400, anything else 500).
ApiError error_for_status(int status);

//! {"error":{"code","message","pointer"?}}
nlohmann::json error_body(const ApiError& error);

}  // namespace unfold::server
