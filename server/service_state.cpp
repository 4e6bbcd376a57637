#include "service_state.h"

#include <cstdio>
#include <iterator>

#include "pipeline/pipeline.h"

namespace unfold::server {
namespace {

//! Upper bounds (seconds) of the stage-duration histogram buckets; +Inf is implied.
constexpr double kBuckets[] = {0.001, 0.005, 0.01, 0.05, 0.1, 0.5, 1.0, 2.5, 5.0, 10.0, 30.0, 60.0, 300.0};

std::string number(double value) {
  char text[64];
  std::snprintf(text, sizeof text, "%.9g", value);
  return text;
}

}  // namespace

std::optional<std::string> IdempotencyIndex::find_hash(const std::string& hash) const {
  std::lock_guard lock(mutex_);
  const auto it = by_hash_.find(hash);
  if (it == by_hash_.end()) return std::nullopt;
  return it->second;
}

std::optional<std::string> IdempotencyIndex::find_key(const std::string& key) const {
  std::lock_guard lock(mutex_);
  const auto it = by_key_.find(key);
  if (it == by_key_.end()) return std::nullopt;
  return it->second;
}

void IdempotencyIndex::insert(const std::string& id, const std::string& hash, const std::string& key) {
  std::lock_guard lock(mutex_);
  if (!hash.empty()) by_hash_[hash] = id;
  if (!key.empty()) by_key_[key] = id;
}

void IdempotencyIndex::erase(const std::string& id) {
  std::lock_guard lock(mutex_);
  for (auto* map : {&by_hash_, &by_key_})
    for (auto it = map->begin(); it != map->end();) it = it->second == id ? map->erase(it) : std::next(it);
}

void ServiceMetrics::reject(const std::string& reason) {
  std::lock_guard lock(mutex_);
  ++rejections_[reason];
}

void ServiceMetrics::observe_timings(const nlohmann::json& timings) {
  if (!timings.is_object()) return;
  std::lock_guard lock(mutex_);
  for (const char* stage : kStages) {
    const auto it = timings.find(stage);
    if (it == timings.end() || !it->is_number()) continue;
    const double seconds = it->get<double>();
    Histogram& h = stages_[stage];
    h.buckets.resize(std::size(kBuckets), 0);
    for (std::size_t i = 0; i < std::size(kBuckets); ++i)
      if (seconds <= kBuckets[i]) ++h.buckets[i];
    ++h.count;
    h.sum += seconds;
  }
}

std::string ServiceMetrics::prometheus(const std::vector<JobStatus>& jobs, std::size_t queued,
                                       std::size_t capacity, int uploads_in_flight) const {
  std::map<std::string, std::uint64_t> by_state;
  for (const JobState state :
       {JobState::queued, JobState::running, JobState::succeeded, JobState::failed, JobState::cancelled})
    by_state[std::string(job_state_name(state))] = 0;
  for (const JobStatus& job : jobs) ++by_state[std::string(job_state_name(job.state))];

  std::string out;
  out += "# HELP unfold_jobs Jobs known to this server, by state.\n# TYPE unfold_jobs gauge\n";
  for (const auto& [state, n] : by_state)
    out += "unfold_jobs{state=\"" + state + "\"} " + std::to_string(n) + "\n";
  out += "# HELP unfold_queue_depth Jobs waiting for a worker.\n# TYPE unfold_queue_depth gauge\n";
  out += "unfold_queue_depth " + std::to_string(queued) + "\n";
  out += "# HELP unfold_queue_capacity Jobs that may wait before 503.\n# TYPE unfold_queue_capacity gauge\n";
  out += "unfold_queue_capacity " + std::to_string(capacity) + "\n";
  out += "# HELP unfold_uploads_in_flight Request bodies being received now.\n";
  out += "# TYPE unfold_uploads_in_flight gauge\n";
  out += "unfold_uploads_in_flight " + std::to_string(uploads_in_flight) + "\n";
  out += "# HELP unfold_bytes_in_total Request body bytes received.\n# TYPE unfold_bytes_in_total counter\n";
  out += "unfold_bytes_in_total " + std::to_string(bytes_in_.load()) + "\n";
  out +=
      "# HELP unfold_bytes_out_total Result and metrics bytes sent.\n# TYPE unfold_bytes_out_total counter\n";
  out += "unfold_bytes_out_total " + std::to_string(bytes_out_.load()) + "\n";
  std::lock_guard lock(mutex_);
  out += "# HELP unfold_rejections_total Refused requests, by error code.\n";
  out += "# TYPE unfold_rejections_total counter\n";
  for (const auto& [reason, n] : rejections_)
    out += "unfold_rejections_total{reason=\"" + reason + "\"} " + std::to_string(n) + "\n";
  out += "# HELP unfold_stage_duration_seconds Seconds per pipeline stage of succeeded jobs.\n";
  out += "# TYPE unfold_stage_duration_seconds histogram\n";
  for (const auto& [stage, h] : stages_) {
    const std::string label = "stage=\"" + stage + "\"";
    for (std::size_t i = 0; i < std::size(kBuckets); ++i)
      out += "unfold_stage_duration_seconds_bucket{" + label + ",le=\"" + number(kBuckets[i]) + "\"} " +
             std::to_string(h.buckets[i]) + "\n";
    out +=
        "unfold_stage_duration_seconds_bucket{" + label + ",le=\"+Inf\"} " + std::to_string(h.count) + "\n";
    out += "unfold_stage_duration_seconds_sum{" + label + "} " + number(h.sum) + "\n";
    out += "unfold_stage_duration_seconds_count{" + label + "} " + std::to_string(h.count) + "\n";
  }
  return out;
}

}  // namespace unfold::server
