#pragma once
// A one-line progress bar on stderr, drawn only when stderr is a terminal. Thread-safe:
// workers call advance() from any thread.
#include <atomic>
#include <cstddef>
#include <mutex>
#include <string>

namespace fss {

class ProgressBar {
 public:
  ProgressBar(std::string label, std::size_t total);
  ~ProgressBar();  // finishes the line
  void advance(std::size_t n = 1);
  void finish();

 private:
  void draw(std::size_t done);
  std::string label_;
  std::size_t total_;
  std::atomic<std::size_t> done_{0};
  std::mutex mutex_;
  int last_permille_ = -1;
  bool tty_ = false;
  bool finished_ = false;
};

}  // namespace fss
