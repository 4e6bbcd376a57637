#include "error_mapping.h"

namespace unfold::server {

int http_status(Errc code) {
  switch (code) {
    case Errc::invalid_argument:
      return 400;
    case Errc::malformed_input:
      return 400;
    case Errc::unsupported:
      return 415;
    case Errc::unprocessable:
      return 422;
    case Errc::too_large:
      return 413;
    case Errc::cancelled:
      return 500;
    case Errc::timeout:
      return 500;
    case Errc::internal:
      return 500;
  }
  return 500;
}

int http_status(ApiErrc code) {
  switch (code) {
    case ApiErrc::not_found:
      return 404;
    case ApiErrc::not_ready:
      return 409;
    case ApiErrc::queue_full:
      return 503;
    case ApiErrc::method_not_allowed:
      return 405;
    case ApiErrc::bad_request:
      return 400;
    case ApiErrc::unauthorized:
      return 401;
    case ApiErrc::too_many_uploads:
      return 503;
    case ApiErrc::unavailable:
      return 503;
    case ApiErrc::too_many_triangles:
      return 422;
  }
  return 500;
}

std::string_view api_errc_name(ApiErrc code) {
  switch (code) {
    case ApiErrc::not_found:
      return "not_found";
    case ApiErrc::not_ready:
      return "not_ready";
    case ApiErrc::queue_full:
      return "queue_full";
    case ApiErrc::method_not_allowed:
      return "method_not_allowed";
    case ApiErrc::bad_request:
      return "bad_request";
    case ApiErrc::unauthorized:
      return "unauthorized";
    case ApiErrc::too_many_uploads:
      return "too_many_uploads";
    case ApiErrc::unavailable:
      return "unavailable";
    case ApiErrc::too_many_triangles:
      return "too_large";
  }
  return "internal";
}

ApiError api_error(const Error& error) {
  return {http_status(error.code), std::string(errc_name(error.code)), error.message, error.pointer};
}

ApiError api_error(ApiErrc code, std::string message) {
  return {http_status(code), std::string(api_errc_name(code)), std::move(message), {}};
}

ApiError job_failed_error(const Error& job_error) {
  ApiError out = api_error(job_error);
  out.status = http_status(ApiErrc::not_ready);
  return out;
}

ApiError error_for_status(int status) {
  switch (status) {
    case 400:
      return api_error(ApiErrc::bad_request, "the request could not be read");
    case 404:
      return api_error(ApiErrc::not_found, "no such route");
    case 405:
      return api_error(ApiErrc::method_not_allowed, "method not allowed on this route");
    case 413:
      return api_error(Error{Errc::too_large, "the request body exceeds the server's limit", {}});
    default:
      break;
  }
  if (status >= 400 && status < 500) {
    ApiError out = api_error(ApiErrc::bad_request, "the request was refused by the HTTP layer");
    out.status = status;
    return out;
  }
  ApiError out = api_error(Error{Errc::internal, "internal server error", {}});
  if (status >= 500 && status < 600) out.status = status;
  return out;
}

nlohmann::json error_body(const ApiError& error) {
  nlohmann::json inner = {{"code", error.code}, {"message", error.message}};
  if (!error.pointer.empty()) inner["pointer"] = error.pointer;
  return {{"error", inner}};
}

}  // namespace unfold::server
