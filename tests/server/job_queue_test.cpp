// The bounded queue and its worker pool, without HTTP.
#include "server/job_queue.h"

#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <vector>

#include "harness.h"

namespace unfold::server {
namespace {

using test::eventually;

//! Work that waits for `release` (or a cancel) and then succeeds.
JobQueue::Work gated(std::atomic<bool>& release, std::atomic<int>& runs) {
  return [&release, &runs](RunContext& run) -> Status {
    ++runs;
    while (!release.load()) {
      UNFOLD_RETURN_IF_ERROR(run.check());
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return {};
  };
}

bool in_state(const JobQueue& queue, const std::string& id, JobState state) {
  return eventually([&] { return queue.status(id) && queue.status(id)->state == state; });
}

TEST(JobQueue, RunsJobsAndReportsEachTransitionInOrder) {
  std::mutex mutex;
  std::vector<JobState> seen;
  JobQueue queue({2, 4}, [&](const JobStatus& status) {
    std::lock_guard lock(mutex);
    seen.push_back(status.state);
  });
  auto submitted = queue.submit("a", [](RunContext& run) -> Status {
    run.progress("pack", 1.0);
    return {};
  });
  ASSERT_TRUE(submitted);
  EXPECT_EQ(submitted->state, JobState::queued);
  ASSERT_TRUE(in_state(queue, "a", JobState::succeeded));
  const auto status = *queue.status("a");
  EXPECT_EQ(status.progress, 1.0);
  EXPECT_EQ(status.stage, "pack");
  ASSERT_TRUE(status.started_at && status.finished_at);
  EXPECT_LE(status.created_at, *status.started_at);
  EXPECT_LE(*status.started_at, *status.finished_at);
  EXPECT_FALSE(status.error);
  ASSERT_TRUE(eventually([&] {
    std::lock_guard lock(mutex);
    return seen.size() == 2;
  }));
  EXPECT_EQ(seen, (std::vector<JobState>{JobState::running, JobState::succeeded}));
  EXPECT_FALSE(queue.submit("a", [](RunContext&) -> Status { return {}; }));  // ids are unique
}

TEST(JobQueue, SharedThreadsGoToAJobOnlyWhileItRunsAlone) {
  JobQueue queue({2, 4, std::chrono::milliseconds(0), 0, 3}, nullptr);
  std::atomic<bool> started_alone{false}, second_recorded{false}, alone_recorded{false};
  std::mutex mutex;
  std::vector<std::size_t> seen;  // the executors' concurrency, in the order the steps below take
  auto record = [&](RunContext& run) {
    std::lock_guard lock(mutex);
    seen.push_back(run.executor().concurrency());
  };
  auto wait_for = [](const std::atomic<bool>& flag) {
    while (!flag.load()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  };
  queue.submit("alone", [&](RunContext& run) -> Status {
    record(run);  // 1: alone
    started_alone = true;
    wait_for(second_recorded);
    record(run);  // 3: the second job still runs
    alone_recorded = true;
    return {};
  });
  ASSERT_TRUE(eventually([&] { return started_alone.load(); }));
  queue.submit("second", [&](RunContext& run) -> Status {
    record(run);  // 2
    second_recorded = true;
    wait_for(alone_recorded);
    return {};
  });
  ASSERT_TRUE(in_state(queue, "alone", JobState::succeeded));
  ASSERT_TRUE(in_state(queue, "second", JobState::succeeded));
  std::lock_guard lock(mutex);
  EXPECT_EQ(seen, (std::vector<std::size_t>{3, 1, 1}));  // all three threads alone, its worker only with two
}

TEST(JobQueue, ErrorsFailTheJobAndExceptionsAreCaught) {
  JobQueue queue({1, 4}, nullptr);
  queue.submit("bad", [](RunContext&) -> Status { return fail(Errc::unprocessable, "no triangles"); });
  queue.submit("throws", [](RunContext&) -> Status { throw std::runtime_error("x"); });
  ASSERT_TRUE(in_state(queue, "bad", JobState::failed));
  EXPECT_EQ(queue.status("bad")->error->code, Errc::unprocessable);
  ASSERT_TRUE(in_state(queue, "throws", JobState::failed));
  EXPECT_EQ(queue.status("throws")->error->code, Errc::internal);
}

TEST(JobQueue, CapacityCountsOnlyWaitingJobs) {
  std::atomic<bool> release{false};
  std::atomic<int> runs{0};
  JobQueue queue({1, 2}, nullptr);
  ASSERT_TRUE(queue.submit("r", gated(release, runs)));
  ASSERT_TRUE(in_state(queue, "r", JobState::running));
  EXPECT_TRUE(queue.submit("q1", gated(release, runs)));
  EXPECT_TRUE(queue.submit("q2", gated(release, runs)));
  EXPECT_FALSE(queue.submit("q3", gated(release, runs)));
  EXPECT_FALSE(queue.status("q3"));  // a refused job is not kept
  EXPECT_EQ(queue.queued_count(), 2u);
  release = true;
  ASSERT_TRUE(in_state(queue, "q2", JobState::succeeded));
  EXPECT_EQ(runs.load(), 3);
}

TEST(JobQueue, CancelStopsQueuedAtOnceAndRunningAtItsNextCheck) {
  std::atomic<bool> release{false};
  std::atomic<int> runs{0};
  JobQueue queue({1, 4}, nullptr);
  queue.submit("r", gated(release, runs));
  ASSERT_TRUE(in_state(queue, "r", JobState::running));
  queue.submit("q", gated(release, runs));
  const auto queued = queue.cancel("q");
  ASSERT_TRUE(queued);
  EXPECT_EQ(queued->state, JobState::cancelled);
  EXPECT_EQ(queued->error->code, Errc::cancelled);
  queue.cancel("r");
  ASSERT_TRUE(in_state(queue, "r", JobState::cancelled));
  EXPECT_EQ(runs.load(), 1);
  EXPECT_FALSE(queue.cancel("unknown"));
  EXPECT_EQ(queue.cancel("r")->state, JobState::cancelled);  // idempotent
}

TEST(JobQueue, ShutdownCancelsEverythingAndRefusesNewJobs) {
  std::atomic<bool> release{false};
  std::atomic<int> runs{0};
  std::atomic<int> cancelled{0};
  JobQueue queue({1, 4}, [&](const JobStatus& status) { cancelled += status.state == JobState::cancelled; });
  queue.submit("r", gated(release, runs));
  ASSERT_TRUE(in_state(queue, "r", JobState::running));
  queue.submit("q", gated(release, runs));
  queue.shutdown();  // returns only once the running job stopped
  EXPECT_EQ(queue.status("r")->state, JobState::cancelled);
  EXPECT_EQ(queue.status("q")->state, JobState::cancelled);
  EXPECT_EQ(cancelled.load(), 2);
  EXPECT_FALSE(queue.submit("late", gated(release, runs)));
}

TEST(JobQueue, DrainLetsRunningJobsFinishWithinTheGraceAndKeepsQueuedOnesQueued) {
  std::atomic<bool> release{false};
  std::atomic<int> runs{0};
  std::vector<JobStatus> reports;
  std::mutex mutex;
  JobQueue queue({1, 4}, [&](const JobStatus& status) {
    std::lock_guard lock(mutex);
    reports.push_back(status);
  });
  queue.submit("r", gated(release, runs));
  ASSERT_TRUE(in_state(queue, "r", JobState::running));
  queue.submit("q", gated(release, runs));
  std::thread releaser([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    release = true;
  });
  queue.drain(std::chrono::seconds(30));  // the running job is released well within the grace
  releaser.join();
  EXPECT_EQ(queue.status("r")->state, JobState::succeeded);
  EXPECT_EQ(queue.status("q")->state, JobState::queued);  // never run, never reported as cancelled
  EXPECT_EQ(runs.load(), 1);
  for (const JobStatus& status : reports) EXPECT_NE(status.id, "q");
  EXPECT_FALSE(queue.submit("late", gated(release, runs)));
}

TEST(JobQueue, DrainInterruptsJobsPastTheGraceAndReportsThemQueued) {
  std::atomic<bool> release{false};
  std::atomic<int> runs{0};
  std::vector<JobStatus> reports;
  std::mutex mutex;
  JobQueue queue({1, 4}, [&](const JobStatus& status) {
    std::lock_guard lock(mutex);
    reports.push_back(status);
  });
  queue.submit("r", gated(release, runs));
  ASSERT_TRUE(in_state(queue, "r", JobState::running));
  queue.drain(std::chrono::milliseconds(0));
  EXPECT_EQ(queue.status("r")->state, JobState::queued);
  ASSERT_FALSE(reports.empty());
  EXPECT_EQ(reports.back().state, JobState::queued);
  EXPECT_FALSE(reports.back().started_at);
}

TEST(JobQueue, TimeoutFailsARunningJobWithTimeout) {
  std::atomic<bool> release{false};
  std::atomic<int> runs{0};
  JobQueue::Options options{1, 4, std::chrono::milliseconds(50)};
  JobQueue queue(options, nullptr);
  queue.submit("slow", gated(release, runs));
  ASSERT_TRUE(in_state(queue, "slow", JobState::failed));
  EXPECT_EQ(queue.status("slow")->error->code, Errc::timeout);
}

TEST(JobQueue, RequeueIgnoresCapacityRestoreKeepsFinishedJobsAndForgetDropsThem) {
  std::atomic<bool> release{false};
  std::atomic<int> runs{0};
  JobQueue queue({1, 1}, nullptr);
  queue.submit("r", gated(release, runs));
  ASSERT_TRUE(in_state(queue, "r", JobState::running));
  EXPECT_TRUE(queue.submit("q1", gated(release, runs)));
  EXPECT_FALSE(queue.submit("q2", gated(release, runs)));  // full
  EXPECT_TRUE(queue.requeue("q2", gated(release, runs), std::chrono::system_clock::now()));
  EXPECT_FALSE(queue.requeue("q2", gated(release, runs), std::chrono::system_clock::now()));  // known
  JobStatus done;
  done.id = "done";
  done.state = JobState::succeeded;
  done.created_at = std::chrono::system_clock::now() - std::chrono::hours(1);
  EXPECT_TRUE(queue.restore(done));
  JobStatus running = done;
  running.id = "not-finished";
  running.state = JobState::running;
  EXPECT_FALSE(queue.restore(running));
  const auto listed = queue.list();
  ASSERT_EQ(listed.size(), 4u);
  EXPECT_EQ(listed.front().id, "done");  // the oldest first
  EXPECT_FALSE(queue.forget("q1"));      // not finished
  EXPECT_TRUE(queue.forget("done"));
  EXPECT_FALSE(queue.status("done"));
  release = true;
  EXPECT_TRUE(in_state(queue, "q2", JobState::succeeded));
  EXPECT_EQ(runs.load(), 3);
}

}  // namespace
}  // namespace unfold::server
