#pragma once

#include <complex>
#include <optional>
#include <vector>

#include "config/controller_registry.h"

namespace maglev::config {

/// How the inner current loop of a ball controller is specified: its proportional gain Kc
/// directly, or the bandwidth (R + Kc)/L it should reach on the rig's coil (exactly one).
struct CurrentLoopSpec {
  std::optional<double> gain_v_per_a;
  std::optional<double> bandwidth_rad_s;
};

/// `type: pd` — paper 000's PD on the current command with equilibrium-current feedforward
/// (core::PdController). The gains are given, not designed, so that a file can reproduce a
/// published or hand-tuned law; the feedforward and the current loop come from the rig's model.
struct PdDesign final : ControllerDesign {
  double kp_a_per_m = 0.0;           ///< Kp on y − r [A/m]
  double kd_a_s_per_m = 0.0;         ///< Kd on the filtered velocity [A·s/m]
  double derivative_filter_s = 0.0;  ///< τ of the dirty derivative [s], ≥ Ts
  CurrentLoopSpec current_loop;
};

/// `type: servo_state_feedback` — servo state feedback with integrator (paper 000 §3.2), its
/// gains placed at `poles` on the rig's current-input model at `operating_gap_m`
/// (core::design_ball_servo), so the file states the closed loop wanted rather than gains.
struct ServoDesign final : ControllerDesign {
  std::vector<std::complex<double>> poles;  ///< closed-loop poles [rad/s], n + 1 of them
  std::optional<double> operating_gap_m;    ///< design gap [m]; the rig's when absent
  double derivative_filter_s = 0.0;         ///< τ of the dirty derivative [s], ≥ Ts
  CurrentLoopSpec current_loop;
};

/// Registry entries for the ball rig's controllers.
ControllerType pd_controller_type();
ControllerType servo_controller_type();

}  // namespace maglev::config
