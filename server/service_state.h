#pragma once
//! The state the routes share beyond the queue and the store: readiness, the upload gate, the idempotency
//! index, and the counters behind GET /metrics. One instance per Server, owned by it (no globals).

#include <atomic>
#include <cstdint>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "job_queue.h"

namespace unfold::server {

//! Content hashes and Idempotency-Key values, each mapped to the job it created.
class IdempotencyIndex {
 public:
  std::optional<std::string> find_hash(const std::string& hash) const;
  std::optional<std::string> find_key(const std::string& key) const;
  //! Records a job's hash and (when non-empty) key; later jobs with the same ones replace it.
  void insert(const std::string& id, const std::string& hash, const std::string& key);
  //! Forgets every entry that names `id`.
  void erase(const std::string& id);

 private:
  mutable std::mutex mutex_;
  std::map<std::string, std::string> by_hash_;
  std::map<std::string, std::string> by_key_;
};

//! Counters and histograms for the Prometheus endpoint; thread-safe.
class ServiceMetrics {
 public:
  void add_bytes_in(std::uint64_t n) { bytes_in_ += n; }
  void add_bytes_out(std::uint64_t n) { bytes_out_ += n; }
  //! A refused request, by its error code (queue_full, too_large, unauthorized, ...).
  void reject(const std::string& reason);
  //! The per-stage seconds of a finished job's metrics ("timings" of metrics.schema.json).
  void observe_timings(const nlohmann::json& timings);

  //! The Prometheus text exposition (format 0.0.4) of these counters plus the jobs by state and the queue.
  std::string prometheus(const std::vector<JobStatus>& jobs, std::size_t queued, std::size_t capacity,
                         int uploads_in_flight) const;

 private:
  struct Histogram {
    std::vector<std::uint64_t> buckets;  //!< cumulative counts per kBuckets bound
    std::uint64_t count = 0;
    double sum = 0.0;
  };
  std::atomic<std::uint64_t> bytes_in_{0};
  std::atomic<std::uint64_t> bytes_out_{0};
  mutable std::mutex mutex_;
  std::map<std::string, std::uint64_t> rejections_;
  std::map<std::string, Histogram> stages_;
};

struct ServiceState {
  std::atomic<bool> ready{false};         //!< false while loading the data dir and once shutting down
  std::atomic<int> uploads_in_flight{0};  //!< bodies being received now
  IdempotencyIndex idempotency;
  //! Held from the idempotency lookup of a POST until its job is stored, queued and indexed, so that two
  //! identical requests at once still make one job (the body is read before, outside it).
  std::mutex admission;
  ServiceMetrics metrics;
};

}  // namespace unfold::server
