#include "tools/layout/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>

namespace maglev::layout_tool {

std::string clock_text(double seconds) {
  const long s = std::lround(std::max(seconds, 0.0));
  char text[32];
  if (s >= 3600) {
    std::snprintf(text, sizeof text, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  } else {
    std::snprintf(text, sizeof text, "%ld:%02ld", s / 60, s % 60);
  }
  return text;
}

ProgressBar::ProgressBar(std::FILE* stream, long total_work, std::string unit_label)
    : stream_(stream),
      total_(std::max(total_work, 1L)),
      label_(std::move(unit_label)),
      terminal_(::isatty(::fileno(stream)) != 0),
      start_(std::chrono::steady_clock::now()) {}

double ProgressBar::elapsed_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void ProgressBar::update(long done, int runs_done, int runs_total) {
  const auto now = std::chrono::steady_clock::now();
  const double fraction = std::clamp(static_cast<double>(done) / total_, 0.0, 1.0);
  const int decile = static_cast<int>(fraction * 10.0);
  if (terminal_) {
    if (now - last_draw_ < std::chrono::milliseconds(200)) return;
  } else if (decile == last_decile_) {
    return;
  }
  last_draw_ = now;
  last_decile_ = decile;
  const double elapsed = elapsed_s();
  const std::string eta =
      done > 0 ? clock_text(elapsed * (1.0 - fraction) / fraction) : std::string("?");
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(fraction * kWidth);
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.append(static_cast<std::size_t>(kWidth - filled), '.');
  std::fprintf(stream_, "%s[%s] %3d %%  %d/%d %s  elapsed %s  ETA %s%s", terminal_ ? "\r" : "",
               bar.c_str(), static_cast<int>(fraction * 100.0), runs_done, runs_total,
               label_.c_str(), clock_text(elapsed).c_str(), eta.c_str(), terminal_ ? "" : "\n");
  std::fflush(stream_);
}

void ProgressBar::finish(int runs_total) {
  last_draw_ = {};
  last_decile_ = -1;
  const double elapsed = elapsed_s();
  std::string bar(30, '#');
  std::fprintf(stream_, "%s[%s] 100 %%  %d/%d %s  elapsed %s\n", terminal_ ? "\r" : "", bar.c_str(),
               runs_total, runs_total, label_.c_str(), clock_text(elapsed).c_str());
  std::fflush(stream_);
}

}  // namespace maglev::layout_tool
