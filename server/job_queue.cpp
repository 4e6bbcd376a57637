#include "job_queue.h"

#include <algorithm>
#include <iterator>
#include <optional>

#include "common/heap_tuning.h"
#include "pipeline/pipeline.h"
#include "pool/thread_pool.h"

namespace unfold::server {
namespace {

//! Overall progress from a pipeline stage (unfold::kStages, in order) and its fraction; -1 for any other
//! name (sub-stages that core modules report on their own), which the status does not show.
double overall_progress(std::string_view stage, double fraction) {
  fraction = std::clamp(fraction, 0.0, 1.0);
  const auto it = std::find(std::begin(kStages), std::end(kStages), stage);
  if (it == std::end(kStages)) return -1.0;
  const double index = static_cast<double>(it - std::begin(kStages));
  return (index + fraction) / static_cast<double>(std::size(kStages));
}

Error cancelled_error() { return Error{Errc::cancelled, "the job was cancelled", {}}; }

//! The shared helpers, for a job while it is the only one running: an idle server's job gets every core,
//! and a busy one runs no more job threads than it has workers (each job then runs on its worker alone).
//! Decided per parallel_for, so a job that started alone stops borrowing once a second one starts.
class LoneJobExecutor final : public Executor {
 public:
  LoneJobExecutor(ThreadPool& shared, const std::atomic<std::size_t>& running)
      : shared_(shared), running_(running) {}
  void parallel_for(std::size_t n, const std::function<void(std::size_t)>& task) override {
    if (alone()) return shared_.parallel_for(n, task);
    for (std::size_t i = 0; i < n; ++i) task(i);
  }
  std::size_t concurrency() const override { return alone() ? shared_.concurrency() : 1; }

 private:
  bool alone() const { return running_.load(std::memory_order_relaxed) <= 1; }
  ThreadPool& shared_;
  const std::atomic<std::size_t>& running_;
};

}  // namespace

std::string_view job_state_name(JobState state) {
  switch (state) {
    case JobState::queued:
      return "queued";
    case JobState::running:
      return "running";
    case JobState::succeeded:
      return "succeeded";
    case JobState::failed:
      return "failed";
    case JobState::cancelled:
      return "cancelled";
  }
  return "failed";
}

bool is_finished(JobState state) {
  return state == JobState::succeeded || state == JobState::failed || state == JobState::cancelled;
}

JobQueue::JobQueue(const Options& options, Observer observer)
    : observer_(std::move(observer)),
      warm_up_(options.warm_heap_bytes == 0
                   ? std::function<void()>{}
                   : [bytes = options.warm_heap_bytes] { fault_in_thread_heap(bytes); }),
      capacity_(options.capacity),
      timeout_(options.timeout),
      threads_per_job_(static_cast<std::size_t>(std::max(0, options.threads_per_job))) {
  if (threads_per_job_ == 0)
    shared_pool_ =
        std::make_unique<ThreadPool>(static_cast<std::size_t>(std::max(1, options.shared_threads)), warm_up_);
  const int count = std::max(1, options.workers);
  workers_.reserve(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) workers_.emplace_back([this] { worker_loop(); });
}

JobQueue::~JobQueue() { shutdown(); }

std::optional<JobStatus> JobQueue::submit(const std::string& id, Work work, JobStatus::Time created_at) {
  JobStatus snapshot;
  {
    std::lock_guard lock(mutex_);
    if (stopping_ || pending_.size() >= capacity_ || jobs_.contains(id)) return std::nullopt;
    Job job;
    job.status.id = id;
    job.status.created_at = created_at;
    job.work = std::move(work);
    snapshot = job.status;
    jobs_.emplace(id, std::move(job));
    pending_.push_back(id);
  }
  wake_.notify_one();
  return snapshot;
}

bool JobQueue::requeue(const std::string& id, Work work, JobStatus::Time created_at) {
  {
    std::lock_guard lock(mutex_);
    if (stopping_ || jobs_.contains(id)) return false;
    Job job;
    job.status.id = id;
    job.status.created_at = created_at;
    job.work = std::move(work);
    jobs_.emplace(id, std::move(job));
    pending_.push_back(id);
  }
  wake_.notify_one();
  return true;
}

bool JobQueue::restore(const JobStatus& finished) {
  if (!is_finished(finished.state)) return false;
  std::lock_guard lock(mutex_);
  if (jobs_.contains(finished.id)) return false;
  Job job;
  job.status = finished;
  jobs_.emplace(finished.id, std::move(job));
  return true;
}

bool JobQueue::forget(const std::string& id) {
  std::lock_guard lock(mutex_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end() || !is_finished(it->second.status.state)) return false;
  jobs_.erase(it);
  return true;
}

std::vector<JobStatus> JobQueue::list() const {
  std::vector<JobStatus> out;
  {
    std::lock_guard lock(mutex_);
    out.reserve(jobs_.size());
    for (const auto& [id, job] : jobs_) out.push_back(job.status);
  }
  std::stable_sort(out.begin(), out.end(), [](const JobStatus& a, const JobStatus& b) {
    return a.created_at < b.created_at;  // jobs_ is ordered by id, so ties stay in id order
  });
  return out;
}

std::optional<JobStatus> JobQueue::status(const std::string& id) const {
  std::lock_guard lock(mutex_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return std::nullopt;
  return it->second.status;
}

std::optional<JobStatus> JobQueue::cancel(const std::string& id) {
  JobStatus snapshot;
  bool changed = false;
  {
    std::lock_guard lock(mutex_);
    const auto it = jobs_.find(id);
    if (it == jobs_.end()) return std::nullopt;
    Job& job = it->second;
    job.cancel->store(true);
    if (job.status.state == JobState::queued) {
      pending_.erase(std::remove(pending_.begin(), pending_.end(), id), pending_.end());
      job.status.state = JobState::cancelled;
      job.status.error = cancelled_error();
      job.status.finished_at = std::chrono::system_clock::now();
      job.work = nullptr;
      changed = true;
    }
    snapshot = job.status;
  }
  if (changed) notify(snapshot);
  return snapshot;
}

void JobQueue::shutdown() {
  std::vector<JobStatus> cancelled;
  {
    std::lock_guard lock(mutex_);
    if (stopping_ && workers_.empty()) return;
    stopping_ = true;
    for (const std::string& id : pending_) {
      Job& job = jobs_.at(id);
      job.status.state = JobState::cancelled;
      job.status.error = cancelled_error();
      job.status.finished_at = std::chrono::system_clock::now();
      job.work = nullptr;
      cancelled.push_back(job.status);
    }
    pending_.clear();
    for (auto& [id, job] : jobs_) job.cancel->store(true);
  }
  wake_.notify_all();
  for (const JobStatus& status : cancelled) notify(status);
  for (std::thread& worker : workers_)
    if (worker.joinable()) worker.join();
  std::lock_guard lock(mutex_);
  workers_.clear();
}

void JobQueue::drain(std::chrono::milliseconds grace) {
  {
    std::unique_lock lock(mutex_);
    if (stopping_ && workers_.empty()) return;
    stopping_ = true;
    for (const std::string& id : pending_) jobs_.at(id).work = nullptr;  // stays queued on disk
    pending_.clear();
    idle_.wait_for(lock, grace, [this] { return running_ == 0; });
    for (auto& [id, job] : jobs_) {
      // running, or taken by a worker that has not marked it running yet (it still holds its work)
      const bool taken = job.status.state == JobState::queued && job.work;
      if (job.status.state != JobState::running && !taken) continue;
      job.interrupted = true;
      job.cancel->store(true);
    }
  }
  wake_.notify_all();
  for (std::thread& worker : workers_)
    if (worker.joinable()) worker.join();
  std::lock_guard lock(mutex_);
  workers_.clear();
}

std::size_t JobQueue::queued_count() const {
  std::lock_guard lock(mutex_);
  return pending_.size();
}

void JobQueue::worker_loop() {
  // This worker's own helpers, for the one job it runs at a time, or the shared ones.
  if (warm_up_) warm_up_();
  std::optional<ThreadPool> own;
  std::optional<LoneJobExecutor> lent;
  if (shared_pool_) {
    lent.emplace(*shared_pool_, running_now_);
  } else {
    own.emplace(threads_per_job_, warm_up_);
  }
  Executor& executor = shared_pool_ ? static_cast<Executor&>(*lent) : *own;
  for (;;) {
    std::string id;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [this] { return stopping_ || !pending_.empty(); });
      if (pending_.empty()) return;  // stopping, and nothing left (shutdown cancels what was pending)
      id = pending_.front();
      pending_.pop_front();
    }
    run_one(id, executor);
  }
}

void JobQueue::run_one(const std::string& id, Executor& executor) {
  Work work;
  std::shared_ptr<std::atomic<bool>> cancel;
  JobStatus snapshot;
  {
    std::lock_guard lock(mutex_);
    Job& job = jobs_.at(id);
    job.status.state = JobState::running;
    job.status.started_at = std::chrono::system_clock::now();
    ++running_;
    ++running_now_;
    work = std::move(job.work);
    job.work = nullptr;
    cancel = job.cancel;
    snapshot = job.status;
  }
  notify(snapshot);
  std::optional<RunContext::Clock::time_point> deadline;
  if (timeout_.count() > 0) deadline = RunContext::Clock::now() + timeout_;
  RunContext run(
      cancel, [this, id](std::string_view stage, double fraction) { report(id, stage, fraction); }, deadline);
  run.set_executor(&executor);
  Status outcome = run.check();
  if (outcome) {
    try {
      outcome = work ? work(run) : Status(fail(Errc::internal, "the job has no work"));
    } catch (const std::exception& e) {
      outcome = fail(Errc::internal, std::string("the job threw: ") + e.what());
    } catch (...) {
      outcome = fail(Errc::internal, "the job threw an unknown exception");
    }
  }
  finish(id, outcome);
}

void JobQueue::report(const std::string& id, std::string_view stage, double fraction) {
  std::lock_guard lock(mutex_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return;
  JobStatus& status = it->second.status;
  const double overall = overall_progress(stage, fraction);
  if (overall < 0.0) return;
  status.stage = std::string(stage);
  status.progress = std::max(status.progress, overall);
}

void JobQueue::finish(const std::string& id, const Status& outcome) {
  JobStatus snapshot;
  {
    std::lock_guard lock(mutex_);
    Job& job = jobs_.at(id);
    --running_;
    --running_now_;
    job.status.finished_at = std::chrono::system_clock::now();
    if (job.interrupted && !outcome) {
      // drain() stopped it: it goes back to queued, so that a restart runs it from the start
      job.status.state = JobState::queued;
      job.status.stage.clear();
      job.status.progress = 0.0;
      job.status.started_at.reset();
      job.status.finished_at.reset();
    } else if (outcome) {
      job.status.state = JobState::succeeded;
      job.status.progress = 1.0;
    } else if (outcome.error().code == Errc::cancelled || job.cancel->load()) {
      job.status.state = JobState::cancelled;
      job.status.error = cancelled_error();
    } else {
      job.status.state = JobState::failed;
      job.status.error = outcome.error();
    }
    snapshot = job.status;
  }
  idle_.notify_all();
  notify(snapshot);
}

void JobQueue::notify(const JobStatus& status) const {
  if (observer_) observer_(status);
}

}  // namespace unfold::server
