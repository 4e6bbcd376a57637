#include "client/batch.h"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <thread>

#include "client/progress.h"

namespace unfold::cli {
namespace {

namespace fs = std::filesystem;

std::string result_extension(const Command& command) {
  auto it = command.options.find("format");
  return it != command.options.end() && it->second == "gltf" ? ".gltf" : ".glb";
}

Status make_parent(const std::string& file) {
  if (file.empty()) return {};
  const fs::path parent = fs::path(file).parent_path();
  if (parent.empty()) return {};
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec)
    return fail(Errc::invalid_argument, "cannot create directory '" + parent.string() + "': " + ec.message());
  return {};
}

}  // namespace

Result<std::vector<FileJob>> plan_files(const Command& command) {
  const bool batch = command.inputs.size() > 1;
  std::vector<FileJob> files;
  std::map<std::string, std::string> by_stem;
  for (std::size_t i = 0; i < command.inputs.size(); ++i) {
    const std::string& input = command.inputs[i];
    const std::string stem = fs::path(input).stem().string();
    if (stem.empty()) return fail(Errc::invalid_argument, "input '" + input + "' has no file name");
    if (batch) {
      auto [it, fresh] = by_stem.emplace(stem, input);
      if (!fresh)
        return fail(Errc::invalid_argument, "inputs '" + it->second + "' and '" + input +
                                                "' would both write '" + stem + result_extension(command) +
                                                "'");
    }
    FileJob file{i, input, command.output, command.metrics};
    if (batch) {
      file.output = (fs::path(command.output) / (stem + result_extension(command))).string();
      if (!command.metrics.empty())
        file.metrics = (fs::path(command.metrics) / (stem + ".metrics.json")).string();
    }
    if (!command.metrics_dir.empty())
      file.metrics = (fs::path(command.metrics_dir) / (stem + ".metrics.json")).string();
    files.push_back(std::move(file));
  }
  return files;
}

Status make_output_directories(const std::vector<FileJob>& files) {
  for (const FileJob& file : files) {
    UNFOLD_RETURN_IF_ERROR(make_parent(file.output));
    UNFOLD_RETURN_IF_ERROR(make_parent(file.metrics));
  }
  return {};
}

nlohmann::ordered_json outcome_json(const FileJob& file, const FileOutcome& outcome, bool with_job_id) {
  nlohmann::ordered_json line = {{"input", file.input}, {"output", file.output}};
  if (!file.metrics.empty()) line["metrics"] = file.metrics;
  if (with_job_id)
    line["job"] = outcome.job_id.empty() ? nlohmann::ordered_json() : nlohmann::ordered_json(outcome.job_id);
  line["state"] = outcome.state;
  if (!outcome.succeeded())
    line["error"] = {{"code", outcome.error_code}, {"message", outcome.error_message}};
  if (!outcome.summary.is_null()) line["summary"] = nlohmann::ordered_json::parse(outcome.summary.dump());
  return line;
}

std::string failure_line(const FileJob& file, const FileOutcome& outcome) {
  return file.input + ": " + outcome.error_message;
}

std::vector<FileOutcome> run_batch(const std::vector<FileJob>& files, int jobs,
                                   const std::function<FileOutcome(const FileJob&)>& work,
                                   const std::function<void(const FileJob&, const FileOutcome&)>& done) {
  std::vector<FileOutcome> outcomes(files.size());
  if (files.empty()) return outcomes;
  std::atomic<std::size_t> next{0};
  std::mutex done_mutex;
  auto worker = [&] {
    for (std::size_t i = next++; i < files.size(); i = next++) {
      outcomes[i] = work(files[i]);
      std::lock_guard lock(done_mutex);
      if (done) done(files[i], outcomes[i]);
    }
  };
  const std::size_t threads =
      std::clamp<std::size_t>(static_cast<std::size_t>(std::max(jobs, 1)), 1, files.size());
  if (threads <= 1) {
    worker();
    return outcomes;
  }
  std::vector<std::jthread> pool;
  for (std::size_t t = 0; t < threads; ++t) pool.emplace_back(worker);
  pool.clear();  // joins
  return outcomes;
}

int run_files(const Command& command, const FileWork& work) {
  auto files = plan_files(command);
  if (!files) {
    std::fprintf(stderr, "unfold: %s\n", files.error().message.c_str());
    return 2;
  }
  if (auto made = make_output_directories(*files); !made) {
    std::fprintf(stderr, "unfold: %s\n", made.error().message.c_str());
    return 1;
  }
  BatchProgress progress(!command.quiet, files->size());
  bool all_succeeded = true;
  run_batch(
      *files, command.jobs,
      [&](const FileJob& file) {
        return work(file, [&progress, &file](std::string_view stage, double fraction) {
          progress.update(file.index, stage, fraction);
        });
      },
      [&](const FileJob& file, const FileOutcome& outcome) {
        progress.file_done(file.index);
        if (command.json)
          progress.print(stdout, outcome_json(file, outcome, command.mode == Mode::submit).dump() + "\n");
        if (!outcome.succeeded()) {
          all_succeeded = false;
          progress.print(stderr, "unfold: " + failure_line(file, outcome) + "\n");
        }
      });
  progress.finish();
  return all_succeeded ? 0 : 1;
}

}  // namespace unfold::cli
