#include "pool/thread_pool.h"

#include <algorithm>
#include <chrono>

namespace unfold {
namespace {

//! How long a helper that finished a batch, or a caller waiting for its helpers, spins before it sleeps. The
//! packer issues a parallel_for per chart (its turns) a few tens of microseconds apart, and a thread woken
//! from a condition variable took longer than that to run again on a VM: spinning through the gap saves
//! the wake-ups (packing the 9k-triangle torus: 1.55x on two threads before, against 2x ideal).
constexpr auto kSpin = std::chrono::microseconds(100);

//! Spins until `done()` or kSpin has passed; whether done() held.
template <class Done>
bool spin_until(Done done) {
  const auto until = std::chrono::steady_clock::now() + kSpin;
  for (int i = 0;; ++i) {
    if (done()) return true;
    if (i % 64 == 63 && std::chrono::steady_clock::now() >= until) return false;
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
  }
}

}  // namespace

ThreadPool::ThreadPool(std::size_t threads, std::function<void()> on_start) {
  const std::size_t helpers = threads > 1 ? threads - 1 : 0;
  helpers_.reserve(helpers);
  for (std::size_t i = 0; i < helpers; ++i)
    helpers_.emplace_back([this, on_start] {
      if (on_start) on_start();
      helper_loop();
    });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  for (std::thread& helper : helpers_) helper.join();
}

void ThreadPool::run_tasks(Batch& batch) {
  for (std::size_t i = batch.next.fetch_add(1); i < batch.n; i = batch.next.fetch_add(1)) (*batch.task)(i);
}

void ThreadPool::parallel_for(std::size_t n, const std::function<void(std::size_t)>& task) {
  if (n < 2 || helpers_.empty()) {  // without taking the helpers: a lone task may use them itself
    for (std::size_t i = 0; i < n; ++i) task(i);
    return;
  }
  std::unique_lock call(call_mutex_, std::try_to_lock);
  if (!call.owns_lock()) {
    for (std::size_t i = 0; i < n; ++i) task(i);
    return;
  }
  Batch batch;
  batch.task = &task;
  batch.n = n;
  {
    std::lock_guard lock(mutex_);
    batch_ = &batch;
    ++generation_;
  }
  wake_.notify_all();
  run_tasks(batch);
  // Every index is handed out; let no late helper join, and wait for the helpers still running one.
  {
    std::lock_guard lock(mutex_);
    batch_ = nullptr;
  }
  if (spin_until([this] { return users_.load() == 0; })) return;
  std::unique_lock lock(mutex_);
  finished_.wait(lock, [this] { return users_ == 0; });
}

void ThreadPool::helper_loop() {
  std::uint64_t seen = 0;
  for (;;) {
    Batch* batch = nullptr;
    spin_until([&] { return generation_.load() != seen; });  // the next batch is likely near
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stopping_ || (batch_ && generation_ != seen); });
      if (stopping_) return;
      seen = generation_;
      batch = batch_;
      ++users_;
    }
    run_tasks(*batch);
    {
      std::lock_guard lock(mutex_);
      --users_;
    }
    finished_.notify_all();
  }
}

std::size_t default_thread_count() { return std::max<std::size_t>(1, std::thread::hardware_concurrency()); }

}  // namespace unfold
