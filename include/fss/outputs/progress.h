#pragma once
// A one-line progress bar on stderr, drawn only when stderr is a terminal. Thread-safe:
// workers call advance() from any thread. The one progress bar of the project (fss render
// --technique reference, eval, fis fit, bench).
#include <atomic>
#include <cstddef>
#include <mutex>
#include <string>

namespace fss {

class ProgressBar {
 public:
  // `enabled` false draws nothing, as on a stream that is not a terminal.
  ProgressBar(std::string label, std::size_t total, bool enabled = true);
  ~ProgressBar();  // finishes the line
  void advance(std::size_t n = 1);
  // Replaces the label (e.g. the item being worked on) and redraws.
  void set_label(std::string label);
  void finish();

 private:
  void draw(std::size_t done, bool force = false);
  std::string label_;
  std::size_t total_;
  std::atomic<std::size_t> done_{0};
  std::mutex mutex_;
  int last_permille_ = -1;
  std::size_t drawn_width_ = 0;  // the longest line drawn, blanked by shorter ones
  bool tty_ = false;
  bool finished_ = false;
};

}  // namespace fss
