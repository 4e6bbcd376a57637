#pragma once
//! The spool on disk: one folder per job, named by its id, holding input.bin, options.json, status.json,
//! request.json, result.glb (result.gltf for the gltf format) and metrics.json. Paths are only ever built
//! from a validated id, never from other client input. Files are written to a temporary name and renamed into
//! place, so a reader sees either the whole file or none.

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "common/result.h"

namespace unfold::server {

//! 128 random bits from std::random_device, as 32 lowercase hex digits.
std::string new_job_id();

//! True for exactly [0-9a-f]{32}.
bool is_valid_job_id(std::string_view id);

struct StoredResult {
  std::string name;  //!< "result.glb" or "result.gltf"
  std::string bytes;
};

class JobStore {
 public:
  //! Creates the data directory when missing; internal error when it cannot.
  static Result<JobStore> open(const std::filesystem::path& root);

  const std::filesystem::path& root() const { return root_; }

  //! Creates the job's folder with its input, options and first status. Fails (internal) when the folder
  //! exists already or a write fails; a failed create leaves nothing behind.
  Status create(std::string_view id, std::span<const std::uint8_t> input, const nlohmann::json& options,
                const nlohmann::json& status) const;
  //! The same, plus request.json (what identifies the request: its content hash and Idempotency-Key).
  Status create(std::string_view id, std::span<const std::uint8_t> input, const nlohmann::json& options,
                const nlohmann::json& status, const nlohmann::json& request) const;
  //! The ids of every job folder in the data directory, sorted; other entries are ignored.
  std::vector<std::string> job_ids() const;
  //! Removes the job's folder (used when a job is refused after create()).
  void remove(std::string_view id) const;

  Status write_status(std::string_view id, const nlohmann::json& status) const;
  //! Writes metrics.json, then the result under `result_name` ("result.glb" or "result.gltf").
  Status write_result(std::string_view id, std::string_view result_name, std::span<const std::uint8_t> output,
                      const nlohmann::json& metrics) const;

  Result<std::vector<std::uint8_t>> read_input(std::string_view id) const;
  //! The result file, whichever of result.glb and result.gltf exists.
  Result<StoredResult> read_result(std::string_view id) const;
  Result<nlohmann::json> read_metrics(std::string_view id) const;
  Result<nlohmann::json> read_status(std::string_view id) const;
  Result<nlohmann::json> read_options(std::string_view id) const;
  Result<nlohmann::json> read_request(std::string_view id) const;

 private:
  explicit JobStore(std::filesystem::path root) : root_(std::move(root)) {}
  Result<std::filesystem::path> job_dir(std::string_view id) const;

  std::filesystem::path root_;
};

}  // namespace unfold::server
