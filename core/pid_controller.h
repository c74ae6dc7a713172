#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string_view>

#include "core/controller.h"
#include "core/derivative_filter.h"
#include "core/signals.h"

namespace maglev::core {

/// Gains of one PID channel on the gap error e = y − r [m], output in volts. Positive gains are
/// the magnet's sign: a body falling away (gap above the reference) needs more current, so more
/// voltage (the magnet pulls up; more current → smaller gap).
struct PidGains {
  double kp_v_per_m = 0.0;    ///< Kp on e = y − r [V/m]
  double ki_v_per_m_s = 0.0;  ///< Ki on ∫e dt [V/(m·s)]
  double kd_v_s_per_m = 0.0;  ///< Kd on the filtered dy/dt [V·s/m]
};

/// Configuration of PidController; SI units throughout. Only the first channel_count entries of
/// the per-channel arrays are used.
struct PidControllerConfig {
  double sample_period_s = 1e-4;
  int channel_count = 1;
  std::array<PidGains, kMaxChannels> gains{};
  std::array<double, kMaxChannels> bias_v{};         ///< u_bias, e.g. the equilibrium voltage [V]
  double derivative_time_constant_s = 1.0 / 3000.0;  ///< τ of the derivative filter, ≥ Ts
  /// Kt of back-calculation anti-windup [1/s]: the integrator is pulled towards the clamped
  /// output at rate Kt·(u_clamped − u_unclamped). 0 disables it; at most 1/Ts (full correction
  /// within one sample; more would overshoot and oscillate).
  double anti_windup_gain_per_s = 0.0;
  VoltageLimits voltage_limits{};

  /// Throws std::invalid_argument naming the offending field.
  void validate() const;
};

/// Decentralised parallel-form PID, one independent loop per gap channel:
/// u_k = u_bias + Kp·e_k + I_k + Kd·v_k, e = y − r (gap minus reference, so positive gains push
/// current up when the body falls away), v_k a Tustin dirty derivative of the measurement y (not
/// of e, so a reference step gives no derivative kick), and the integral term I [V] advanced by
/// forward Euler, I_{k+1} = I_k + Ts·Ki·e_k + Ts·Kt·(u_k − ũ_k) with ũ the unclamped output:
/// back-calculation anti-windup, which stops the integrator from charging while the output sits
/// on a limit. Keeping I in volts (not ∫e) lets track() set the output directly and keeps the law
/// well defined for Ki = 0. track(s_k) makes the previous output equal the applied voltage when
/// they differ (a standby controller, or a plant that applied something else): it solves for the
/// I_{k−1} that would have produced u_k from the stored e_{k−1}, v_{k−1}, then re-advances by
/// Ts·Ki·e_{k−1}. Without a step() for sample k−1 (cold start, lost sample) it primes the filter
/// at rest and makes this sample's output equal the applied voltage. No allocation anywhere.
class PidController final : public Controller {
 public:
  explicit PidController(const PidControllerConfig& config);

  std::string_view kind() const override { return "pid"; }
  int channel_count() const override { return config_.channel_count; }
  double sample_period_s() const override { return config_.sample_period_s; }
  const VoltageLimits& voltage_limits() const override { return config_.voltage_limits; }
  void reset() override;
  void step(const PlantSignals& s, std::span<double> voltage_v) override;
  void track(const PlantSignals& s) override;

  const PidControllerConfig& config() const { return config_; }
  /// Integral term I_k [V] of `channel` that the next step() uses.
  double integral_v(int channel) const { return integral_v_[static_cast<std::size_t>(channel)]; }

 private:
  /// u_bias + Kp·e + Kd·v of one channel: everything but the integral term [V].
  double proportional_derivative_v(int channel, double error_m, double velocity_m_s) const;

  PidControllerConfig config_;
  std::array<DerivativeFilter, kMaxChannels> filters_;
  ChannelArray integral_v_{};
  // What step() used for the last sample, so track() can invert it.
  bool has_last_step_ = false;
  std::uint64_t last_seq_ = 0;
  ChannelArray last_error_m_{};
  ChannelArray last_velocity_m_s_{};
  ChannelArray last_output_v_{};
};

}  // namespace maglev::core
