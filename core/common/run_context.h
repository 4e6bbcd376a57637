#pragma once
//! Cancellation, deadline and progress for one run, passed to every stage and polled inside loops.

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string_view>

#include "common/executor.h"
#include "common/result.h"

namespace unfold {

class RunContext {
 public:
  using Clock = std::chrono::steady_clock;
  //! Called with the current stage name and its progress in [0, 1]; must be cheap and thread-safe.
  using ProgressFn = std::function<void(std::string_view stage, double fraction)>;

  RunContext() : cancel_(std::make_shared<std::atomic<bool>>(false)) {}
  RunContext(std::shared_ptr<std::atomic<bool>> cancel, ProgressFn progress,
             std::optional<Clock::time_point> deadline = std::nullopt)
      : cancel_(cancel ? std::move(cancel) : std::make_shared<std::atomic<bool>>(false)),
        progress_(std::move(progress)),
        deadline_(deadline) {}

  void cancel() { cancel_->store(true, std::memory_order_relaxed); }
  bool cancelled() const { return cancel_->load(std::memory_order_relaxed); }
  bool expired() const { return deadline_ && Clock::now() >= *deadline_; }

  //! An error when the run should stop (cancelled or past its deadline); poll between units of work.
  Status check() const {
    if (cancelled()) return fail(Errc::cancelled, "the job was cancelled");
    if (expired()) return fail(Errc::timeout, "the job exceeded its time budget");
    return {};
  }

  void progress(std::string_view stage, double fraction) const {
    if (progress_) progress_(stage, fraction);
  }

  //! The executor stages may run independent tasks on (never owned: the caller keeps it alive for the run);
  //! without one, tasks run serially on the calling thread.
  void set_executor(Executor* executor) { executor_ = executor; }
  Executor& executor() const {
    static SerialExecutor serial;  // stateless: sharing it between runs shares nothing
    return executor_ ? *executor_ : serial;
  }

  //! The same cancel flag, deadline and executor without the progress callback: for tasks that run
  //! concurrently, whose sub-stage reports would interleave; the caller reports their progress instead.
  RunContext without_progress() const {
    RunContext quiet = *this;
    quiet.progress_ = nullptr;
    return quiet;
  }

 private:
  std::shared_ptr<std::atomic<bool>> cancel_;
  ProgressFn progress_;
  std::optional<Clock::time_point> deadline_;
  Executor* executor_ = nullptr;
};

}  // namespace unfold
