#include "core/ball/ball_designs.h"

#include <cmath>

namespace maglev::core {
namespace {

CurrentLoop ball_current_loop(const BallParameters& nominal, const BallDesignOptions& options) {
  return CurrentLoop::from_bandwidth(nominal.inductance_h(), nominal.coil_resistance_ohm,
                                     options.current_loop_bandwidth_rad_s);
}

}  // namespace

ServoStateFeedbackConfig design_ball_servo(const BallParameters& nominal,
                                           const BallDesignOptions& options) {
  const BallPlant model(nominal);
  const double gap_m = nominal.operating_gap_m;
  const ServoGains gains =
      design_servo_state_feedback(model.linearize_current_input(gap_m), options.servo_poles);
  const CurrentLoop loop = ball_current_loop(nominal, options);
  ServoStateFeedbackConfig config;
  config.sample_period_s = options.sample_period_s;
  config.operating_gap_m = gap_m;
  config.operating_current_a = nominal.equilibrium_current_a(gap_m);
  config.gap_gain_a_per_m = gains.state_gain[0];
  config.velocity_gain_a_s_per_m = gains.state_gain[1];
  config.integral_gain_a_per_m_s = gains.integral_gain;
  config.coil_resistance_ohm = loop.resistance_ohm();
  config.current_loop_gain_v_per_a = loop.gain_v_per_a();
  config.derivative_time_constant_s = options.derivative_time_constant_s;
  config.voltage_limits = options.voltage_limits;
  config.validate();
  return config;
}

PdControllerConfig design_ball_pd(const BallParameters& nominal, const BallDesignOptions& options) {
  const BallPlant model(nominal);
  const CurrentLoop loop = ball_current_loop(nominal, options);
  PdControllerConfig config;
  config.sample_period_s = options.sample_period_s;
  config.gains =
      design_pd(model.linearize_current_input(nominal.operating_gap_m), options.pd_poles);
  config.equilibrium_current_per_gap_a_per_m =
      std::sqrt(nominal.mass_kg * nominal.gravity_m_s2 / nominal.force_constant_n_m2_per_a2());
  config.gap_offset_m = nominal.gap_offset_m();
  config.coil_resistance_ohm = loop.resistance_ohm();
  config.current_loop_gain_v_per_a = loop.gain_v_per_a();
  config.derivative_time_constant_s = options.derivative_time_constant_s;
  config.voltage_limits = options.voltage_limits;
  config.validate();
  return config;
}

}  // namespace maglev::core
