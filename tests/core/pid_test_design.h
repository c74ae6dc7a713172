#pragma once

// The ball PID used by the PID and state-space tests, and its exact state-space realisation.
// Gains by coefficient matching on the voltage-driven model: with e = y − r, a = Kx/m,
// r = R/L and b = Ki/(m·L), the loop (ideal derivative) has the characteristic polynomial
//   s⁴ + r·s³ + (b·Kd − a)·s² + (b·Kp − a·r)·s + b·Ki,
// so three gains fix three coefficients and the pole sum stays −R/L. The poles are the servo's
// −50 ± 30j, −60 and the remainder −(R/L − 160) ≈ −183 rad/s; the τ = 1/3000 s filter, the
// sample-and-delay at Ts = 100 µs and the nonlinearity move them only slightly.

#include <Eigen/Dense>

#include "core/ball/ball_plant.h"
#include "core/pid_controller.h"
#include "core/state_space_controller.h"

namespace maglev::core::testing {

inline PidGains ball_pid_gains(const BallParameters& nominal) {
  const BallPlant plant(nominal);
  const LinearModel model = plant.linearize(nominal.operating_gap_m);
  const double a = model.A(1, 0);
  const double r = -model.A(2, 2);
  const double b = -model.A(1, 2) * model.B(2, 0);
  const double p4 = r - 160.0;  // fourth pole at −p4
  // (s² + 100 s + 3400)(s + 60)(s + p4) = s⁴ + c1 s³ + c2 s² + c3 s + c4, c1 = 160 + p4 = r.
  const double c2 = 3400.0 + 6000.0 + 160.0 * p4;
  const double c3 = 3400.0 * 60.0 + (3400.0 + 6000.0) * p4;
  const double c4 = 3400.0 * 60.0 * p4;
  return PidGains{(c3 + a * r) / b, c4 / b, (c2 + a) / b};
}

inline PidControllerConfig ball_pid_config(const BallParameters& nominal) {
  PidControllerConfig config;
  config.sample_period_s = 1e-4;
  config.channel_count = 1;
  config.gains[0] = ball_pid_gains(nominal);
  config.bias_v[0] = nominal.equilibrium_voltage_v(nominal.operating_gap_m);
  config.derivative_time_constant_s = 1.0 / 3000.0;
  config.anti_windup_gain_per_s = 0.0;
  return config;
}

/// Channel 0 of `pid` as x_{k+1} = Ad·x + Bd·y', u = Cd·x + Dd·y' + u_op, state [I_k, v_{k−1},
/// y'_{k−1}] (integral term, previous derivative estimate, previous input). Identical to the PID
/// while the reference is constant (the PID differentiates y, this realisation y − r) and the
/// output is not clamped.
inline StateSpaceControllerConfig pid_as_state_space(const PidControllerConfig& pid) {
  const double ts = pid.sample_period_s;
  const double tau = pid.derivative_time_constant_s;
  const double a = (2.0 * tau - ts) / (2.0 * tau + ts);
  const double b = 2.0 / (2.0 * tau + ts);
  const PidGains& g = pid.gains[0];
  StateSpaceControllerConfig ss;
  ss.sample_period_s = ts;
  ss.Ad = Eigen::Matrix3d{{1.0, 0.0, 0.0}, {0.0, a, -b}, {0.0, 0.0, 0.0}};
  ss.Bd = Eigen::Vector3d{ts * g.ki_v_per_m_s, b, 1.0};
  ss.Cd = Eigen::RowVector3d{1.0, g.kd_v_s_per_m * a, -g.kd_v_s_per_m * b};
  ss.Dd = Eigen::MatrixXd::Constant(1, 1, g.kp_v_per_m + g.kd_v_s_per_m * b);
  ss.u_op = Eigen::VectorXd::Constant(1, pid.bias_v[0]);
  ss.voltage_limits = pid.voltage_limits;
  return ss;
}

}  // namespace maglev::core::testing
