#include "client/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace unfold::cli {

ProgressLine::ProgressLine(bool enabled) : enabled_(enabled && isatty(STDERR_FILENO)) {}

ProgressLine::~ProgressLine() { finish(); }

void ProgressLine::update(std::string_view stage, double fraction) {
  if (!enabled_) return;
  constexpr int kWidth = 30;
  const int percent = static_cast<int>(std::clamp(fraction, 0.0, 1.0) * 100.0);
  const int filled = percent * kWidth / 100;
  std::string line = std::string(stage) + " [" + std::string(filled, '#') + std::string(kWidth - filled, ' ') +
                     "] " + std::to_string(percent) + "%";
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

}  // namespace unfold::cli
