#pragma once
//! One running service: the job store, the queue with its worker pool, and the HTTP listener, wired
//! together and torn down in the right order. main.cpp and the in-process tests both use it.

#include <memory>

#include "config.h"
#include "job_queue.h"
#include "job_store.h"
#include "routes.h"

namespace httplib {
class Server;
}

namespace unfold::server {

class Server {
 public:
  //! Opens the data directory and starts the worker pool; nothing listens until bind() and run().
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
  //! Cancels queued and running jobs and joins the workers; the listener must be stopped.
  void shutdown();

  const JobStore& store() const { return store_; }

 private:
  Server(const ServerConfig& config, JobStore store, JobRunner runner);

  ServerConfig config_;
  JobStore store_;
  std::unique_ptr<JobQueue> queue_;
  std::unique_ptr<RouteContext> routes_;
  std::unique_ptr<httplib::Server> http_;
};

}  // namespace unfold::server
