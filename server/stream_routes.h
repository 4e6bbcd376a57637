#pragma once
//! The routes of issue 6, each in a file of its own: GET /v1/jobs/{id}/events (Server-Sent Events),
//! POST /v1/unwrap (synchronous small jobs) and GET /v1/jobs/{id}/preview.png (the UV layout as a picture).
//! install_routes() calls install_stream_routes() before its catch-all routes.

#include "routes.h"

namespace unfold::server {

void install_stream_routes(httplib::Server& http, const RouteContext& context);

void install_events_route(httplib::Server& http, const RouteContext& context);
void install_unwrap_route(httplib::Server& http, const RouteContext& context);
void install_preview_route(httplib::Server& http, const RouteContext& context);

//! One Server-Sent Event: "event: status\ndata: <compact JSON>\n\n".
std::string status_event(const nlohmann::json& status);

}  // namespace unfold::server
