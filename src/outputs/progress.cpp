#include "fss/outputs/progress.h"

#include <unistd.h>

#include <cstdio>

namespace fss {

ProgressBar::ProgressBar(std::string label, std::size_t total)
    : label_(std::move(label)), total_(total ? total : 1), tty_(isatty(STDERR_FILENO) == 1) {
  if (tty_) draw(0);
}

ProgressBar::~ProgressBar() { finish(); }

void ProgressBar::advance(std::size_t n) {
  std::size_t done = done_.fetch_add(n) + n;
  if (tty_) draw(done);
}

void ProgressBar::draw(std::size_t done) {
  std::lock_guard lock(mutex_);
  if (finished_) return;
  int permille = static_cast<int>(1000 * std::min(done, total_) / total_);
  if (permille / 5 == last_permille_ / 5 && permille != 1000) return;
  last_permille_ = permille;
  constexpr int width = 30;
  int fill = permille * width / 1000;
  std::string bar(static_cast<std::size_t>(fill), '#');
  bar.resize(width, '.');
  std::fprintf(stderr, "\r%s [%s] %5.1f%%", label_.c_str(), bar.c_str(), permille / 10.0);
  std::fflush(stderr);
}

void ProgressBar::finish() {
  std::lock_guard lock(mutex_);
  if (finished_) return;
  finished_ = true;
  if (tty_) {
    std::fprintf(stderr, "\r%s [%s] done  \n", label_.c_str(), std::string(30, '#').c_str());
    std::fflush(stderr);
  }
}

}  // namespace fss
