#include "server.h"

#include <httplib.h>

namespace unfold::server {
namespace {

//! Idle keep-alive connections hold a listener thread; keep them short so that stop() is prompt.
constexpr time_t kKeepAliveSeconds = 2;

}  // namespace

Result<std::unique_ptr<Server>> Server::create(const ServerConfig& config, JobRunner runner) {
  if (!runner) return fail(Errc::invalid_argument, "the server needs a job runner");
  auto store = JobStore::open(config.data_dir);
  if (!store) return std::unexpected(store.error());
  return std::unique_ptr<Server>(new Server(config, std::move(*store), std::move(runner)));
}

Server::Server(const ServerConfig& config, JobStore store, JobRunner runner)
    : config_(config), store_(std::move(store)) {
  const JobStore* persisted = &store_;
  queue_ = std::make_unique<JobQueue>(JobQueue::Options{effective_workers(config_), config_.queue_size},
                                      [persisted](const JobStatus& status) {
                                        (void)persisted->write_status(status.id, status_document(status));
                                      });
  routes_ = std::make_unique<RouteContext>(
      RouteContext{*queue_, store_, std::move(runner), config_.max_body_bytes});
  http_ = std::make_unique<httplib::Server>();
  http_->set_payload_max_length(config_.max_body_bytes);
  http_->set_keep_alive_timeout(kKeepAliveSeconds);
  install_routes(*http_, *routes_);
}

Server::~Server() {
  stop();
  shutdown();
}

Result<int> Server::bind() {
  int port = config_.port;
  if (port == 0) {
    port = http_->bind_to_any_port(config_.host);
    if (port < 0) return fail(Errc::internal, "cannot bind " + config_.host + " to any port");
  } else if (!http_->bind_to_port(config_.host, port)) {
    return fail(Errc::internal, "cannot bind " + config_.host + ":" + std::to_string(port));
  }
  return port;
}

bool Server::run() { return http_->listen_after_bind(); }

void Server::stop() { http_->stop(); }

void Server::shutdown() { queue_->shutdown(); }

}  // namespace unfold::server
