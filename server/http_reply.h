#pragma once
//! Small answers shared by every route file: JSON bodies, error bodies, and the job a path names. Include
//! after the core headers (it pulls in httplib.h).

#include <nlohmann/json.hpp>
#include <optional>

#include "error_mapping.h"
#include "routes.h"
// clang-format off
#include <httplib.h>
// clang-format on

namespace unfold::server {

//! Sets `status` and the JSON body (invalid UTF-8 replaced, never thrown).
void send_json(httplib::Response& res, int status, const nlohmann::json& body);
//! The JSON of proto/schemas/error.schema.json with the error's status.
void send_error(httplib::Response& res, const ApiError& error);
//! The job's status from this replica's queue, or with --redis from the shared store (any replica's job).
std::optional<JobStatus> lookup_job(const RouteContext& context, const std::string& id);
//! The job named by the path's first match; answers 404 itself and returns nullopt when there is none.
std::optional<JobStatus> job_of_path(const RouteContext& context, const httplib::Request& req,
                                     httplib::Response& res);
//! The error to answer for a job that has not succeeded (409, with the job's own code once it failed), or
//! nullopt when it has.
std::optional<ApiError> unless_succeeded(const JobStatus& status);

}  // namespace unfold::server
