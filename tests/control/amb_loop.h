#pragma once

// Test harness: the plant/controller loop of DESIGN.md on an AmbRotorPlant with 1 or 2 channels.
// At tick k the plant is sampled, every controller runs track(s_k) then step(s_k), the plant
// advances under u_k, and the active controller's answer becomes u_{k+1} (one-sample delay).

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstdint>
#include <functional>
#include <numbers>
#include <vector>

#include "core/controller.h"
#include "core/derivative_filter.h"
#include "core/rigid_plants/amb_rotor.h"

namespace maglev::core::testing {

class AmbLoop {
 public:
  AmbLoop(AmbRotorPlant& plant, double sample_period_s)
      : plant_(plant), sample_period_s_(sample_period_s) {}

  /// Runs `ticks` ticks with controllers[active] driving; `observe` sees every sample.
  void run(int ticks, const std::vector<Controller*>& controllers, std::size_t active,
           const std::function<void(const PlantSignals&)>& observe = {}) {
    std::vector<std::array<double, kMaxChannels>> commands(controllers.size());
    for (int n = 0; n < ticks; ++n) {
      PlantSignals s;
      plant_.measure(s);
      s.seq = seq_;
      for (int c = 0; c < plant_.channel_count(); ++c) {
        s.reference_m[c] = reference_m ? reference_m(s.t_s) : plant_.parameters().nominal_gap_m;
        s.applied_voltage_v[c] = applied_v_[c];
      }
      if (observe) observe(s);
      for (std::size_t i = 0; i < controllers.size(); ++i) {
        commands[i].fill(0.0);
        controllers[i]->track(s);
        controllers[i]->step(s, commands[i]);
      }
      plant_.advance(applied_v_, sample_period_s_);
      max_radius_m = std::max(
          max_radius_m, std::hypot(plant_.state().position_m[0], plant_.state().position_m[1]));
      for (int c = 0; c < plant_.channel_count(); ++c) applied_v_[c] = commands[active][c];
      ++seq_;
    }
  }

  const std::array<double, kMaxChannels>& applied_v() const { return applied_v_; }
  /// Gap reference of every channel as a function of plant time; empty: the nominal gap.
  std::function<double(double)> reference_m;
  double max_radius_m = 0.0;

 private:
  AmbRotorPlant& plant_;
  double sample_period_s_;
  std::array<double, kMaxChannels> applied_v_{};
  std::uint64_t seq_ = 0;
};

/// Amplitude of the e^{jωt} component of a sampled complex signal over an integer number of
/// periods (rectangle rule on uniform samples; exact for a pure sinusoid of that frequency when
/// the window holds whole periods): |(1/N)·Σ z_k·e^{−jωt_k}|.
inline double harmonic_amplitude(const std::vector<std::complex<double>>& z,
                                 const std::vector<double>& t_s, double omega_rad_s) {
  std::complex<double> sum = 0.0;
  for (std::size_t k = 0; k < z.size(); ++k) {
    sum += z[k] * std::exp(std::complex<double>(0.0, -omega_rad_s * t_s[k]));
  }
  return std::abs(sum) / static_cast<double>(z.size());
}

/// Per-axis PID on the gap, the form of the generic `pid` controller that the fallback uses:
/// command = bias + kp·(gap − r) + ki·∫(gap − r)dt + kd·v, v a Tustin dirty derivative of the gap
/// (τ = derivative_time_constant_s), integrator forward Euler. With a current amplifier of
/// transconductance G the current is G·command. track() back-calculates the integrator.
class GapPid final : public Controller {
 public:
  struct Gains {
    double kp_v_per_m = 0.0;
    double ki_v_per_m_s = 0.0;
    double kd_v_s_per_m = 0.0;
    double bias_v = 0.0;
    double derivative_time_constant_s = 1.0 / 3000.0;
  };
  GapPid(const Gains& gains, int channels, double sample_period_s)
      : gains_(gains),
        channels_(channels),
        ts_(sample_period_s),
        filters_{DerivativeFilter(gains.derivative_time_constant_s, sample_period_s),
                 DerivativeFilter(gains.derivative_time_constant_s, sample_period_s)} {}
  std::string_view kind() const override { return "pid"; }
  int channel_count() const override { return channels_; }
  double sample_period_s() const override { return ts_; }
  const VoltageLimits& voltage_limits() const override { return limits_; }
  void reset() override {
    integral_ = {};
    for (auto& f : filters_) f.reset();
  }
  void step(const PlantSignals& s, std::span<double> voltage_v) override {
    for (int c = 0; c < channels_; ++c) {
      const double error_m = s.gap_m[c] - s.reference_m[c];
      const double v = filters_[c].update(s.gap_m[c]);
      const double u = gains_.bias_v + gains_.kp_v_per_m * error_m +
                       gains_.ki_v_per_m_s * integral_[c] + gains_.kd_v_s_per_m * v;
      voltage_v[c] = limits_.clamp(u);
      integral_[c] += ts_ * error_m;
    }
  }
  void track(const PlantSignals&) override {}

 private:
  Gains gains_;
  int channels_;
  double ts_;
  VoltageLimits limits_{};
  std::array<double, 2> integral_{};
  std::array<DerivativeFilter, 2> filters_;
};

}  // namespace maglev::core::testing
