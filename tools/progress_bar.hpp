#pragma once
// A progress bar on stderr when it is a terminal (nothing otherwise), redrawn at most
// every percent.
#include <unistd.h>

#include <cstdio>
#include <string>

namespace vimu::tools {

class ProgressBar {
 public:
  explicit ProgressBar(std::string label) : label_(std::move(label)), enabled_(isatty(STDERR_FILENO) != 0) {}
  ~ProgressBar() { finish(); }
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  void update(double fraction) {
    if (!enabled_) return;
    const int percent = fraction <= 0 ? 0 : fraction >= 1 ? 100 : static_cast<int>(fraction * 100);
    if (percent == shown_) return;
    shown_ = percent;
    constexpr int kWidth = 30;
    const int filled = percent * kWidth / 100;
    std::fprintf(stderr, "\r%s [%s%s] %3d %%", label_.c_str(), std::string(static_cast<std::size_t>(filled), '#').c_str(),
                 std::string(static_cast<std::size_t>(kWidth - filled), ' ').c_str(), percent);
    std::fflush(stderr);
  }
  void finish() {
    if (enabled_ && shown_ >= 0) {
      update(1.0);
      std::fprintf(stderr, "\n");
    }
    shown_ = -1;
    enabled_ = false;
  }

 private:
  std::string label_;
  bool enabled_;
  int shown_ = -1;
};

}  // namespace vimu::tools
