// Step-response metrics of a recorded signal: what an experimenter reads off a plot.
#pragma once

#include <span>

namespace maglev::review {

/// Figures of one reference step from `initial` to `target`, measured on samples taken at
/// times t_s (ascending) from the step instant on. Times are relative to the step [s];
/// overshoot is the peak excursion beyond the target as a fraction of the step size
/// (0 if none); settling time is the last instant the response was outside the band
/// (± band_fraction of the step size around the target) — NaN if it never settled
/// within the samples. Steady-state error is the mean error over the final
/// `final_window_s`, with its standard deviation.
struct StepMetrics {
  double step_size = 0.0;
  double rise_time_s = 0.0;      // 10 % → 90 % of the step
  double settling_time_s = 0.0;  // into the band for good
  double overshoot_fraction = 0.0;
  double peak_time_s = 0.0;
  double steady_state_error = 0.0;
  double steady_state_std = 0.0;
  bool settled = false;
};

StepMetrics analyse_step(std::span<const double> t_s, std::span<const double> y, double initial,
                         double target, double band_fraction = 0.02, double final_window_s = 0.1);

}  // namespace maglev::review
