#include "config/ball_controllers.h"

#include <stdexcept>

#include "config/linear_controllers.h"
#include "core/ball/ball_designs.h"
#include "core/ball/pd_controller.h"
#include "core/servo_state_feedback.h"

namespace maglev::config {
namespace {

CurrentLoopSpec parse_current_loop(YamlMap& design) {
  CurrentLoopSpec spec;
  const bool has_gain = design.has("current_loop_gain_v_per_a");
  const bool has_bandwidth = design.has("current_loop_bandwidth_rad_s");
  if (has_gain == has_bandwidth) {
    design.fail(has_gain ? "current_loop_bandwidth_rad_s" : "",
                "give exactly one of current_loop_gain_v_per_a [V/A] and "
                "current_loop_bandwidth_rad_s [rad/s]");
  }
  if (has_gain) spec.gain_v_per_a = design.positive_number("current_loop_gain_v_per_a", true);
  if (has_bandwidth) spec.bandwidth_rad_s = design.positive_number("current_loop_bandwidth_rad_s");
  return spec;
}

/// The design block only knows the rig's coil when both files are loaded; this is where a
/// current-loop gain and a bandwidth become the same thing.
double current_loop_bandwidth_rad_s(const CurrentLoopSpec& spec, const core::BallParameters& ball) {
  if (spec.bandwidth_rad_s) return *spec.bandwidth_rad_s;
  return (ball.coil_resistance_ohm + *spec.gain_v_per_a) / ball.inductance_h();
}

void check_ball_rig(const ControllerConfig& config, const RigConfig& rig) {
  if (rig.model != "ball") {
    throw config.error("rig", "type '" + config.type + "' is designed for model 'ball', the rig " +
                                  rig.path.string() + " is '" + rig.model + "'");
  }
}

void check_filter(const ControllerConfig& config, double derivative_filter_s) {
  if (derivative_filter_s < config.sample_period_s) {
    throw config.error("design.derivative_filter_s",
                       "must be >= sample_period_s (" + format_number(config.sample_period_s) +
                           "), got " + format_number(derivative_filter_s));
  }
}

std::shared_ptr<const ControllerDesign> parse_pd(YamlMap& design) {
  auto pd = std::make_shared<PdDesign>();
  pd->kp_a_per_m = design.positive_number("kp_a_per_m");
  pd->kd_a_s_per_m = design.positive_number("kd_a_s_per_m");
  pd->derivative_filter_s = design.positive_number("derivative_filter_s");
  pd->current_loop = parse_current_loop(design);
  return pd;
}

std::unique_ptr<core::Controller> build_pd(const ControllerConfig& config, const RigConfig& rig) {
  check_ball_rig(config, rig);
  const auto& pd = dynamic_cast<const PdDesign&>(*config.design);
  check_filter(config, pd.derivative_filter_s);
  core::BallDesignOptions options;
  options.sample_period_s = config.sample_period_s;
  options.current_loop_bandwidth_rad_s = current_loop_bandwidth_rad_s(pd.current_loop, rig.ball);
  options.derivative_time_constant_s = pd.derivative_filter_s;
  options.voltage_limits = config.voltage_limits;
  try {
    // The feedforward and current loop come from the rig; the gains replace the designed ones.
    core::PdControllerConfig law = core::design_ball_pd(rig.ball, options);
    law.gains = core::PdGains{pd.kp_a_per_m, pd.kd_a_s_per_m};
    if (pd.current_loop.gain_v_per_a) law.current_loop_gain_v_per_a = *pd.current_loop.gain_v_per_a;
    return std::make_unique<core::PdController>(law);
  } catch (const std::invalid_argument& e) {
    throw config.error("design", e.what());
  }
}

std::shared_ptr<const ControllerDesign> parse_servo(YamlMap& design) {
  auto servo = std::make_shared<ServoDesign>();
  servo->poles = parse_stable_poles(design, "poles", "[[-50, 30], [-50, -30]]");
  servo->operating_gap_m = design.optional_number("operating_gap_m");
  if (servo->operating_gap_m && *servo->operating_gap_m <= 0.0) {
    design.fail("operating_gap_m", "must be > 0, got " + format_number(*servo->operating_gap_m));
  }
  servo->derivative_filter_s = design.positive_number("derivative_filter_s");
  servo->current_loop = parse_current_loop(design);
  return servo;
}

std::unique_ptr<core::Controller> build_servo(const ControllerConfig& config,
                                              const RigConfig& rig) {
  check_ball_rig(config, rig);
  const auto& servo = dynamic_cast<const ServoDesign&>(*config.design);
  check_filter(config, servo.derivative_filter_s);
  core::BallParameters nominal = rig.ball;
  if (servo.operating_gap_m) {
    const double gap_m = *servo.operating_gap_m;
    if (!(gap_m > rig.ball.magnet_face_gap_m && gap_m < rig.ball.support_gap_m)) {
      throw config.error("design.operating_gap_m", "must lie between the rig's magnet face (" +
                                                       format_number(rig.ball.magnet_face_gap_m) +
                                                       " m) and support (" +
                                                       format_number(rig.ball.support_gap_m) +
                                                       " m), got " + format_number(gap_m));
    }
    nominal.operating_gap_m = gap_m;
  }
  const std::size_t wanted = 3;  // current-input model [x, ẋ] plus the integrator
  if (servo.poles.size() != wanted) {
    throw config.error("design.poles", "the ball's servo has " + std::to_string(wanted) +
                                           " closed-loop poles (gap, velocity, integrator), got " +
                                           std::to_string(servo.poles.size()));
  }
  core::BallDesignOptions options;
  options.sample_period_s = config.sample_period_s;
  options.current_loop_bandwidth_rad_s = current_loop_bandwidth_rad_s(servo.current_loop, nominal);
  options.derivative_time_constant_s = servo.derivative_filter_s;
  options.voltage_limits = config.voltage_limits;
  options.servo_poles = servo.poles;
  try {
    core::ServoStateFeedbackConfig law = core::design_ball_servo(nominal, options);
    if (servo.current_loop.gain_v_per_a) {
      law.current_loop_gain_v_per_a = *servo.current_loop.gain_v_per_a;
    }
    return std::make_unique<core::ServoStateFeedbackController>(law);
  } catch (const std::invalid_argument& e) {
    throw config.error("design.poles", e.what());
  }
}

}  // namespace

ControllerType pd_controller_type() {
  return ControllerType{"pd", "PD on the current command with equilibrium feedforward (paper 000)",
                        &parse_pd, &build_pd};
}

ControllerType servo_controller_type() {
  return ControllerType{"servo_state_feedback",
                        "servo state feedback with integrator, pole placement (paper 000)",
                        &parse_servo, &build_servo};
}

}  // namespace maglev::config
