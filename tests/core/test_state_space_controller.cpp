// Discrete state-space law on the nonlinear ball: it reproduces the PID exactly through the
// PID's own realisation, a Tustin-discretised continuous PID levitates the ball, track() makes
// the takeover bumpless, and conditioning stops windup while clamped.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include "core/ball/ball_designs.h"
#include "core/ball/ball_plant.h"
#include "core/design/c2d.h"
#include "core/pid_controller.h"
#include "core/servo_state_feedback.h"
#include "core/state_space_controller.h"
#include "tests/core/closed_loop.h"
#include "tests/core/pid_test_design.h"

namespace maglev::core {
namespace {

using testing::ClosedLoop;

constexpr double kTs_s = 1e-4;
constexpr double kGap_m = 1.6e-3;

TEST(StateSpace, ReproducesThePidExactlyInClosedLoop) {
  const PidControllerConfig pid_config = testing::ball_pid_config(BallParameters{});
  PidController pid(pid_config);
  StateSpaceController ss(testing::pid_as_state_space(pid_config));
  ASSERT_EQ(ss.state_count(), 3);
  BallPlant pid_plant, ss_plant;
  pid_plant.reset_to_equilibrium(kGap_m);
  ss_plant.reset_to_equilibrium(kGap_m);
  const double u0_v = pid_plant.equilibrium_voltage_v(kGap_m);
  ClosedLoop pid_loop(pid_plant, kTs_s, u0_v), ss_loop(ss_plant, kTs_s, u0_v);
  auto reference = [](double) { return kGap_m; };
  // Constant reference (the realisation differentiates y − r, the PID y) and disturbance force
  // steps of both signs to excite everything.
  for (const double force_n : {0.0, 1.5, -1.0, 0.0}) {
    const std::array<double, 1> f{force_n};
    pid_plant.set_disturbance_force_n(f);
    ss_plant.set_disturbance_force_n(f);
    pid_loop.run(2500, reference, {&pid}, 0);
    ss_loop.run(2500, reference, {&ss}, 0);
  }
  double worst_v = 0.0, swing_v = 0.0;
  for (std::size_t j = 0; j < pid_loop.trace.applied_voltage_v.size(); ++j) {
    worst_v = std::max(worst_v, std::abs(pid_loop.trace.applied_voltage_v[j] -
                                         ss_loop.trace.applied_voltage_v[j]));
    swing_v = std::max(swing_v, std::abs(pid_loop.trace.applied_voltage_v[j] - u0_v));
  }
  std::printf("state space vs pid: voltage swing %.3f V, largest difference %.3g V\n", swing_v,
              worst_v);
  EXPECT_GT(swing_v, 0.5);
  EXPECT_LT(worst_v, 1e-9);
  EXPECT_NEAR(ss_plant.state().gap_m, kGap_m, 1e-6);
}

/// Continuous PID with filtered derivative, C(s) = Kp + Ki/s + Kd·s/(τs + 1), as A, B, C, D on
/// e = y − r: states [∫e, filter], A = [[0, 0], [0, −1/τ]], B = [1; 1/τ],
/// C = [Ki, −Kd/τ], D = Kp + Kd/τ.
design::StateSpace continuous_pid(const PidGains& g, double tau_s) {
  return design::StateSpace(Eigen::Matrix2d{{0.0, 0.0}, {0.0, -1.0 / tau_s}},
                            Eigen::Vector2d{1.0, 1.0 / tau_s},
                            Eigen::RowVector2d{g.ki_v_per_m_s, -g.kd_v_s_per_m / tau_s},
                            Eigen::MatrixXd::Constant(1, 1, g.kp_v_per_m + g.kd_v_s_per_m / tau_s));
}

StateSpaceControllerConfig tustin_pid_config() {
  const BallParameters nominal;
  const design::DiscreteStateSpace d =
      design::c2d_tustin(continuous_pid(testing::ball_pid_gains(nominal), 1.0 / 3000.0), kTs_s);
  StateSpaceControllerConfig config;
  config.sample_period_s = kTs_s;
  config.Ad = d.Ad;
  config.Bd = d.Bd;
  config.Cd = d.Cd;
  config.Dd = d.Dd;
  config.u_op = Eigen::VectorXd::Constant(1, nominal.equilibrium_voltage_v(kGap_m));
  return config;
}

TEST(StateSpace, TustinDiscretisedContinuousLawLevitatesFromRest) {
  BallPlant plant;
  plant.reset_to_rest();
  StateSpaceController ss(tustin_pid_config());
  ClosedLoop loop(plant, kTs_s, 0.0);
  const double support_m = plant.parameters().support_gap_m;
  auto ramp = [support_m](double t_s) {
    return support_m + std::clamp(t_s / 0.5, 0.0, 1.0) * (kGap_m - support_m);
  };
  loop.run(static_cast<int>(1.5 / kTs_s), ramp, {&ss}, 0);
  EXPECT_FALSE(plant.is_landed());
  EXPECT_GT(loop.min_gap_m, 1.0e-3);  // no slam into the magnet on the way up
  EXPECT_NEAR(plant.state().gap_m, kGap_m, 1e-8);
}

TEST(StateSpace, TrackShiftsTheOutputByExactlyTheOffsetToTheAppliedVoltage) {
  // The servo drives; the state-space law runs in shadow. A copy that skips track() shows what
  // the law would do alone: the tracked law must output that plus (u_applied − own previous
  // output), i.e. it continues from the applied voltage, and the shift must persist (it went into
  // the integrator, not into a filter state that forgets it).
  BallPlant plant;
  plant.reset_to_equilibrium(kGap_m);
  ServoStateFeedbackController servo(design_ball_servo(BallParameters{}));
  StateSpaceControllerConfig config = tustin_pid_config();
  config.u_op[0] = 2.0;  // far off, so that the shadow law needs a large correction
  StateSpaceController ss(config);
  std::array<double, 1> applied{plant.equilibrium_voltage_v(kGap_m)}, servo_v{0.0}, ss_v{0.0},
      free_v{0.0};
  double previous_v = 0.0, worst_v = 0.0, largest_offset_v = 0.0;
  for (int k = 0; k < 3000; ++k) {
    PlantSignals s;
    plant.measure(s);
    s.seq = static_cast<std::uint64_t>(k);
    s.reference_m[0] = k < 1000 ? kGap_m : 1.8e-3;
    s.applied_voltage_v[0] = applied[0];
    servo.track(s);
    servo.step(s, servo_v);
    StateSpaceController untracked = ss;
    ss.track(s);
    ss.step(s, ss_v);
    untracked.step(s, free_v);
    if (k > 0) {
      const double offset_v = applied[0] - previous_v;
      largest_offset_v = std::max(largest_offset_v, std::abs(offset_v));
      worst_v = std::max(worst_v, std::abs((ss_v[0] - free_v[0]) - offset_v));
    } else {
      EXPECT_NEAR(ss_v[0], applied[0], 1e-9);  // cold start: this sample's output is applied
    }
    previous_v = ss_v[0];
    plant.advance(applied, kTs_s);
    applied = servo_v;
  }
  std::printf("state-space track: offsets up to %.3g V reproduced to %.3g V\n", largest_offset_v,
              worst_v);
  EXPECT_GT(largest_offset_v, 1e-3);
  EXPECT_LT(worst_v, 1e-9);
}

TEST(StateSpace, SwitchFromServoIsBumpless) {
  BallPlant plant;
  plant.reset_to_equilibrium(kGap_m);
  ServoStateFeedbackController servo(design_ball_servo(BallParameters{}));
  StateSpaceControllerConfig config = tustin_pid_config();
  config.u_op[0] = 0.0;
  StateSpaceController ss(config);
  ClosedLoop loop(plant, kTs_s, plant.equilibrium_voltage_v(kGap_m));
  auto reference = [](double t_s) { return t_s < 0.05 ? kGap_m : 1.9e-3; };
  loop.run(1500, reference, {&servo, &ss}, 0);
  loop.run(5000, reference, {&servo, &ss}, 1);
  const auto& u = loop.trace.applied_voltage_v;
  double largest_before_v = 0.0, largest_after_v = 0.0;
  for (std::size_t j = 500; j < 1500; ++j) {
    largest_before_v = std::max(largest_before_v, std::abs(u[j] - u[j - 1]));
  }
  for (std::size_t j = 1501; j < 1600; ++j) {
    largest_after_v = std::max(largest_after_v, std::abs(u[j] - u[j - 1]));
  }
  const double bump_v = std::abs(u[1500] - u[1499]);
  std::printf("servo -> state space: bump %.3g V, next 10 ms <= %.3g V/tick (before %.3g)\n",
              bump_v, largest_after_v, largest_before_v);
  EXPECT_LT(bump_v, largest_before_v + 0.01);
  EXPECT_LT(largest_after_v, largest_before_v + 0.05);  // no drift off after the switch
  EXPECT_NEAR(loop.trace.gap_m.back(), 1.9e-3, 1e-7);
}

/// Lift-off after 1 s held down on a 0..20 V supply, Tustin PID, with or without track().
double lift_off_settling_s(bool condition, double* overshoot_ratio) {
  BallPlant plant;
  plant.reset_to_rest();
  StateSpaceControllerConfig config = tustin_pid_config();
  config.voltage_limits = {0.0, 20.0};
  StateSpaceController ss(config);
  ClosedLoop loop(plant, kTs_s, 0.0);
  // A 5 N downward pull holds the ball on its support for 1 s (20 V lifts only 10.4 N there,
  // the ball needs 12.8 N) while the reference asks for 2.2 mm: the output sits on the limit.
  const std::array<double, 1> hold_n{5.0}, release_n{0.0};
  plant.set_disturbance_force_n(hold_n);
  auto reference = [](double) { return 2.2e-3; };
  loop.run(static_cast<int>(1.0 / kTs_s), reference, {&ss}, 0, condition);
  plant.set_disturbance_force_n(release_n);
  loop.run(static_cast<int>(2.0 / kTs_s), reference, {&ss}, 0, condition);
  const auto m = testing::step_metrics(loop.trace, 1.0, plant.parameters().support_gap_m, 2.2e-3);
  *overshoot_ratio = m.overshoot_ratio;
  return m.final_error_m < 1e-6 ? m.settling_time_s : 1e9;
}

TEST(StateSpace, ConditioningWhileClampedRecoversFasterThanWindup) {
  double overshoot_with = 0.0, overshoot_without = 0.0;
  const double with_s = lift_off_settling_s(true, &overshoot_with);
  const double without_s = lift_off_settling_s(false, &overshoot_without);
  std::printf(
      "state space saturated lift-off: settling %.4f s (%.1f %%) conditioned, %.4f s "
      "(%.1f %%) not\n",
      with_s, 100 * overshoot_with, without_s, 100 * overshoot_without);
  EXPECT_LT(with_s, 0.6);
  EXPECT_LT(with_s, 0.7 * without_s);
}

TEST(StateSpace, RejectsBadShapesAndOrder) {
  StateSpaceControllerConfig config = tustin_pid_config();
  config.Bd = Eigen::MatrixXd::Zero(3, 1);
  EXPECT_THROW(StateSpaceController{config}, std::invalid_argument);
  config = tustin_pid_config();
  config.u_op = Eigen::VectorXd::Zero(2);
  EXPECT_THROW(StateSpaceController{config}, std::invalid_argument);
  config = tustin_pid_config();
  const int n = kMaxControllerStates + 1;
  config.Ad = Eigen::MatrixXd::Identity(n, n);
  config.Bd = Eigen::MatrixXd::Zero(n, 1);
  config.Cd = Eigen::MatrixXd::Zero(1, n);
  EXPECT_THROW(StateSpaceController{config}, std::invalid_argument);
}

TEST(StateSpace, StaticGainHasNoStateAndStillWorks) {
  StateSpaceControllerConfig config;
  config.Ad.resize(0, 0);
  config.Bd.resize(0, 1);
  config.Cd.resize(1, 0);
  config.Dd = Eigen::MatrixXd::Constant(1, 1, 1000.0);
  config.u_op = Eigen::VectorXd::Constant(1, 9.0);
  StateSpaceController gain(config);
  PlantSignals s;
  s.gap_m[0] = 1.7e-3;
  s.reference_m[0] = 1.6e-3;
  gain.track(s);
  std::array<double, 1> u{0.0};
  gain.step(s, u);
  EXPECT_NEAR(u[0], 9.1, 1e-12);
}

}  // namespace
}  // namespace maglev::core
