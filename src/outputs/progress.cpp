#include "fss/outputs/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

#include <fmt/format.h>

namespace fss {

namespace {
constexpr int kWidth = 30;
}

ProgressBar::ProgressBar(std::string label, std::size_t total, bool enabled)
    : label_(std::move(label)), total_(total ? total : 1),
      tty_(enabled && isatty(STDERR_FILENO) == 1) {
  if (tty_) draw(0);
}

ProgressBar::~ProgressBar() { finish(); }

void ProgressBar::advance(std::size_t n) {
  std::size_t done = done_.fetch_add(n) + n;
  if (tty_) draw(done);
}

void ProgressBar::set_label(std::string label) {
  {
    std::lock_guard lock(mutex_);
    if (label == label_) return;
    label_ = std::move(label);
  }
  if (tty_) draw(done_.load(), true);
}

void ProgressBar::draw(std::size_t done, bool force) {
  std::lock_guard lock(mutex_);
  if (finished_) return;
  int permille = static_cast<int>(1000 * std::min(done, total_) / total_);
  // Workers race to draw: a count older than the one drawn is dropped, so the bar never goes
  // back; redraws come every half per cent.
  if (!force && (permille <= last_permille_ || (permille / 5 == last_permille_ / 5 && permille != 1000)))
    return;
  last_permille_ = permille;
  std::string bar(static_cast<std::size_t>(permille * kWidth / 1000), '#');
  bar.resize(kWidth, '.');
  std::string line = fmt::format("{} [{}] {:5.1f}%", label_, bar, permille / 10.0);
  // Spaces over the rest of a longer line drawn before (a shorter label after set_label).
  drawn_width_ = std::max(drawn_width_, line.size());
  line.resize(drawn_width_, ' ');
  std::fprintf(stderr, "\r%s", line.c_str());
  std::fflush(stderr);
}

void ProgressBar::finish() {
  std::lock_guard lock(mutex_);
  if (finished_) return;
  finished_ = true;
  if (tty_) {
    std::string line = fmt::format("{} [{}] done", label_, std::string(kWidth, '#'));
    line.resize(std::max(drawn_width_, line.size()), ' ');
    std::fprintf(stderr, "\r%s\n", line.c_str());
    std::fflush(stderr);
  }
}

}  // namespace fss
