#include "client/progress.h"

#include <unistd.h>

#include <algorithm>
#include <numeric>

namespace unfold::cli {

ProgressLine::ProgressLine(bool enabled) : enabled_(enabled && isatty(STDERR_FILENO)) {}

ProgressLine::~ProgressLine() { finish(); }

void ProgressLine::update(std::string_view stage, double fraction) {
  if (!enabled_) return;
  constexpr int kWidth = 30;
  const int percent = static_cast<int>(std::clamp(fraction, 0.0, 1.0) * 100.0);
  const int filled = percent * kWidth / 100;
  std::string line = std::string(stage) + " [" + std::string(filled, '#') +
                     std::string(kWidth - filled, ' ') + "] " + std::to_string(percent) + "%";
  if (line == last_) return;
  std::fprintf(stderr, "\r%-60s", line.c_str());
  std::fflush(stderr);
  last_ = std::move(line);
}

void ProgressLine::finish() {
  if (!enabled_ || last_.empty()) return;
  std::fprintf(stderr, "\r%-60s\r", "");
  std::fflush(stderr);
  last_.clear();
}

BatchProgress::BatchProgress(bool enabled, std::size_t total) : line_(enabled), fractions_(total, 0.0) {}

std::string BatchProgress::label(std::size_t done, std::size_t total, std::string_view stage) {
  if (total <= 1) return std::string(stage);
  return std::to_string(done) + "/" + std::to_string(total) + " files  " + std::string(stage);
}

void BatchProgress::update(std::size_t index, std::string_view stage, double fraction) {
  std::lock_guard lock(mutex_);
  if (index < fractions_.size()) fractions_[index] = std::clamp(fraction, 0.0, 1.0);
  stage_ = stage;
  redraw();
}

void BatchProgress::file_done(std::size_t index) {
  std::lock_guard lock(mutex_);
  if (index < fractions_.size()) fractions_[index] = 1.0;
  ++done_;
  if (done_ < fractions_.size())
    redraw();
  else
    line_.finish();
}

void BatchProgress::print(std::FILE* stream, const std::string& text) {
  std::lock_guard lock(mutex_);
  line_.finish();
  std::fputs(text.c_str(), stream);
  std::fflush(stream);
  if (done_ < fractions_.size() && !stage_.empty()) redraw();
}

void BatchProgress::finish() {
  std::lock_guard lock(mutex_);
  line_.finish();
}

void BatchProgress::redraw() {
  if (fractions_.empty()) return;
  const double mean =
      std::accumulate(fractions_.begin(), fractions_.end(), 0.0) / static_cast<double>(fractions_.size());
  line_.update(label(done_, fractions_.size(), stage_), mean);
}

}  // namespace unfold::cli
