# unfold::server — the HTTP service as a library (routes, queue, store, error mapping) plus the thin
# unfold-server executable.
find_package(OpenSSL REQUIRED)
pkg_check_modules(HIREDIS REQUIRED IMPORTED_TARGET hiredis)
add_library(unfold_server_lib STATIC config.cpp content_hash.cpp error_mapping.cpp job_queue.cpp job_store.cpp
            redis_client.cpp routes.cpp server.cpp service_state.cpp shared_queue.cpp triangle_count.cpp
            callback_sender.cpp events_route.cpp http_reply.cpp job_events.cpp preview_route.cpp unwrap_route.cpp)
add_library(unfold::server ALIAS unfold_server_lib)
target_include_directories(unfold_server_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(unfold_server_lib
  PUBLIC unfold::core unfold::pool unfold::proto nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE PkgConfig::HTTPLIB PkgConfig::HIREDIS OpenSSL::Crypto unfold_warnings)

add_executable(unfold-server main.cpp)
target_link_libraries(unfold-server PRIVATE unfold::server unfold_warnings)
