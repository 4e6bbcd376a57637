#include "server.h"

#include <httplib.h>
#include <sys/socket.h>

#include <algorithm>

namespace unfold::server {
namespace {

//! Idle keep-alive connections hold a listener thread; keep them short so that stop() is prompt.
constexpr time_t kKeepAliveSeconds = 2;
//! Pending connections the kernel queues for accept(): httplib listens with a backlog of 5, which drops
//! connections (clients see resets after a SYN retry) when dozens of clients connect at once.
constexpr int kListenBacklog = 1024;

//! Listener threads: event streams and synchronous unwraps each hold one for as long as they last.
constexpr std::size_t kListenerThreads = 32;
//! Heap each job thread faults in at start: about what a small mesh's job uses on a worker (a 9k-triangle
//! torus faulted 15 MB in on its first job, and made the first request on each worker 30 ms slower).
constexpr std::size_t kWarmHeapBytes = std::size_t{16} << 20;

//! Hands a finished job's status to its callback URL, when its request named one (request.json).
void send_callback(const JobStore& store, CallbackSender& callbacks, const JobStatus& status,
                   const nlohmann::json& document) {
  auto request = store.read_request(status.id);
  if (!request || !request->is_object()) return;
  const std::string url = request->value("callback_url", "");
  if (!url.empty()) callbacks.send(url, status.id, document.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
}

bool expired(const JobStatus& status, long long ttl_s, JobStatus::Time now) {
  if (ttl_s <= 0 || !is_finished(status.state)) return false;
  const JobStatus::Time finished = status.finished_at.value_or(status.created_at);
  return now - finished > std::chrono::seconds(ttl_s);
}

Status load_api_keys(ServerConfig& config) {
  if (config.api_keys_file.empty()) return {};
  auto keys = read_api_keys(config.api_keys_file);
  if (!keys) return std::unexpected(keys.error());
  config.api_keys.insert(config.api_keys.end(), keys->begin(), keys->end());
  return {};
}

}  // namespace

Result<std::unique_ptr<Server>> Server::create(const ServerConfig& config, JobRunner runner) {
  if (!runner) return fail(Errc::invalid_argument, "the server needs a job runner");
  ServerConfig resolved = config;
  UNFOLD_RETURN_IF_ERROR(load_api_keys(resolved));
  auto store = JobStore::open(resolved.data_dir);
  if (!store) return std::unexpected(store.error());
  std::unique_ptr<SharedQueue> shared;
  if (!resolved.redis_url.empty()) {
    SharedQueue::Options options;
    options.workers = effective_workers(resolved);
    options.capacity = resolved.queue_size;
    if (resolved.result_ttl_s > 0)
      options.index_ttl = std::chrono::seconds(resolved.result_ttl_s + resolved.job_timeout_s);
    auto connected = SharedQueue::connect(resolved.redis_url, options);
    if (!connected) return std::unexpected(connected.error());
    shared = std::move(*connected);
  }
  std::unique_ptr<Server> server(
      new Server(resolved, std::move(*store), std::move(runner), std::move(shared)));
  UNFOLD_RETURN_IF_ERROR(server->make_listener());
  if (server->shared_)
    UNFOLD_RETURN_IF_ERROR(server->start_shared());
  else
    server->reload();
  return server;
}

Server::Server(const ServerConfig& config, JobStore store, JobRunner runner,
               std::unique_ptr<SharedQueue> shared)
    : config_(config), store_(std::move(store)) {
  const JobStore* persisted = &store_;
  SharedQueue* shared_queue = shared.get();
  JobQueue::Options options{
      effective_workers(config_), config_.queue_size, std::chrono::seconds(config_.job_timeout_s),
      config_.threads_per_job,    lone_job_threads(), kWarmHeapBytes};
  CallbackOptions callback_options;
  callback_options.secret = config_.callback_secret;
  callbacks_ = std::make_unique<CallbackSender>(callback_options);
  CallbackSender* callbacks = callbacks_.get();
  std::shared_ptr<JobEvents> events = events_;
  queue_ = std::make_unique<JobQueue>(options, [persisted, shared_queue, callbacks, events](const JobStatus& status) {
    const nlohmann::json document = status_document(status);
    if (shared_queue)
      shared_queue->on_status(status);  // writes status.json, then updates Redis
    else
      (void)persisted->write_status(status.id, document);
    events->publish(status);
    if (is_finished(status.state)) send_callback(*persisted, *callbacks, status, document);
  });
  shared_ = std::move(shared);
  routes_ = std::make_unique<RouteContext>(
      RouteContext{*queue_, store_, std::move(runner), config_.max_body_bytes});
  routes_->max_triangles = config_.max_triangles;
  routes_->max_uploads = config_.max_uploads;
  routes_->api_keys = config_.api_keys;
  routes_->cors_origin = config_.cors_origin;
  routes_->log_requests = config_.log_requests;
  routes_->shared = shared_.get();
  routes_->events = events_;
  routes_->sync_max_triangles = config_.sync_max_triangles;
  routes_->heartbeat = std::chrono::seconds(config_.events_heartbeat_s);
}

Status Server::make_listener() {
  if (!config_.tls_cert.empty()) {
    auto https = std::make_unique<httplib::SSLServer>(config_.tls_cert.c_str(), config_.tls_key.c_str());
    if (!https->is_valid())
      return fail(Errc::invalid_argument, "--tls-cert/--tls-key: cannot load " + config_.tls_cert.string() +
                                              " and " + config_.tls_key.string());
    http_ = std::move(https);
    tls_ = true;
  } else {
    http_ = std::make_unique<httplib::Server>();
  }
  http_->set_socket_options([this](socket_t sock) {
    httplib::default_socket_options(sock);
    listen_fd_ = sock;
  });
  http_->set_payload_max_length(config_.max_body_bytes);
  http_->set_keep_alive_timeout(kKeepAliveSeconds);
  http_->new_task_queue = [] { return new httplib::ThreadPool(kListenerThreads); };
  install_routes(*http_, *routes_);
  return {};
}

//! Every job folder back into the queue: finished ones as they were (unless past the TTL: deleted), queued
//! and running ones queued again in creation order. A folder without a readable status.json was never
//! acknowledged (status.json is written last, before the 202) and is deleted.
void Server::reload() {
  const auto now = std::chrono::system_clock::now();
  std::vector<std::pair<JobStatus, JobOptions>> pending;
  for (const std::string& id : store_.job_ids()) {
    auto document = store_.read_status(id);
    auto status =
        document ? status_from_document(*document) : Result<JobStatus>(std::unexpected(document.error()));
    if (!status || status->id != id || expired(*status, config_.result_ttl_s, now)) {
      store_.remove(id);
      continue;
    }
    if (auto request = store_.read_request(id); request && request->is_object())
      routes_->state->idempotency.insert(id, request->value("content_hash", ""),
                                         request->value("idempotency_key", ""));
    if (is_finished(status->state)) {
      queue_->restore(*status);
      continue;
    }
    auto stored_options = store_.read_options(id);
    auto options = stored_options ? parse_job_options(*stored_options)
                                  : Result<JobOptions>(std::unexpected(stored_options.error()));
    if (!options) {
      status->state = JobState::failed;
      status->error =
          Error{Errc::internal, "the stored options could not be reloaded: " + options.error().message, {}};
      status->finished_at = now;
      (void)store_.write_status(id, status_document(*status));
      queue_->restore(*status);
      continue;
    }
    pending.emplace_back(*status, *options);
  }
  std::stable_sort(pending.begin(), pending.end(),
                   [](const auto& a, const auto& b) { return a.first.created_at < b.first.created_at; });
  for (auto& [status, options] : pending) {
    JobStatus queued;
    queued.id = status.id;
    queued.created_at = status.created_at;
    (void)store_.write_status(status.id, status_document(queued));
    queue_->requeue(status.id, make_job_work(*routes_, status.id, options), status.created_at);
  }
  routes_->state->ready = true;
  if (config_.result_ttl_s > 0) sweeper_ = std::thread([this] { sweeper_loop(); });
}

//! With --redis the data directory is everyone's: at startup no folder is reloaded or deleted (another
//! replica may be writing it); the shared queue hands out the jobs.
Status Server::start_shared() {
  const RouteContext* routes = routes_.get();
  UNFOLD_RETURN_IF_ERROR(
      shared_->start(*queue_, store_, [routes](const std::string& id, const JobOptions& options) {
        return make_job_work(*routes, id, options);
      }));
  routes_->state->ready = true;
  if (config_.result_ttl_s > 0) sweeper_ = std::thread([this] { sweeper_loop(); });
  return {};
}

void Server::sweep_expired() {
  const auto now = std::chrono::system_clock::now();
  for (const JobStatus& status : shared_ ? shared_->list() : queue_->list()) {
    if (!expired(status, config_.result_ttl_s, now)) continue;
    if (!queue_->forget(status.id) && !shared_) continue;  // shared: every replica sweeps every folder
    routes_->state->idempotency.erase(status.id);
    store_.remove(status.id);
  }
}

void Server::sweeper_loop() {
  const auto period = std::clamp(std::chrono::seconds(config_.result_ttl_s / 4), std::chrono::seconds(1),
                                 std::chrono::seconds(60));
  std::unique_lock lock(sweeper_mutex_);
  while (!sweeper_wake_.wait_for(lock, period, [this] { return sweeper_stop_; })) {
    lock.unlock();
    sweep_expired();
    lock.lock();
  }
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
  if (listen_fd_ >= 0) ::listen(listen_fd_, kListenBacklog);  // listen() again only resizes the queue
  return port;
}

bool Server::run() { return http_ && http_->listen_after_bind(); }

void Server::stop() {
  begin_shutdown();
  events_->close();  // event streams and synchronous unwraps end, freeing their listener threads
  if (http_) http_->stop();
}

void Server::begin_shutdown() { routes_->state->ready = false; }

void Server::shutdown() {
  begin_shutdown();
  {
    std::lock_guard lock(sweeper_mutex_);
    sweeper_stop_ = true;
  }
  sweeper_wake_.notify_all();
  if (sweeper_.joinable()) sweeper_.join();
  if (shared_) shared_->stop();  // take no more jobs from Redis
  queue_->drain(std::chrono::seconds(config_.shutdown_grace_s));
  if (shared_) shared_->release();  // what is left goes back to the shared queue
  callbacks_->stop(std::chrono::seconds(2));  // callbacks of the last jobs still go out
}

}  // namespace unfold::server
