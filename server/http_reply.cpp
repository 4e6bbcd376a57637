#include "http_reply.h"

#include <string>

#include "shared_queue.h"

namespace unfold::server {

void send_json(httplib::Response& res, int status, const nlohmann::json& body) {
  res.status = status;
  // Replace invalid UTF-8 (a client can echo any bytes into an error message) instead of throwing.
  res.set_content(body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace), "application/json");
}

void send_error(httplib::Response& res, const ApiError& error) {
  send_json(res, error.status, error_body(error));
}

std::optional<JobStatus> lookup_job(const RouteContext& context, const std::string& id) {
  return context.shared ? context.shared->status(id) : context.queue.status(id);
}

std::optional<JobStatus> job_of_path(const RouteContext& context, const httplib::Request& req,
                                     httplib::Response& res) {
  const std::string id = req.matches[1];
  if (!is_valid_job_id(id)) {
    send_error(res, api_error(ApiErrc::not_found, "no job with that id (ids are 32 lowercase hex digits)"));
    return std::nullopt;
  }
  auto status = lookup_job(context, id);
  if (!status) send_error(res, api_error(ApiErrc::not_found, "no job with id " + id));
  return status;
}

std::optional<ApiError> unless_succeeded(const JobStatus& status) {
  if (status.state == JobState::succeeded) return std::nullopt;
  if (is_finished(status.state) && status.error) return job_failed_error(*status.error);
  return api_error(ApiErrc::not_ready, "the job is " + std::string(job_state_name(status.state)));
}

}  // namespace unfold::server
