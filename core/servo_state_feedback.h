#pragma once

#include <Eigen/Dense>
#include <complex>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "core/controller.h"
#include "core/current_loop.h"
#include "core/derivative_filter.h"
#include "core/linear_model.h"

namespace maglev::core {

/// Gains of a single-input single-output servo law u − u_op = K·(x − x_op) + Ki·w, w = ∫(r − y) dt:
/// K_w = [K Ki] in the one servo convention of core/design/servo.h (closed loop A_w + B_w·K_w,
/// paper 000 eq. 22–27), which is also the sign ServoStateFeedbackConfig applies. Units follow
/// the design model; for the ball's current-input model: K in [A/m, A·s/m], Ki in [A/(m·s)].
struct ServoGains {
  Eigen::RowVectorXd state_gain;
  double integral_gain = 0.0;
};

/// Places the n+1 poles of A_w + B_w·K_w (design::place_servo). Throws std::invalid_argument if
/// the model is not single-input single-output, the pole count is wrong or the augmented pair is
/// not controllable.
ServoGains design_servo_state_feedback(const LinearModel& model,
                                       const std::vector<std::complex<double>>& poles);

/// Configuration of ServoStateFeedbackController; SI units throughout.
struct ServoStateFeedbackConfig {
  double sample_period_s = 1e-4;
  double operating_gap_m = 1.6e-3;          ///< X, the design point
  double operating_current_a = 0.9326;      ///< I_op = I_eq(X)
  double gap_gain_a_per_m = 0.0;            ///< K[0], on y − X
  double velocity_gain_a_s_per_m = 0.0;     ///< K[1], on the velocity estimate
  double integral_gain_a_per_m_s = 0.0;     ///< Ki, on w = ∫(r − y) dt; must be non-zero
  double coil_resistance_ohm = 10.0;        ///< R̂ of the current loop
  double current_loop_gain_v_per_a = 33.7;  ///< Kc of the current loop
  double derivative_time_constant_s = 1.0 / 3000.0;  ///< τ of the velocity filter, ≥ Ts
  VoltageLimits voltage_limits{};

  /// Throws std::invalid_argument naming the offending field.
  void validate() const;
};

/// Discrete servo state feedback for one magnet (paper 000 §3.2) on a voltage-driven coil. At each
/// sample: velocity v_k from a Tustin dirty derivative of y; current command
/// i_ref = I_op + K·[y_k − X; v_k] + Ki·w_k; voltage from the inner CurrentLoop; clamp; then the
/// integrator advances by forward Euler, w_{k+1} = w_k + Ts·(r_k − y_k), so w_k depends only on
/// past errors and track() can solve for it exactly. track(s_k) re-derives w_k from the voltage
/// actually applied for sample k−1 (back-calculation with tracking time constant Ts: exact
/// conditioning, so a saturated or standby controller's integrator is always the one consistent
/// with the plant's input). Without a step() for sample k−1 (cold start, lost sample) it instead
/// primes the filter and chooses w_k so that this sample's output equals the applied voltage.
class ServoStateFeedbackController final : public Controller {
 public:
  explicit ServoStateFeedbackController(const ServoStateFeedbackConfig& config);

  std::string_view kind() const override { return "servo_state_feedback"; }
  int channel_count() const override { return 1; }
  double sample_period_s() const override { return config_.sample_period_s; }
  const VoltageLimits& voltage_limits() const override { return config_.voltage_limits; }
  void reset() override;
  void step(const PlantSignals& s, std::span<double> voltage_v) override;
  void track(const PlantSignals& s) override;

  const ServoStateFeedbackConfig& config() const { return config_; }
  /// Integrator state w_k = ∫(r − y) dt [m·s] to be used by the next step().
  double integrator_m_s() const { return integrator_m_s_; }

 private:
  double feedback_current_a(double gap_m, double velocity_m_s) const;

  ServoStateFeedbackConfig config_;
  CurrentLoop current_loop_;
  DerivativeFilter velocity_filter_;
  double integrator_m_s_ = 0.0;
  // What step() used for the last sample, so track() can invert it.
  bool has_last_step_ = false;
  std::uint64_t last_seq_ = 0;
  double last_feedback_current_a_ = 0.0;
  double last_coil_current_a_ = 0.0;
  double last_error_m_ = 0.0;
  double last_unclamped_v_ = 0.0;
  double last_output_v_ = 0.0;
};

}  // namespace maglev::core
