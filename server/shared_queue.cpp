#include "shared_queue.h"

#include <algorithm>
#include <cstdio>

#include "routes.h"

namespace unfold::server {
namespace {

//! KEYS: heartbeat, processing list, queue, replica set; ARGV: the replica. When the replica's heartbeat has
//! expired, moves its processing list onto the queue's consuming end (the oldest job is taken next) and
//! forgets the replica. Atomic, so two reapers never both move a job.
constexpr const char* kReapScript = R"lua(
if redis.call('EXISTS', KEYS[1]) == 1 then return -1 end
local moved = 0
while redis.call('LMOVE', KEYS[2], KEYS[3], 'LEFT', 'RIGHT') do moved = moved + 1 end
redis.call('SREM', KEYS[4], ARGV[1])
return moved
)lua";

//! KEYS: processing list, queue. Everything this replica still holds, back onto the queue.
constexpr const char* kReleaseScript = R"lua(
local moved = 0
while redis.call('LMOVE', KEYS[1], KEYS[2], 'LEFT', 'RIGHT') do moved = moved + 1 end
return moved
)lua";

//! KEYS: processing list, queue; ARGV: the id, '1' to queue it again. Removes the id from the processing
//! list and, when asked (and it was there), puts it back at the consuming end of the queue.
constexpr const char* kFinishScript = R"lua(
local removed = redis.call('LREM', KEYS[1], 0, ARGV[1])
if removed > 0 and ARGV[2] == '1' then redis.call('RPUSH', KEYS[2], ARGV[1]) end
return removed
)lua";

//! KEYS: queue, replica set; ARGV: the processing-list prefix, then candidate ids. Pushes each candidate that
//! neither the queue nor any replica's processing list holds; atomic, so that two replicas recovering at
//! once push an id only once. (It reads lists it is not given as KEYS: standalone Redis only.)
constexpr const char* kRecoverScript = R"lua(
local lists = {KEYS[1]}
for _, replica in ipairs(redis.call('SMEMBERS', KEYS[2])) do table.insert(lists, ARGV[1] .. replica) end
local pushed = 0
for i = 2, #ARGV do
  local held = false
  for _, list in ipairs(lists) do
    if redis.call('LPOS', list, ARGV[i]) then held = true; break end
  end
  if not held then redis.call('LPUSH', KEYS[1], ARGV[i]); pushed = pushed + 1 end
end
return pushed
)lua";

//! Long enough for any replica to see the request, short enough not to pile up.
constexpr const char* kCancelKeySeconds = "86400";

Error cancelled_error() { return Error{Errc::cancelled, "the job was cancelled", {}}; }

//! Prints a Redis problem of a background thread once per distinct message, so a Redis outage is visible
//! without flooding stderr.
class Complaints {
 public:
  void report(const Status& status) {
    if (status) {
      last_.clear();
      return;
    }
    if (status.error().message == last_) return;
    last_ = status.error().message;
    const std::string line = "unfold-server: " + last_ + "\n";
    std::fwrite(line.data(), 1, line.size(), stderr);
  }

 private:
  std::string last_;
};

Status as_status(const Result<RedisReply>& reply) {
  if (!reply) return std::unexpected(reply.error());
  return {};
}

}  // namespace

Result<std::unique_ptr<SharedQueue>> SharedQueue::connect(const std::string& url, const Options& options) {
  auto parsed = parse_redis_url(url);
  if (!parsed) return std::unexpected(parsed.error());
  auto commands = RedisClient::connect(*parsed, {});
  if (!commands) return std::unexpected(commands.error());
  auto pong = (*commands)->command({"PING"});
  if (!pong) return std::unexpected(pong.error());
  auto blocking = RedisClient::connect(*parsed, {});
  if (!blocking) return std::unexpected(blocking.error());
  return std::unique_ptr<SharedQueue>(new SharedQueue(options, std::move(*commands), std::move(*blocking)));
}

SharedQueue::SharedQueue(const Options& options, std::unique_ptr<RedisClient> commands,
                         std::unique_ptr<RedisClient> blocking)
    : options_(options),
      replica_(new_job_id()),
      commands_(std::move(commands)),
      blocking_(std::move(blocking)) {}

SharedQueue::~SharedQueue() {
  stop();
  release();
}

Status SharedQueue::start(JobQueue& queue, const JobStore& store, WorkFactory make_work) {
  queue_ = &queue;
  store_ = &store;
  make_work_ = std::move(make_work);
  UNFOLD_RETURN_IF_ERROR(heartbeat());  // before joining the set, so that no reaper sees us without one
  heartbeat_ = std::thread([this] { heartbeat_loop(); });
  maintenance_ = std::thread([this] { maintenance_loop(); });
  dispatcher_ = std::thread([this] { dispatch_loop(); });
  return {};
}

Status SharedQueue::heartbeat() {
  UNFOLD_RETURN_IF_ERROR(as_status(commands_->command(
      {"SET", heartbeat_key(replica_), "1", "PX", std::to_string(options_.heartbeat_ttl.count())})));
  return as_status(commands_->command({"SADD", key("replicas"), replica_}));
}

void SharedQueue::reap() {
  auto members = commands_->command({"SMEMBERS", key("replicas")});
  if (!members) return;
  for (const RedisReply& member : members->elements) {
    if (member.text == replica_ || member.text.empty()) continue;
    auto moved =
        commands_->command({"EVAL", kReapScript, "4", heartbeat_key(member.text), processing_key(member.text),
                            key("queue"), key("replicas"), member.text});
    if (moved && moved->integer > 0) {
      const std::string line = "unfold-server: replica " + member.text + " stopped answering; " +
                               std::to_string(moved->integer) + " of its jobs queued again\n";
      std::fwrite(line.data(), 1, line.size(), stderr);
    }
  }
}

void SharedQueue::poll_cancels() {
  std::vector<std::string> held;
  {
    std::lock_guard lock(mutex_);
    held.assign(held_.begin(), held_.end());
  }
  for (const std::string& id : held) {
    auto asked = commands_->command({"EXISTS", key("cancel:" + id)});
    if (asked && asked->integer == 1) queue_->cancel(id);
  }
}

void SharedQueue::publish_progress() {
  std::lock_guard lock(mutex_);
  for (const std::string& id : held_) {
    const auto local = queue_->status(id);
    if (!local || local->state != JobState::running) continue;
    auto& last = published_[id];
    if (last.first == local->stage && last.second == local->progress) continue;
    last = {local->stage, local->progress};
    (void)store_->write_status(id, status_document(*local));
  }
}

int SharedQueue::recover() {
  const auto old_enough = std::chrono::system_clock::now() - options_.recovery_age;
  std::vector<std::string> args = {"EVAL",       kRecoverScript,  "2",
                                   key("queue"), key("replicas"), key("processing:")};
  for (const JobStatus& job : list())
    if (!is_finished(job.state) && job.created_at <= old_enough) args.push_back(job.id);
  if (args.size() == 6) return 0;
  auto pushed = commands_->command(args);
  const int count = pushed ? static_cast<int>(pushed->integer) : 0;
  if (count > 0) {
    const std::string line = "unfold-server: " + std::to_string(count) +
                             " unfinished job folder(s) that Redis did not hold were queued again\n";
    std::fwrite(line.data(), 1, line.size(), stderr);
  }
  return count;
}

bool SharedQueue::wait_tick() {
  std::unique_lock lock(mutex_);
  return !wake_.wait_for(lock, options_.tick, [this] { return maintenance_stop_.load(); });
}

void SharedQueue::heartbeat_loop() {
  Complaints complaints;
  do {
    const Status beat = heartbeat();
    healthy_ = beat.has_value();
    complaints.report(beat);
  } while (wait_tick());
}

void SharedQueue::maintenance_loop() {
  auto next_recovery = std::chrono::steady_clock::now();
  unsigned tick = 0;
  do {
    poll_cancels();
    publish_progress();
    if (tick++ % 4 == 0) reap();
    if (std::chrono::steady_clock::now() >= next_recovery) {
      recover();
      next_recovery = std::chrono::steady_clock::now() + options_.recovery_period;
    }
  } while (wait_tick());
}

void SharedQueue::dispatch_loop() {
  Complaints complaints;
  const auto workers = static_cast<std::size_t>(std::max(1, options_.workers));
  for (;;) {
    {
      std::unique_lock lock(mutex_);
      wake_.wait_for(lock, std::chrono::seconds(1), [&] { return stopping_ || held_.size() < workers; });
      if (stopping_) return;
      if (held_.size() >= workers) continue;
    }
    // A 1 s block, so that stop() is prompt; the socket timeout is longer.
    auto taken = blocking_->command({"BLMOVE", key("queue"), processing_key(replica_), "RIGHT", "LEFT", "1"});
    complaints.report(as_status(taken));
    if (!taken) {
      std::unique_lock lock(mutex_);
      wake_.wait_for(lock, std::chrono::milliseconds(500), [this] { return stopping_; });
      continue;
    }
    if (taken->is_nil()) continue;
    dispatch(taken->text);
  }
}

void SharedQueue::dispatch(const std::string& id) {
  const auto drop = [&](bool requeue) {
    (void)commands_->command(
        {"EVAL", kFinishScript, "2", processing_key(replica_), key("queue"), id, requeue ? "1" : "0"});
  };
  {
    std::lock_guard lock(mutex_);
    if (stopping_) return drop(true);
  }
  auto document =
      is_valid_job_id(id) ? store_->read_status(id) : Result<nlohmann::json>(fail(Errc::internal, ""));
  auto status =
      document ? status_from_document(*document) : Result<JobStatus>(std::unexpected(document.error()));
  if (!status || status->id != id || is_finished(status->state)) return drop(false);  // gone (TTL) or done
  if (auto asked = commands_->command({"EXISTS", key("cancel:" + id)}); asked && asked->integer == 1) {
    status->state = JobState::cancelled;
    status->error = cancelled_error();
    status->finished_at = std::chrono::system_clock::now();
    (void)store_->write_status(id, status_document(*status));
    return drop(false);
  }
  auto stored_options = store_->read_options(id);
  auto options = stored_options ? parse_job_options(*stored_options)
                                : Result<JobOptions>(std::unexpected(stored_options.error()));
  if (!options) {
    status->state = JobState::failed;
    status->error =
        Error{Errc::internal, "the stored options could not be read: " + options.error().message, {}};
    status->finished_at = std::chrono::system_clock::now();
    (void)store_->write_status(id, status_document(*status));
    return drop(false);
  }
  {
    std::lock_guard lock(mutex_);
    // Held here already (pushed back while it still runs here): that run removes every copy of the id.
    if (!held_.insert(id).second) return;
  }
  JobStatus queued;  // a job taken over from a dead replica starts afresh
  queued.id = id;
  queued.created_at = status->created_at;
  (void)store_->write_status(id, status_document(queued));
  if (queue_->requeue(id, make_work_(id, *options), status->created_at)) return;
  std::lock_guard lock(mutex_);
  held_.erase(id);
  const auto local = queue_->status(id);
  if (local && is_finished(local->state)) {  // it ran here before: undo the queued document
    (void)store_->write_status(id, status_document(*local));
    return drop(false);
  }
  drop(true);  // shutting down: back onto the queue for another replica
}

void SharedQueue::on_status(const JobStatus& status) {
  const bool interrupted = status.state == JobState::queued;  // the queue reports queued only after drain()
  {
    std::lock_guard lock(mutex_);
    if (store_) (void)store_->write_status(status.id, status_document(status));
    if (!interrupted && !is_finished(status.state)) return;
    published_.erase(status.id);
    if (!held_.erase(status.id)) return;
  }
  (void)commands_->command({"EVAL", kFinishScript, "2", processing_key(replica_), key("queue"), status.id,
                            interrupted ? "1" : "0"});
  wake_.notify_all();
}

std::optional<JobStatus> SharedQueue::status(const std::string& id) const {
  if (queue_)
    if (auto local = queue_->status(id)) {
      // The queue changes its record before its observer writes status.json: until on_status has, the
      // other replicas still read the old state, and so does this one (a job is finished for all at once).
      std::lock_guard lock(mutex_);
      if (!is_finished(local->state) || !held_.contains(id)) return local;
    }
  if (!store_ || !is_valid_job_id(id)) return std::nullopt;
  auto document = store_->read_status(id);
  if (!document) return std::nullopt;
  auto status = status_from_document(*document);
  if (!status || status->id != id) return std::nullopt;
  return *status;
}

std::vector<JobStatus> SharedQueue::list() const {
  std::vector<JobStatus> out;
  if (!store_) return out;
  for (const std::string& id : store_->job_ids())  // sorted, so ties stay in id order
    if (auto job = status(id)) out.push_back(*job);
  std::stable_sort(out.begin(), out.end(),
                   [](const JobStatus& a, const JobStatus& b) { return a.created_at < b.created_at; });
  return out;
}

std::optional<std::string> SharedQueue::find_key(const std::string& idempotency_key) const {
  auto id = commands_->command({"GET", key("key:" + idempotency_key)});
  if (!id || id->is_nil()) return std::nullopt;
  return id->text;
}

std::optional<std::string> SharedQueue::find_hash(const std::string& hash) const {
  auto id = commands_->command({"GET", key("hash:" + hash)});
  if (!id || id->is_nil()) return std::nullopt;
  return id->text;
}

bool SharedQueue::replayable(const std::string& id) const {
  const auto job = status(id);
  return job && job->state != JobState::failed && job->state != JobState::cancelled;
}

std::vector<std::string> SharedQueue::index_set(const std::string& name, const std::string& id,
                                                bool only_new) const {
  std::vector<std::string> command = {"SET", name, id};
  if (only_new) command.push_back("NX");
  if (options_.index_ttl.count() > 0) {
    command.push_back("EX");
    command.push_back(std::to_string(options_.index_ttl.count()));
  }
  return command;
}

Result<SharedQueue::Admission> SharedQueue::submit(const std::string& id, const std::string& hash,
                                                   const std::string& idempotency_key) {
  auto waiting = commands_->command({"LLEN", key("queue")});
  if (!waiting) return std::unexpected(waiting.error());
  if (waiting->integer >= static_cast<long long>(options_.capacity))
    return Admission{Admission::Kind::full, {}};
  if (!idempotency_key.empty()) {
    const std::string name = key("key:" + idempotency_key);
    auto claimed = commands_->command(index_set(name, id, true));
    if (!claimed) return std::unexpected(claimed.error());
    if (claimed->is_nil()) {
      if (auto first = find_key(idempotency_key); first && status(*first))
        return Admission{Admission::Kind::replayed, *first};
      UNFOLD_RETURN_IF_ERROR(as_status(commands_->command(index_set(name, id, false))));  // its job is gone
    }
  }
  if (!hash.empty()) {
    const std::string name = key("hash:" + hash);
    auto claimed = commands_->command(index_set(name, id, true));
    if (!claimed) return std::unexpected(claimed.error());
    if (claimed->is_nil()) {
      if (auto first = find_hash(hash); first && replayable(*first)) {
        if (!idempotency_key.empty())
          (void)commands_->command(index_set(key("key:" + idempotency_key), *first, false));
        return Admission{Admission::Kind::replayed, *first};
      }
      // failed, cancelled or gone: this one recomputes
      UNFOLD_RETURN_IF_ERROR(as_status(commands_->command(index_set(name, id, false))));
    }
  }
  UNFOLD_RETURN_IF_ERROR(as_status(commands_->command({"LPUSH", key("queue"), id})));
  return Admission{Admission::Kind::queued, {}};
}

Result<std::optional<JobStatus>> SharedQueue::cancel(const std::string& id) {
  if (queue_)
    if (auto local = queue_->status(id); local && !is_finished(local->state)) return queue_->cancel(id);
  auto job = status(id);
  if (!job || is_finished(job->state)) return job;
  UNFOLD_RETURN_IF_ERROR(
      as_status(commands_->command({"SET", key("cancel:" + id), "1", "EX", kCancelKeySeconds})));
  auto removed = commands_->command({"LREM", key("queue"), "0", id});
  if (!removed) return std::unexpected(removed.error());
  if (removed->integer == 0) return job;  // taken by a replica, which sees the request
  job->state = JobState::cancelled;
  job->error = cancelled_error();
  job->finished_at = std::chrono::system_clock::now();
  if (!store_) return job;
  UNFOLD_RETURN_IF_ERROR(store_->write_status(id, status_document(*job)));
  return job;
}

void SharedQueue::stop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (dispatcher_.joinable()) dispatcher_.join();
}

void SharedQueue::release() {
  {
    std::lock_guard lock(mutex_);
    if (released_) return;
    released_ = true;
    maintenance_stop_ = true;
  }
  wake_.notify_all();
  if (heartbeat_.joinable()) heartbeat_.join();
  if (maintenance_.joinable()) maintenance_.join();
  if (!queue_) return;  // never started
  (void)commands_->command({"EVAL", kReleaseScript, "2", processing_key(replica_), key("queue")});
  (void)commands_->command({"DEL", heartbeat_key(replica_)});
  (void)commands_->command({"SREM", key("replicas"), replica_});
}

}  // namespace unfold::server
