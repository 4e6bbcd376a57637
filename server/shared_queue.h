#pragma once
//! The job queue and index that several unfold-server replicas share through Redis (--redis), with inputs
//! and results in their common --data-dir. Any replica accepts, runs, answers or cancels any job:
//!
//!   accept    the job folder is written to the data dir first, then its id LPUSHed on `unfold:queue`;
//!   dispatch  while a local worker is free, BLMOVE moves an id from the queue to this replica's own
//!             `unfold:processing:<replica>` list (atomic: a job is never lost between the two) and the
//!             local JobQueue runs it; the id leaves the list once the job has finished;
//!   liveness  each replica refreshes `unfold:replica:<replica>` (a short PX expiry) and every replica
//!             reaps: a Lua script moves the processing list of a replica whose key expired back onto the
//!             queue, so that a job whose replica died (even kill -9) runs again elsewhere;
//!   status    the replica running a job writes status.json (as without Redis); any other replica reads
//!             status and results from the data dir;
//!   cancel    DELETE removes a waiting id from the queue, or sets `unfold:cancel:<id>`, which the running
//!             replica polls;
//!   replays   content hash and Idempotency-Key map to the first job with SET NX.
//!
//! Metrics and readiness stay per replica. Redis should keep its data (appendonly) in production; should it
//! lose it anyway, every replica periodically queues again the unfinished job folders that no list holds.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "common/result.h"
#include "job_queue.h"
#include "job_store.h"
#include "pipeline/pipeline.h"
#include "redis_client.h"

namespace unfold::server {

class SharedQueue {
 public:
  struct Options {
    int workers = 1;            //!< jobs this replica runs at once (its JobQueue's worker count)
    std::size_t capacity = 64;  //!< jobs that may wait in the shared queue; submit() refuses more
    //! how long a replica's heartbeat key lives; a replica silent for longer is taken for dead
    std::chrono::milliseconds heartbeat_ttl{3000};
    //! how often the heartbeat is refreshed, cancel requests polled, progress published and (every 4th
    //! tick) dead replicas reaped
    std::chrono::milliseconds tick{250};
    std::string prefix = "unfold:";  //!< the namespace of every key
    //! a queued or running job folder at least this old that no Redis list holds (Redis lost its data, or
    //! a replica died between writing the folder and pushing the id) is queued again; checked at start and
    //! every `recovery_period`
    std::chrono::seconds recovery_age{60};
    std::chrono::seconds recovery_period{60};
    //! how long a content hash or Idempotency-Key entry lives (--result-ttl-s plus the job timeout, so at
    //! least as long as its job's folder, give or take the time queued); zero = forever. An entry whose
    //! job is gone is ignored anyway: this only bounds Redis' memory.
    std::chrono::seconds index_ttl{0};
  };

  //! Builds the work of a dispatched job (make_job_work over the server's RouteContext).
  using WorkFactory = std::function<JobQueue::Work(const std::string& id, const JobOptions& options)>;

  //! What submit() did.
  struct Admission {
    enum class Kind { queued, replayed, full };
    Kind kind = Kind::queued;
    std::string existing_id;  //!< for replayed: the job an identical request created
  };

  //! Validates the URL, connects and PINGs: a one-line error when Redis cannot be used. Nothing runs yet.
  static Result<std::unique_ptr<SharedQueue>> connect(const std::string& url, const Options& options);
  ~SharedQueue();  //!< stop() and release()
  SharedQueue(const SharedQueue&) = delete;
  SharedQueue& operator=(const SharedQueue&) = delete;

  //! Registers this replica and starts the heartbeat/reaper and the dispatcher threads. `queue` and `store`
  //! must outlive this object's threads (until release()).
  Status start(JobQueue& queue, const JobStore& store, WorkFactory make_work);

  //! The JobQueue observer with --redis, on every state change of a job: writes status.json (serialised
  //! with the progress updates, so a late one never overwrites the final state); then a finished job leaves
  //! this replica's processing list, and one interrupted by a graceful stop (reported queued again) goes
  //! back onto the shared queue.
  void on_status(const JobStatus& status);

  //! False once the heartbeat could not reach Redis (until it can again): GET /readyz answers 503.
  bool healthy() const { return healthy_.load(); }

  //! The status of any job: this replica's own record when it runs or ran it, else status.json.
  std::optional<JobStatus> status(const std::string& id) const;
  //! Every job of the data directory, by creation time, then id.
  std::vector<JobStatus> list() const;
  //! The job an Idempotency-Key / a content hash was first used for, if recorded.
  std::optional<std::string> find_key(const std::string& key) const;
  std::optional<std::string> find_hash(const std::string& hash) const;

  //! Queues a job whose folder is written already: claims its key and hash (SET NX), then LPUSH. replayed
  //! when a replica claimed them first for a job still worth returning; full past `capacity` waiting jobs.
  Result<Admission> submit(const std::string& id, const std::string& hash, const std::string& key);

  //! DELETE: a waiting job is cancelled at once; a running one is asked to stop (its replica polls the
  //! request). The status after the request; nullopt for an unknown id.
  Result<std::optional<JobStatus>> cancel(const std::string& id);

  //! Stops taking new jobs from the shared queue (the dispatcher); the heartbeat goes on.
  void stop();
  //! After the local queue has drained: puts whatever this replica still holds back onto the shared queue,
  //! then stops the heartbeat and deregisters. Idempotent.
  void release();

  const std::string& replica_id() const { return replica_; }

 private:
  SharedQueue(const Options& options, std::unique_ptr<RedisClient> commands,
              std::unique_ptr<RedisClient> blocking);
  std::string key(const std::string& suffix) const { return options_.prefix + suffix; }
  std::string processing_key(const std::string& replica) const { return key("processing:" + replica); }
  std::string heartbeat_key(const std::string& replica) const { return key("replica:" + replica); }
  Status heartbeat();
  void reap();
  void poll_cancels();
  //! Queues again the old unfinished folders that neither the queue nor any processing list holds; the
  //! number.
  int recover();
  //! status.json of the jobs running here, when their stage or progress moved: other replicas read it.
  void publish_progress();
  //! Waits one tick; false once release() asks the loops to end.
  bool wait_tick();
  //! Its own thread, so that nothing slow (a recovery scan of a large data dir) delays the heartbeat.
  void heartbeat_loop();
  void maintenance_loop();
  void dispatch_loop();
  void dispatch(const std::string& id);
  void finish_locally(const std::string& id, const JobStatus& status);
  //! SET name id [NX] [EX index_ttl]
  std::vector<std::string> index_set(const std::string& name, const std::string& id, bool only_new) const;
  //! Whether the job a replay would return is still worth returning (exists, not failed or cancelled).
  bool replayable(const std::string& id) const;

  Options options_;
  std::string replica_;
  std::unique_ptr<RedisClient> commands_;  //!< routes, heartbeat, reaper
  std::unique_ptr<RedisClient> blocking_;  //!< the dispatcher's BLMOVE only
  JobQueue* queue_ = nullptr;
  const JobStore* store_ = nullptr;
  WorkFactory make_work_;

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::set<std::string> held_;  //!< ids taken from the shared queue and not finished here yet
  std::map<std::string, std::pair<std::string, double>> published_;  //!< stage and progress last written
  bool stopping_ = false;                                            //!< no more dispatching
  bool released_ = false;
  std::thread dispatcher_;
  std::thread heartbeat_;
  std::thread maintenance_;
  std::atomic<bool> maintenance_stop_{false};
  std::atomic<bool> healthy_{true};
};

}  // namespace unfold::server
