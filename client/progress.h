#pragma once
//! A one-line progress display on stderr, drawn only when stderr is a terminal, and its thread-safe batch
//! form ("2/5 files  unfold [####    ] 47%") shared by the threads of a multi-file run.

#include <cstddef>
#include <cstdio>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

namespace unfold::cli {

class ProgressLine {
 public:
  explicit ProgressLine(bool enabled);
  ~ProgressLine();
  //! Redraws "stage [####    ] 42%" when something changed.
  void update(std::string_view stage, double fraction);
  //! Clears the line (before printing the final message or an error).
  void finish();

 private:
  bool enabled_;
  std::string last_;
};

//! Progress over `total` files: the bar is the mean progress of all files, the label counts finished files
//! and names the stage last reported. With one file it looks exactly like ProgressLine. Every member may be
//! called from any thread.
class BatchProgress {
 public:
  BatchProgress(bool enabled, std::size_t total);
  //! File `index` reached `stage` at `fraction` of its own work.
  void update(std::size_t index, std::string_view stage, double fraction);
  //! File `index` ended (either way).
  void file_done(std::size_t index);
  //! Prints `text` (a whole line, newline included) to `stream` without mangling the progress line.
  void print(std::FILE* stream, const std::string& text);
  //! Clears the progress line for good.
  void finish();

  //! The label for `done` of `total` files at `stage` ("stage" alone when total is 1); for tests.
  static std::string label(std::size_t done, std::size_t total, std::string_view stage);

 private:
  void redraw();  // with mutex_ held

  std::mutex mutex_;
  ProgressLine line_;
  std::vector<double> fractions_;
  std::size_t done_ = 0;
  std::string stage_;
};

}  // namespace unfold::cli
