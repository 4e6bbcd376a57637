#pragma once
//! A one-line progress display on stderr, drawn only when stderr is a terminal.

#include <string>
#include <string_view>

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

}  // namespace unfold::cli
