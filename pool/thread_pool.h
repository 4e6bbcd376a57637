#pragma once
//! The threads behind an Executor. Core never makes one: the server gives each of its workers one (sized once
//! at startup, see --threads-per-job) and the CLI's local mode makes one per run (--threads).

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "common/executor.h"

namespace unfold {

//! A fixed set of helper threads that join the calling thread on each parallel_for; tasks are handed out one
//! index at a time, so long and short tasks balance. A parallel_for issued while another runs on the same pool
//! (from a task, or from a second thread) runs serially on its caller instead of waiting, so nesting cannot
//! deadlock and never oversubscribes. A parallel_for of one task runs it on the caller without taking the
//! helpers, so that the task's own parallel_for can have them.
class ThreadPool final : public Executor {
 public:
  //! `threads` tasks at once, the caller's thread included: starts threads - 1 helpers (none for 0 or 1),
  //! each of which first runs `on_start` (when given).
  explicit ThreadPool(std::size_t threads, std::function<void()> on_start = {});
  ~ThreadPool() override;  //!< joins the helpers; no parallel_for may be running
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  void parallel_for(std::size_t n, const std::function<void(std::size_t)>& task) override;
  std::size_t concurrency() const override { return helpers_.size() + 1; }

 private:
  struct Batch {
    const std::function<void(std::size_t)>* task = nullptr;
    std::size_t n = 0;
    std::atomic<std::size_t> next{0};  //!< the next index to hand out
  };

  static void run_tasks(Batch& batch);
  void helper_loop();

  std::mutex call_mutex_;  //!< held by the one parallel_for that uses the helpers
  std::mutex mutex_;       //!< guards the fields below
  std::condition_variable wake_;      //!< a batch was published, or the pool stops
  std::condition_variable finished_;  //!< a helper left the batch
  Batch* batch_ = nullptr;            //!< the batch helpers may join; null once its caller is done with it
  //! Counts batches, so that a helper joins each one at most once. Written under mutex_; read without it
  //! too by a helper spinning for the next batch.
  std::atomic<std::uint64_t> generation_{0};
  std::atomic<std::size_t> users_{
      0};  //!< helpers working on batch_ (written under mutex_, read by the caller)
  bool stopping_ = false;
  std::vector<std::thread> helpers_;
};

//! The thread count to use when none is given: the hardware concurrency, at least 1.
std::size_t default_thread_count();

}  // namespace unfold
