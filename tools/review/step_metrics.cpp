#include "tools/review/step_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace maglev::review {

StepMetrics analyse_step(std::span<const double> t_s, std::span<const double> y, double initial,
                         double target, double band_fraction, double final_window_s) {
  if (t_s.size() != y.size() || t_s.size() < 2) {
    throw std::invalid_argument("analyse_step: need at least two samples of equal-length t and y");
  }
  StepMetrics m;
  m.step_size = target - initial;
  if (m.step_size == 0.0) throw std::invalid_argument("analyse_step: step size is zero");
  const double direction = m.step_size > 0 ? 1.0 : -1.0;
  const double t0 = t_s.front();
  const double band = std::abs(m.step_size) * band_fraction;

  double t10 = std::numeric_limits<double>::quiet_NaN(), t90 = t10;
  double peak = 0.0;
  std::size_t last_outside = 0;
  bool ever_outside = false;
  for (std::size_t i = 0; i < y.size(); ++i) {
    const double progress = (y[i] - initial) / m.step_size;  // 0 → 1
    if (std::isnan(t10) && progress >= 0.1) t10 = t_s[i] - t0;
    if (std::isnan(t90) && progress >= 0.9) t90 = t_s[i] - t0;
    const double beyond = direction * (y[i] - target);
    if (beyond > peak) {
      peak = beyond;
      m.peak_time_s = t_s[i] - t0;
    }
    if (std::abs(y[i] - target) > band) {
      last_outside = i;
      ever_outside = true;
    }
  }
  m.rise_time_s = t90 - t10;
  m.overshoot_fraction = peak / std::abs(m.step_size);
  m.settled = !ever_outside || last_outside + 1 < y.size();
  if (!m.settled) {
    m.settling_time_s = std::numeric_limits<double>::quiet_NaN();
  } else {
    m.settling_time_s = ever_outside ? t_s[last_outside + 1] - t0 : 0.0;
  }
  const double t_end = t_s.back();
  double sum = 0.0, sum_sq = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    if (t_s[i] < t_end - final_window_s) continue;
    const double e = y[i] - target;
    sum += e;
    sum_sq += e * e;
    ++n;
  }
  m.steady_state_error = sum / static_cast<double>(n);
  m.steady_state_std = std::sqrt(
      std::max(0.0, sum_sq / static_cast<double>(n) - m.steady_state_error * m.steady_state_error));
  return m;
}

}  // namespace maglev::review
