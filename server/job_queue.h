#pragma once
//! A bounded queue of jobs and the one fixed pool of worker threads that runs them, one job per worker.
//! The queue knows nothing of HTTP or storage: a job is an id plus a unit of work that receives a RunContext
//! whose cancel flag the queue shares, and every state change is reported to an observer (the store).

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "common/result.h"
#include "common/run_context.h"

namespace unfold {
class ThreadPool;
}

namespace unfold::server {

enum class JobState { queued, running, succeeded, failed, cancelled };

std::string_view job_state_name(JobState state);
bool is_finished(JobState state);

//! A snapshot of one job, as GET /v1/jobs/{id} reports it.
struct JobStatus {
  using Time = std::chrono::system_clock::time_point;
  std::string id;
  JobState state = JobState::queued;
  std::string stage;           //!< the pipeline stage last reported; empty before the job starts
  double progress = 0.0;       //!< overall, in [0, 1]; 1 once succeeded
  std::optional<Error> error;  //!< set when failed or cancelled
  Time created_at{};
  std::optional<Time> started_at;
  std::optional<Time> finished_at;
};

class JobQueue {
 public:
  //! The work of one job; it polls run.check() and reports progress through run.progress(). Its error
  //! fails the job (cancelled errors, or any error after a cancel request, cancel it).
  using Work = std::function<Status(RunContext& run)>;
  //! Called (from the thread that made the change, outside the queue's lock) after every state change.
  using Observer = std::function<void(const JobStatus& status)>;

  struct Options {
    int workers = 1;            //!< threads in the pool, fixed for the queue's lifetime
    std::size_t capacity = 64;  //!< jobs that may wait for a worker; submit() refuses more
    //! a running job's time budget, from when it starts; past it RunContext::check() fails with timeout
    //! (and the job with it); zero = none
    std::chrono::milliseconds timeout{0};
    //! threads that run one job's parallel parts: each worker owns a pool of this many (itself included),
    //! started with the queue, lent to its jobs through RunContext::executor(). 0: the workers share
    //! `shared_threads` instead, lent to a job only while no other job runs (see LoneJobExecutor)
    int threads_per_job = 1;
    int shared_threads = 1;
    //! heap each worker and helper thread faults in when it starts, so that the first job each one runs
    //! does not pay for its fresh memory (common/heap_tuning.h: fault_in_thread_heap); 0 = none
    std::size_t warm_heap_bytes = 0;
  };

  JobQueue(const Options& options, Observer observer);
  ~JobQueue();  //!< shutdown()
  JobQueue(const JobQueue&) = delete;
  JobQueue& operator=(const JobQueue&) = delete;

  //! Enqueues a new job in state queued, created at `created_at`; nullopt when the queue is full, shut
  //! down, or already has that id (nothing is kept then).
  std::optional<JobStatus> submit(const std::string& id, Work work,
                                  JobStatus::Time created_at = std::chrono::system_clock::now());

  //! Re-queues a job reloaded from disk: like submit() but past the capacity (a restart must not lose an
  //! accepted job). False when shut down or the id is known.
  bool requeue(const std::string& id, Work work, JobStatus::Time created_at);

  //! Adds a job reloaded from disk that had finished already (its status is served as it is). False when
  //! the status is not finished or the id is known.
  bool restore(const JobStatus& finished);

  //! Drops a finished job from memory (the TTL sweep); false when unknown or not finished.
  bool forget(const std::string& id);

  //! Every job's status, ordered by creation time, then id.
  std::vector<JobStatus> list() const;

  std::optional<JobStatus> status(const std::string& id) const;

  //! Cancels a queued job at once, or asks a running one to stop at its next check (it stays running until
  //! then). A finished job is left as it is. Returns the status after the request; nullopt for an unknown id.
  std::optional<JobStatus> cancel(const std::string& id);

  //! Refuses new jobs, cancels the queued ones, asks the running ones to stop, and joins the workers.
  void shutdown();

  //! The graceful stop: refuses new jobs, leaves the queued ones queued (their stored status says so, and a
  //! restart runs them), waits up to `grace` for the running ones to finish, then interrupts the rest, which
  //! are reported once more as queued (not cancelled), and joins the workers.
  void drain(std::chrono::milliseconds grace);

  std::size_t queued_count() const;
  std::size_t capacity() const { return capacity_; }

 private:
  struct Job {
    JobStatus status;
    Work work;
    std::shared_ptr<std::atomic<bool>> cancel = std::make_shared<std::atomic<bool>>(false);
    bool interrupted = false;  //!< stopped by drain(): reported as queued again, not as cancelled
  };

  void worker_loop();
  void run_one(const std::string& id, Executor& executor);
  void report(const std::string& id, std::string_view stage, double fraction);
  void finish(const std::string& id, const Status& outcome);
  void notify(const JobStatus& status) const;

  Observer observer_;
  std::function<void()> warm_up_;  //!< run first by every worker and helper thread; empty: nothing
  std::size_t capacity_;
  std::chrono::milliseconds timeout_;
  std::size_t threads_per_job_;
  std::unique_ptr<ThreadPool> shared_pool_;  //!< with threads_per_job 0: the helpers lent to a lone job
  std::condition_variable idle_;  //!< signalled when a running job finishes (drain waits on it)
  std::size_t running_ = 0;
  std::atomic<std::size_t> running_now_{0};  //!< running_, read without the lock by a lone job's executor
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::string> pending_;
  std::map<std::string, Job> jobs_;
  bool stopping_ = false;
  std::vector<std::thread> workers_;
};

}  // namespace unfold::server
