// The executors: every index runs exactly once, the pool really runs tasks at once, and a nested or
// concurrent parallel_for runs serially instead of deadlocking.
#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "common/run_context.h"
#include "pool/thread_pool.h"

namespace unfold {
namespace {

// Runs parallel_for(n) on `executor` and returns how often each index ran.
std::vector<int> run_counts(Executor& executor, std::size_t n) {
  std::vector<std::atomic<int>> counts(n);
  executor.parallel_for(n, [&](std::size_t i) { counts[i].fetch_add(1); });
  std::vector<int> result;
  for (auto& c : counts) result.push_back(c.load());
  return result;
}

TEST(SerialExecutor, RunsEveryIndexOnceInOrderOnTheCaller) {
  SerialExecutor serial;
  std::vector<std::size_t> order;
  const auto caller = std::this_thread::get_id();
  bool same_thread = true;
  serial.parallel_for(5, [&](std::size_t i) {
    order.push_back(i);
    same_thread = same_thread && std::this_thread::get_id() == caller;
  });
  EXPECT_EQ(order, (std::vector<std::size_t>{0, 1, 2, 3, 4}));
  EXPECT_TRUE(same_thread);
  EXPECT_EQ(serial.concurrency(), 1u);
}

TEST(RunContextExecutor, DefaultsToSerialAndKeepsTheOneItIsGiven) {
  RunContext run;
  EXPECT_EQ(run.executor().concurrency(), 1u);
  ThreadPool pool(3);
  run.set_executor(&pool);
  EXPECT_EQ(&run.executor(), &pool);
  EXPECT_EQ(&run.without_progress().executor(), &pool);  // the quiet copy shares it, and the cancel flag
  RunContext quiet = run.without_progress();
  run.cancel();
  EXPECT_FALSE(quiet.check());
}

TEST(ThreadPool, RunsEveryIndexExactlyOnce) {
  for (std::size_t threads : {1u, 2u, 4u}) {
    ThreadPool pool(threads);
    EXPECT_EQ(pool.concurrency(), threads);
    for (std::size_t n : {0u, 1u, 2u, 7u, 1000u}) {
      const std::vector<int> counts = run_counts(pool, n);
      EXPECT_EQ(counts, std::vector<int>(n, 1)) << threads << " threads, n = " << n;
    }
  }
}

TEST(ThreadPool, RepeatedBatchesNeverLoseOrRepeatATask) {
  ThreadPool pool(4);
  for (int round = 0; round < 300; ++round) {
    std::atomic<std::size_t> sum{0};
    pool.parallel_for(64, [&](std::size_t i) { sum.fetch_add(i + 1); });
    ASSERT_EQ(sum.load(), 64u * 65u / 2u) << "round " << round;
  }
}

TEST(ThreadPool, TwoThreadsRunTwoTasksAtOnce) {
  // Each of two tasks waits (up to 10 s) for the other to start: only a pool that runs them concurrently
  // lets both see each other; a serial one would time out in the first.
  ThreadPool pool(2);
  std::atomic<int> started{0};
  std::atomic<int> met{0};
  std::set<std::thread::id> threads;
  std::mutex mutex;
  pool.parallel_for(2, [&](std::size_t) {
    {
      std::lock_guard lock(mutex);
      threads.insert(std::this_thread::get_id());
    }
    started.fetch_add(1);
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (started.load() < 2 && std::chrono::steady_clock::now() < until) std::this_thread::yield();
    if (started.load() == 2) met.fetch_add(1);
  });
  EXPECT_EQ(met.load(), 2);
  EXPECT_EQ(threads.size(), 2u);
}

TEST(ThreadPool, NestedParallelForRunsSeriallyInsteadOfDeadlocking) {
  ThreadPool pool(2);
  std::vector<std::atomic<int>> counts(16 * 8);
  pool.parallel_for(16, [&](std::size_t i) {
    pool.parallel_for(8, [&](std::size_t j) { counts[8 * i + j].fetch_add(1); });
  });
  for (auto& c : counts) EXPECT_EQ(c.load(), 1);
}

TEST(ThreadPool, ALoneTasksParallelForHasTheHelpers) {
  // As TwoThreadsRunTwoTasksAtOnce, inside a parallel_for of one task: a pool that held its helpers for the
  // outer call would run the inner tasks serially, and the first would time out.
  ThreadPool pool(2);
  std::atomic<int> started{0};
  std::atomic<int> met{0};
  pool.parallel_for(1, [&](std::size_t) {
    pool.parallel_for(2, [&](std::size_t) {
      started.fetch_add(1);
      const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
      while (started.load() < 2 && std::chrono::steady_clock::now() < until) std::this_thread::yield();
      if (started.load() == 2) met.fetch_add(1);
    });
  });
  EXPECT_EQ(met.load(), 2);
}

TEST(ThreadPool, ConcurrentCallersShareOnePool) {
  ThreadPool pool(2);
  std::vector<std::atomic<int>> a(500), b(500);
  std::thread other([&] { pool.parallel_for(a.size(), [&](std::size_t i) { a[i].fetch_add(1); }); });
  pool.parallel_for(b.size(), [&](std::size_t i) { b[i].fetch_add(1); });
  other.join();
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].load(), 1);
    EXPECT_EQ(b[i].load(), 1);
  }
}

}  // namespace
}  // namespace unfold
