#pragma once

#include <array>
#include <complex>
#include <vector>

#include "core/ball/ball_plant.h"
#include "core/ball/pd_controller.h"
#include "core/controller.h"
#include "core/servo_state_feedback.h"

namespace maglev::core {

/// Design inputs shared by paper 000's controllers for the ball. The outer laws are placed on the
/// physical current-input model at the operating gap (SI units; the paper's printed gains come
/// from a mixed-unit model, see tests/core/test_servo_design.cpp); the inner current loop and the
/// velocity filter are the realisation details the paper leaves to its amplifier.
struct BallDesignOptions {
  double sample_period_s = 1e-4;
  double current_loop_bandwidth_rad_s = 1500.0;      ///< (R + Kc)/L, see CurrentLoop
  double derivative_time_constant_s = 1.0 / 3000.0;  ///< velocity filter τ: 50× the outer poles
  VoltageLimits voltage_limits{};
  /// Paper 000 §3.2.
  std::vector<std::complex<double>> servo_poles{{-50.0, 30.0}, {-50.0, -30.0}, {-60.0, 0.0}};
  /// Our choice for the PD: the servo's dominant pair (ζ = 0.86, 2 % settling ≈ 0.08 s). The
  /// paper's Kp = 1500, Kd = 50 with KA = 2 A/V, KF = 5 N/A do not fit the physical Ki = 16.8 N/A:
  /// per metre they give poles −24.5 and −2077 rad/s (slow, and the fast one sits on the current
  /// loop); per millimetre −30 and −2.1·10⁶ rad/s, far beyond the Nyquist rate at Ts = 100 µs.
  std::array<std::complex<double>, 2> pd_poles{{{-50.0, 30.0}, {-50.0, -30.0}}};
};

/// Servo state feedback (poles −50±30j, −60 by default) for the ball at its operating gap.
ServoStateFeedbackConfig design_ball_servo(const BallParameters& nominal,
                                           const BallDesignOptions& options = {});

/// PD with equilibrium-current feedforward for the ball, placed on the operating-gap model.
PdControllerConfig design_ball_pd(const BallParameters& nominal,
                                  const BallDesignOptions& options = {});

}  // namespace maglev::core
