#pragma once
//! How core runs independent tasks at once without starting threads of its own: the caller (the server's
//! worker, the CLI) lends it an Executor backed by threads it owns and sized once; the default runs the tasks
//! one after the other on the calling thread. Results must never depend on which executor ran them.

#include <cstddef>
#include <functional>

namespace unfold {

class Executor {
 public:
  virtual ~Executor() = default;
  //! Runs task(i) exactly once for every i in [0, n), possibly concurrently and in any order, and returns
  //! when all have finished. Tasks must not throw and should write only to their own slot of the results.
  virtual void parallel_for(std::size_t n, const std::function<void(std::size_t)>& task) = 0;
  //! Tasks that may run at the same time (1 for the serial executor).
  virtual std::size_t concurrency() const = 0;
};

//! Runs the tasks in index order on the calling thread: the default, and the reference for every other.
class SerialExecutor final : public Executor {
 public:
  void parallel_for(std::size_t n, const std::function<void(std::size_t)>& task) override {
    for (std::size_t i = 0; i < n; ++i) task(i);
  }
  std::size_t concurrency() const override { return 1; }
};

}  // namespace unfold
