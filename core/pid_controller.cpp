#include "core/pid_controller.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace maglev::core {
namespace {

std::array<DerivativeFilter, kMaxChannels> make_filters(const PidControllerConfig& config) {
  // DerivativeFilter has no default constructor; every slot gets the same τ and Ts.
  const DerivativeFilter f(config.derivative_time_constant_s, config.sample_period_s);
  std::array<DerivativeFilter, kMaxChannels> filters{f, f, f, f, f, f, f, f};
  static_assert(kMaxChannels == 8, "make_filters lists kMaxChannels copies");
  return filters;
}

}  // namespace

void PidControllerConfig::validate() const {
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("PidControllerConfig." + what);
  };
  if (!(sample_period_s > 0.0) || !std::isfinite(sample_period_s)) {
    fail("sample_period_s must be finite and > 0");
  }
  if (channel_count < 1 || channel_count > kMaxChannels) {
    fail("channel_count must be in 1.." + std::to_string(kMaxChannels) + ", got " +
         std::to_string(channel_count));
  }
  for (int c = 0; c < channel_count; ++c) {
    const PidGains& g = gains[static_cast<std::size_t>(c)];
    if (!std::isfinite(g.kp_v_per_m) || !std::isfinite(g.ki_v_per_m_s) ||
        !std::isfinite(g.kd_v_s_per_m)) {
      fail("gains[" + std::to_string(c) + "] must be finite");
    }
    if (!std::isfinite(bias_v[static_cast<std::size_t>(c)])) {
      fail("bias_v[" + std::to_string(c) + "] must be finite");
    }
  }
  if (!(derivative_time_constant_s >= sample_period_s) ||
      !std::isfinite(derivative_time_constant_s)) {
    fail("derivative_time_constant_s must be >= sample_period_s");
  }
  if (!(anti_windup_gain_per_s >= 0.0) ||
      !(anti_windup_gain_per_s * sample_period_s <= 1.0 + 1e-12)) {
    fail("anti_windup_gain_per_s must be in [0, 1/sample_period_s]");
  }
  if (!(voltage_limits.min_v < voltage_limits.max_v)) {
    fail("voltage_limits: min_v must be < max_v");
  }
}

PidController::PidController(const PidControllerConfig& config)
    : config_((config.validate(), config)), filters_(make_filters(config)) {}

void PidController::reset() {
  for (DerivativeFilter& f : filters_) f.reset();
  integral_v_.fill(0.0);
  has_last_step_ = false;
}

double PidController::proportional_derivative_v(int channel, double error_m,
                                                double velocity_m_s) const {
  const auto c = static_cast<std::size_t>(channel);
  const PidGains& g = config_.gains[c];
  return config_.bias_v[c] + g.kp_v_per_m * error_m + g.kd_v_s_per_m * velocity_m_s;
}

void PidController::step(const PlantSignals& s, std::span<double> voltage_v) {
  const double ts = config_.sample_period_s;
  for (int channel = 0; channel < config_.channel_count; ++channel) {
    const auto c = static_cast<std::size_t>(channel);
    const double error_m = s.gap_m[c] - s.reference_m[c];
    const double velocity_m_s = filters_[c].update(s.gap_m[c]);
    const double unclamped_v =
        proportional_derivative_v(channel, error_m, velocity_m_s) + integral_v_[c];
    const double output_v = config_.voltage_limits.clamp(unclamped_v);
    last_error_m_[c] = error_m;
    last_velocity_m_s_[c] = velocity_m_s;
    last_output_v_[c] = output_v;
    integral_v_[c] += ts * config_.gains[c].ki_v_per_m_s * error_m +
                      ts * config_.anti_windup_gain_per_s * (output_v - unclamped_v);
    if (c < voltage_v.size()) voltage_v[c] = output_v;
  }
  has_last_step_ = true;
  last_seq_ = s.seq;
}

void PidController::track(const PlantSignals& s) {
  const bool continues = has_last_step_ && s.seq == last_seq_ + 1;
  const double ts = config_.sample_period_s;
  for (int channel = 0; channel < config_.channel_count; ++channel) {
    const auto c = static_cast<std::size_t>(channel);
    const double applied_v = s.applied_voltage_v[c];
    if (!std::isfinite(applied_v) || !std::isfinite(s.gap_m[c]) ||
        !std::isfinite(s.reference_m[c])) {
      continue;  // nothing trustworthy to align with; keep the own state
    }
    if (continues) {
      // Active and applied as answered: the anti-windup term in step() already did its work.
      if (applied_v == last_output_v_[c]) continue;
      const double previous_integral_v =
          applied_v - proportional_derivative_v(channel, last_error_m_[c], last_velocity_m_s_[c]);
      integral_v_[c] = previous_integral_v + ts * config_.gains[c].ki_v_per_m_s * last_error_m_[c];
      continue;
    }
    // No step() answered the previous sample: prime the filter at rest (no derivative kick) and
    // make this sample's output the applied voltage.
    filters_[c].reset();
    filters_[c].update(s.gap_m[c]);
    integral_v_[c] =
        applied_v - proportional_derivative_v(channel, s.gap_m[c] - s.reference_m[c], 0.0);
  }
}

}  // namespace maglev::core
