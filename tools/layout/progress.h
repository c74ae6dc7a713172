// A progress bar with an ETA for long runs, on a terminal or in a log.
#pragma once

#include <chrono>
#include <cstdio>
#include <string>

namespace maglev::layout_tool {

/// Draws "[#####.....]  47 %  296/630 runs  elapsed 0:41  ETA 0:46" on a stream. On a terminal it
/// redraws one line in place (at most 5 times a second); in a log (not a TTY) it prints a line at
/// every tenth of the work, so a CI log stays short. The ETA is elapsed × remaining / done, the
/// work being counted in GA generations (every run has the same budget).
class ProgressBar {
 public:
  ProgressBar(std::FILE* stream, long total_work, std::string unit_label);
  /// Shows `done` units of work, with `runs_done` finished runs of `runs_total`.
  void update(long done, int runs_done, int runs_total);
  /// Final line (always printed), with the total elapsed time.
  void finish(int runs_total);
  double elapsed_s() const;

 private:
  std::FILE* stream_;
  long total_;
  std::string label_;
  bool terminal_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_{};
  int last_decile_ = -1;
};

/// "m:ss" (or "h:mm:ss").
std::string clock_text(double seconds);

}  // namespace maglev::layout_tool
