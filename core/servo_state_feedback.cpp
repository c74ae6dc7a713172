#include "core/servo_state_feedback.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "core/design/servo.h"

namespace maglev::core {

ServoGains design_servo_state_feedback(const LinearModel& model,
                                       const std::vector<std::complex<double>>& poles) {
  if (model.B.cols() != 1 || model.C.rows() != 1) {
    throw std::invalid_argument(
        "design_servo_state_feedback: need a single-input single-output model, got " +
        std::to_string(model.B.cols()) + " inputs and " + std::to_string(model.C.rows()) +
        " outputs");
  }
  const design::ServoGain gain = design::place_servo(model, poles);
  return ServoGains{gain.state_gain.row(0), gain.integral_gain(0, 0)};
}

void ServoStateFeedbackConfig::validate() const {
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("ServoStateFeedbackConfig." + what);
  };
  if (!(sample_period_s > 0.0)) fail("sample_period_s must be > 0");
  if (!std::isfinite(operating_gap_m) || !std::isfinite(operating_current_a)) {
    fail("operating_gap_m/operating_current_a must be finite");
  }
  if (!std::isfinite(gap_gain_a_per_m) || !std::isfinite(velocity_gain_a_s_per_m)) {
    fail("gap_gain_a_per_m/velocity_gain_a_s_per_m must be finite");
  }
  if (!std::isfinite(integral_gain_a_per_m_s) || integral_gain_a_per_m_s == 0.0) {
    fail("integral_gain_a_per_m_s must be finite and non-zero (track() divides by it)");
  }
  if (!(coil_resistance_ohm >= 0.0) || !(current_loop_gain_v_per_a >= 0.0) ||
      !(coil_resistance_ohm + current_loop_gain_v_per_a > 0.0)) {
    fail("coil_resistance_ohm and current_loop_gain_v_per_a must be >= 0 with a positive sum");
  }
  if (!(derivative_time_constant_s >= sample_period_s)) {
    fail("derivative_time_constant_s must be >= sample_period_s");
  }
  if (!(voltage_limits.min_v < voltage_limits.max_v)) {
    fail("voltage_limits: min_v must be < max_v");
  }
}

ServoStateFeedbackController::ServoStateFeedbackController(const ServoStateFeedbackConfig& config)
    : config_((config.validate(), config)),
      current_loop_(config.coil_resistance_ohm, config.current_loop_gain_v_per_a),
      velocity_filter_(config.derivative_time_constant_s, config.sample_period_s) {}

void ServoStateFeedbackController::reset() {
  velocity_filter_.reset();
  integrator_m_s_ = 0.0;
  has_last_step_ = false;
}

double ServoStateFeedbackController::feedback_current_a(double gap_m, double velocity_m_s) const {
  return config_.operating_current_a +
         config_.gap_gain_a_per_m * (gap_m - config_.operating_gap_m) +
         config_.velocity_gain_a_s_per_m * velocity_m_s;
}

void ServoStateFeedbackController::step(const PlantSignals& s, std::span<double> voltage_v) {
  const double gap_m = s.gap_m[0];
  const double coil_current_a = s.coil_current_a[0];
  const double error_m = s.reference_m[0] - gap_m;
  const double velocity_m_s = velocity_filter_.update(gap_m);
  const double feedback_a = feedback_current_a(gap_m, velocity_m_s);
  const double current_command_a = feedback_a + config_.integral_gain_a_per_m_s * integrator_m_s_;
  const double unclamped_v = current_loop_.voltage_v(current_command_a, coil_current_a);
  const double output_v = config_.voltage_limits.clamp(unclamped_v);

  has_last_step_ = true;
  last_seq_ = s.seq;
  last_feedback_current_a_ = feedback_a;
  last_coil_current_a_ = coil_current_a;
  last_error_m_ = error_m;
  last_unclamped_v_ = unclamped_v;
  last_output_v_ = output_v;

  integrator_m_s_ += config_.sample_period_s * error_m;
  if (!voltage_v.empty()) voltage_v[0] = output_v;
}

void ServoStateFeedbackController::track(const PlantSignals& s) {
  const double applied_v = s.applied_voltage_v[0];
  if (!std::isfinite(applied_v) || !std::isfinite(s.gap_m[0]) ||
      !std::isfinite(s.coil_current_a[0])) {
    return;  // nothing trustworthy to align with; keep the own state
  }
  if (has_last_step_ && s.seq == last_seq_ + 1) {
    if (applied_v == last_output_v_ && last_output_v_ == last_unclamped_v_) return;
    const double command_a = current_loop_.current_command_a(applied_v, last_coil_current_a_);
    const double previous_integrator_m_s =
        (command_a - last_feedback_current_a_) / config_.integral_gain_a_per_m_s;
    integrator_m_s_ = previous_integrator_m_s + config_.sample_period_s * last_error_m_;
    return;
  }
  // No step() answered the previous sample: match this sample's output to the applied voltage,
  // with the velocity filter primed at rest so step() sees no derivative kick.
  velocity_filter_.reset();
  velocity_filter_.update(s.gap_m[0]);
  const double command_a = current_loop_.current_command_a(applied_v, s.coil_current_a[0]);
  integrator_m_s_ =
      (command_a - feedback_current_a(s.gap_m[0], 0.0)) / config_.integral_gain_a_per_m_s;
}

}  // namespace maglev::core
