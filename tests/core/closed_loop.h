#pragma once

// Test harness: the plant/controller loop of DESIGN.md "Time and the loop", in one process.
// At tick k the plant is sampled (y_k, r_k and u_k = the voltage it applies over [t_k, t_k+Ts)),
// every controller runs track(s_k) then step(s_k), the plant advances under u_k, and the active
// controller's answer to sample k becomes u_{k+1}: the one-sample computational delay.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <vector>

#include "core/ball/ball_plant.h"
#include "core/controller.h"

namespace maglev::core::testing {

struct Trace {
  std::vector<double> t_s, gap_m, reference_m, applied_voltage_v, coil_current_a;
};

class ClosedLoop {
 public:
  ClosedLoop(BallPlant& plant, double sample_period_s, double initial_voltage_v)
      : plant_(plant), sample_period_s_(sample_period_s), applied_v_(initial_voltage_v) {}

  /// Runs `ticks` ticks; controllers[active] drives the plant, the others run in shadow. A run
  /// that changes `active` is a switch at its first tick N: from tick N the plant applies the new
  /// controller's answer to sample N−1, as the plant does for a switch directive. When call_track
  /// is false, track() is skipped (to show what it is for).
  void run(int ticks, const std::function<double(double)>& reference_m,
           const std::vector<Controller*>& controllers, std::size_t active,
           bool call_track = true) {
    if (last_command_v_.size() == controllers.size()) applied_v_ = last_command_v_[active];
    last_command_v_.assign(controllers.size(), 0.0);
    std::array<double, 1> command{0.0};
    for (int n = 0; n < ticks; ++n) {
      PlantSignals s;
      plant_.measure(s);
      s.seq = seq_;
      s.t_s = static_cast<double>(seq_) * sample_period_s_;
      s.reference_m[0] = reference_m(s.t_s);
      s.applied_voltage_v[0] = applied_v_;
      trace.t_s.push_back(s.t_s);
      trace.gap_m.push_back(s.gap_m[0]);
      trace.reference_m.push_back(s.reference_m[0]);
      trace.applied_voltage_v.push_back(applied_v_);
      trace.coil_current_a.push_back(s.coil_current_a[0]);
      for (std::size_t c = 0; c < controllers.size(); ++c) {
        if (call_track) controllers[c]->track(s);
        controllers[c]->step(s, command);
        last_command_v_[c] = command[0];
      }
      const std::array<double, 1> applied{applied_v_};
      plant_.advance(applied, sample_period_s_);
      min_gap_m = std::min(min_gap_m, plant_.state().gap_m);
      applied_v_ = last_command_v_[active];
      ++seq_;
    }
  }

  double applied_voltage_v() const { return applied_v_; }

  Trace trace;
  double min_gap_m = 1.0;

 private:
  BallPlant& plant_;
  double sample_period_s_;
  double applied_v_;
  std::uint64_t seq_ = 0;
  std::vector<double> last_command_v_;
};

struct StepMetrics {
  double settling_time_s;  ///< last exit from the ±2 % band (of the step size), after the step
  double overshoot_ratio;  ///< peak beyond the final reference, over the step size
  double final_error_m;    ///< |y − r| at the end of the trace
};

inline StepMetrics step_metrics(const Trace& trace, double step_time_s, double initial_m,
                                double final_m) {
  const double step_m = final_m - initial_m;
  const double band_m = 0.02 * std::abs(step_m);
  double last_outside_s = step_time_s;
  double overshoot_m = 0.0;
  for (std::size_t j = 0; j < trace.t_s.size(); ++j) {
    if (trace.t_s[j] < step_time_s) continue;
    if (std::abs(trace.gap_m[j] - final_m) > band_m) last_outside_s = trace.t_s[j];
    overshoot_m = std::max(overshoot_m, (trace.gap_m[j] - final_m) * (step_m > 0 ? 1.0 : -1.0));
  }
  return {last_outside_s - step_time_s, overshoot_m / std::abs(step_m),
          std::abs(trace.gap_m.back() - final_m)};
}

}  // namespace maglev::core::testing
