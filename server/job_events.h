#pragma once
//! Fans job status changes out to the clients that watch them (GET /v1/jobs/{id}/events, POST /v1/unwrap).
//! The queue's observer publishes every state change; watchers wait on a condition variable for the next
//! one (or a timeout, to send a heartbeat or sample progress), so nobody spins. One instance per Server.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>

#include "job_queue.h"

namespace unfold::server {

class JobEvents {
 public:
  //! Records a change (called from the queue's observer) and wakes every watcher.
  void publish(const JobStatus& status);

  //! Wakes every watcher for good: waits return at once from now on (the server is stopping).
  void close();
  bool closed() const;

  //! The number of changes published so far; a watcher remembers it and waits for it to move.
  std::uint64_t sequence() const;

  //! Blocks until a change after `seen` is published, the broadcaster closes, or `timeout` passes; returns
  //! the current sequence (equal to `seen` on a timeout).
  std::uint64_t wait(std::uint64_t seen, std::chrono::milliseconds timeout) const;

 private:
  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  std::uint64_t sequence_ = 0;
  bool closed_ = false;
};

}  // namespace unfold::server
