#pragma once
//! One running service: the job store, the queue with its worker pool, the HTTP (or HTTPS) listener and the
//! TTL sweeper, wired together and torn down in the right order. main.cpp and the in-process tests both use
//! it. Creating one reloads the data directory: finished jobs are served again, queued and interrupted
//! (running) ones are queued again. With --redis the queue is shared (shared_queue.h): nothing is reloaded,
//! jobs come from Redis, and job folders of other replicas are served from the data directory.

#include <condition_variable>
#include <memory>
#include <mutex>
#include <thread>

#include "callback_sender.h"
#include "config.h"
#include "job_queue.h"
#include "job_store.h"
#include "routes.h"
#include "shared_queue.h"

namespace httplib {
class Server;
}

namespace unfold::server {

class Server {
 public:
  //! Opens the data directory, reloads its jobs and starts the worker pool; nothing listens until bind()
  //! and run(). Errors: a bad --redis URL or an unreachable Redis, an unreadable --api-keys-file, unusable
  //! TLS files.
  static Result<std::unique_ptr<Server>> create(const ServerConfig& config, JobRunner runner);
  ~Server();  //!< stop(), then shutdown()
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  //! Binds config.host:config.port (0: an ephemeral port) and returns the bound port.
  Result<int> bind();
  //! Serves until stop(); call after bind(). False when the listener failed.
  bool run();
  //! Stops the listener (run() returns); safe from any thread, but without effect until run() is accepting
  //! connections, so a caller racing startup should repeat it until run() has returned.
  void stop();
  //! Marks the service not ready (GET /readyz answers 503) ahead of stop().
  void begin_shutdown();
  //! The graceful end (JobQueue::drain with --shutdown-grace-s): running jobs may finish within the grace
  //! period; the rest stay queued on disk for the next start. The listener must be stopped.
  void shutdown();

  const JobStore& store() const { return store_; }
  bool tls() const { return tls_; }

 private:
  Server(const ServerConfig& config, JobStore store, JobRunner runner, std::unique_ptr<SharedQueue> shared);
  Status make_listener();
  void reload();
  Status start_shared();
  void sweep_expired();
  void sweeper_loop();

  ServerConfig config_;
  JobStore store_;
  bool tls_ = false;
  std::shared_ptr<JobEvents> events_ = std::make_shared<JobEvents>();
  //! before queue_: the queue's observer hands finished jobs to it, so it must outlive the workers
  std::unique_ptr<CallbackSender> callbacks_;
  std::unique_ptr<JobQueue> queue_;
  std::unique_ptr<SharedQueue> shared_;  //!< --redis only; its threads use queue_, so it goes first
  std::unique_ptr<RouteContext> routes_;
  std::unique_ptr<httplib::Server> http_;
  int listen_fd_ = -1;  //!< the listening socket, once created (its backlog is raised after bind)
  std::mutex sweeper_mutex_;
  std::condition_variable sweeper_wake_;
  bool sweeper_stop_ = false;
  std::thread sweeper_;
};

}  // namespace unfold::server
