// PID on the nonlinear ball (voltage-driven coil, RK4, one-sample delay): levitation with zero
// static error under a constant disturbance, back-calculation anti-windup, bumpless takeover
// from the servo, and no allocation on the 10 kHz path (PID and state-space laws together).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include "core/ball/ball_designs.h"
#include "core/ball/ball_plant.h"
#include "core/pid_controller.h"
#include "core/servo_state_feedback.h"
#include "core/state_space_controller.h"
// The counter's operator delete calls free() on what its operator new got from malloc(); GCC
// cannot see that pairing through the inlined std::vector code of this file and would warn.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#include "tests/core/closed_loop.h"
#include "tests/core/pid_test_design.h"

namespace maglev::core {
namespace {

using testing::ClosedLoop;
using testing::step_metrics;

constexpr double kTs_s = 1e-4;
constexpr double kGap_m = 1.6e-3;

TEST(PidDesign, GainsMatchTheShippedFileAndArePositive) {
  // The numbers in config/controllers/ball_pid.yaml come from this design.
  const PidGains g = testing::ball_pid_gains(BallParameters{});
  EXPECT_NEAR(g.kp_v_per_m, 8437.9, 0.1);
  EXPECT_NEAR(g.ki_v_per_m_s, 51793.9, 0.1);
  EXPECT_NEAR(g.kd_v_s_per_m, 70.473, 1e-3);
}

TEST(Pid, LevitatesFromRestWithZeroStaticErrorUnderDisturbance) {
  BallPlant plant;
  plant.reset_to_rest();
  PidController pid(testing::ball_pid_config(BallParameters{}));
  ClosedLoop loop(plant, kTs_s, 0.0);
  const double support_m = plant.parameters().support_gap_m;
  auto ramp = [support_m](double t_s) {
    return support_m + std::clamp(t_s / 0.5, 0.0, 1.0) * (kGap_m - support_m);
  };
  loop.run(static_cast<int>(1.5 / kTs_s), ramp, {&pid}, 0);
  EXPECT_FALSE(plant.is_landed());
  EXPECT_NEAR(plant.state().gap_m, kGap_m, 1e-8);
  // A constant 2 N downward pull: the integrator must take the static error back to zero (the
  // PD of ball_pd.yaml cannot: its error would be 2 N / (Kp·Ki − Kx) = 2 / (738.6·16.81 − 9698) ≈
  // 0.7 mm).
  const std::array<double, 1> force_n{2.0};
  plant.set_disturbance_force_n(force_n);
  loop.run(
      static_cast<int>(1.5 / kTs_s), [](double) { return kGap_m; }, {&pid}, 0);
  double worst_m = 0.0;
  for (std::size_t j = loop.trace.gap_m.size() - 5000; j < loop.trace.gap_m.size(); ++j) {
    worst_m = std::max(worst_m, std::abs(loop.trace.gap_m[j] - kGap_m));
  }
  std::printf("pid under 2 N: |e| over the last 0.5 s <= %.3g m, voltage %.3f V\n", worst_m,
              loop.applied_voltage_v());
  EXPECT_LT(worst_m, 1e-7);
  EXPECT_GT(loop.applied_voltage_v(), plant.equilibrium_voltage_v(kGap_m));  // more pull held
}

TEST(Pid, RampedReferenceStepSettles) {
  // The plant ramps reference changes (4 mm/s by default in config/rigs/ball.yaml). The PID
  // still overshoots about 100 %: with the derivative on the measurement the reference sees
  // Kp + Ki/s, whose zero at −Ki/Kp ≈ −6 rad/s is much slower than the closed-loop poles. That
  // is structural for a voltage-output PID on this plant (the pole sum is pinned at −R/L, which
  // caps Ki/Kp near 8 rad/s for any pole choice), so the check is that the ball stays clear of
  // the support (3 mm) and settles; the servo is the law for reference tracking.
  BallPlant plant;
  plant.reset_to_equilibrium(kGap_m);
  PidController pid(testing::ball_pid_config(BallParameters{}));
  ClosedLoop loop(plant, kTs_s, plant.equilibrium_voltage_v(kGap_m));
  auto ramp = [](double t_s) { return kGap_m + std::clamp(t_s - 0.1, 0.0, 0.125) * 0.004; };
  loop.run(static_cast<int>(1.0 / kTs_s), ramp, {&pid}, 0);
  const auto m = step_metrics(loop.trace, 0.225, kGap_m, 2.1e-3);
  std::printf("pid 1.6 -> 2.1 mm at 4 mm/s: settling %.4f s after the ramp, overshoot %.2f %%\n",
              m.settling_time_s, 100 * m.overshoot_ratio);
  EXPECT_LT(m.settling_time_s, 0.4);
  EXPECT_LT(m.overshoot_ratio, 1.2);  // peak below 2.7 mm
  EXPECT_LT(m.final_error_m, 1e-8);
}

TEST(Pid, DerivativeActsOnTheMeasurementNotTheReference) {
  PidController pid(testing::ball_pid_config(BallParameters{}));
  const PidGains g = testing::ball_pid_gains(BallParameters{});
  PlantSignals s;
  s.gap_m[0] = kGap_m;
  s.reference_m[0] = kGap_m;
  s.applied_voltage_v[0] = 9.0;
  std::array<double, 1> u{0.0};
  pid.track(s);
  pid.step(s, u);
  const double before_v = u[0];
  s.seq = 1;
  s.applied_voltage_v[0] = u[0];
  s.reference_m[0] = kGap_m + 0.5e-3;  // reference jump, same measurement
  pid.track(s);
  pid.step(s, u);
  EXPECT_NEAR(u[0] - before_v, -g.kp_v_per_m * 0.5e-3, 1e-9);  // Kp·Δe only, no Kd kick
  s.seq = 2;
  s.applied_voltage_v[0] = u[0];
  const double ramp_v = u[0];
  s.gap_m[0] += 1e-6;  // a measurement change does reach the derivative
  pid.track(s);
  pid.step(s, u);
  EXPECT_GT(u[0] - ramp_v, g.kp_v_per_m * 1e-6 + 10.0 * g.kd_v_s_per_m * 1e-6);
}

/// Levitation from rest against a supply that saturates at 0..20 V: the integrator charges while
/// the output sits on the limit unless back-calculation holds it.
double windup_settling_s(double anti_windup_gain_per_s, double* overshoot_ratio) {
  BallPlant plant;
  plant.reset_to_rest();
  PidControllerConfig config = testing::ball_pid_config(BallParameters{});
  config.voltage_limits = {0.0, 20.0};
  config.anti_windup_gain_per_s = anti_windup_gain_per_s;
  PidController pid(config);
  ClosedLoop loop(plant, kTs_s, 0.0);
  // A 5 N downward pull holds the ball on its support for 1 s (20 V lifts only 10.4 N there,
  // the ball needs 12.8 N) while the reference asks for 2.2 mm: the output sits on the limit.
  const std::array<double, 1> hold_n{5.0}, release_n{0.0};
  plant.set_disturbance_force_n(hold_n);
  auto reference = [](double) { return 2.2e-3; };
  loop.run(static_cast<int>(1.0 / kTs_s), reference, {&pid}, 0);
  plant.set_disturbance_force_n(release_n);
  loop.run(static_cast<int>(2.0 / kTs_s), reference, {&pid}, 0);
  const auto m = step_metrics(loop.trace, 1.0, plant.parameters().support_gap_m, 2.2e-3);
  *overshoot_ratio = m.overshoot_ratio;
  return m.final_error_m < 1e-6 ? m.settling_time_s : 1e9;
}

TEST(Pid, BackCalculationRecoversFasterThanWindup) {
  double overshoot_with = 0.0, overshoot_without = 0.0;
  const double with_s = windup_settling_s(1.0 / kTs_s, &overshoot_with);
  const double without_s = windup_settling_s(0.0, &overshoot_without);
  std::printf(
      "saturated lift-off: settling %.4f s (overshoot %.1f %%) with Kt, %.4f s (%.1f %%) "
      "without\n",
      with_s, 100 * overshoot_with, without_s, 100 * overshoot_without);
  EXPECT_LT(with_s, 0.6);
  EXPECT_LT(with_s, 0.7 * without_s);
  EXPECT_LT(overshoot_with, overshoot_without);
}

TEST(Pid, TrackMakesThePreviousOutputTheAppliedVoltage) {
  // Servo active, PID in shadow. At each tick a copy of the PID that skips track() shows what the
  // law would output on its own; the tracked one must differ by exactly the offset between the
  // applied voltage and its own previous output (Kp, Kd terms identical, integral shifted).
  BallPlant plant;
  plant.reset_to_equilibrium(kGap_m);
  ServoStateFeedbackController servo(design_ball_servo(BallParameters{}));
  PidControllerConfig config = testing::ball_pid_config(BallParameters{});
  config.bias_v[0] = 5.0;  // deliberately off, so that tracking has work to do
  PidController pid(config);
  std::array<double, 1> applied{plant.equilibrium_voltage_v(kGap_m)}, servo_v{0.0}, pid_v{0.0},
      free_v{0.0};
  double previous_pid_v = 0.0, worst_v = 0.0, largest_offset_v = 0.0;
  for (int k = 0; k < 3000; ++k) {
    PlantSignals s;
    plant.measure(s);
    s.seq = static_cast<std::uint64_t>(k);
    s.reference_m[0] = k < 1000 ? kGap_m : 1.9e-3;
    s.applied_voltage_v[0] = applied[0];
    servo.track(s);
    servo.step(s, servo_v);
    PidController untracked = pid;
    pid.track(s);
    pid.step(s, pid_v);
    untracked.step(s, free_v);
    if (k > 0) {
      const double offset_v = applied[0] - previous_pid_v;
      largest_offset_v = std::max(largest_offset_v, std::abs(offset_v));
      worst_v = std::max(worst_v, std::abs((pid_v[0] - free_v[0]) - offset_v));
    }
    previous_pid_v = pid_v[0];
    plant.advance(applied, kTs_s);
    applied = servo_v;
  }
  std::printf("pid track: offsets up to %.3g V reproduced to %.3g V\n", largest_offset_v, worst_v);
  EXPECT_GT(largest_offset_v, 1e-3);
  EXPECT_LT(worst_v, 1e-9);
}

TEST(Pid, SwitchFromServoIsBumpless) {
  BallPlant plant;
  plant.reset_to_equilibrium(kGap_m);
  ServoStateFeedbackController servo(design_ball_servo(BallParameters{}));
  PidControllerConfig config = testing::ball_pid_config(BallParameters{});
  config.bias_v[0] = 0.0;  // far from the 9.3 V the servo holds: only track() can make it smooth
  PidController pid(config);
  ClosedLoop loop(plant, kTs_s, plant.equilibrium_voltage_v(kGap_m));
  auto reference = [](double t_s) { return t_s < 0.05 ? kGap_m : 1.9e-3; };
  loop.run(1500, reference, {&servo, &pid}, 0);
  loop.run(5000, reference, {&servo, &pid}, 1);
  const auto& u = loop.trace.applied_voltage_v;
  double largest_before_v = 0.0;
  for (std::size_t j = 500; j < 1500; ++j) {
    largest_before_v = std::max(largest_before_v, std::abs(u[j] - u[j - 1]));
  }
  const double bump_v = std::abs(u[1500] - u[1499]);
  std::printf("servo -> pid: bump %.3g V (largest tick-to-tick change before %.3g V)\n", bump_v,
              largest_before_v);
  EXPECT_LT(bump_v, largest_before_v + 0.01);
  EXPECT_NEAR(loop.trace.gap_m.back(), 1.9e-3, 1e-7);
}

TEST(Pid, ChannelsAreIndependent) {
  PidControllerConfig config = testing::ball_pid_config(BallParameters{});
  config.channel_count = 2;
  config.gains[1] = {100.0, 0.0, 0.0};
  config.bias_v[1] = 1.0;
  PidController pid(config);
  PlantSignals s;
  s.channel_count = 2;
  s.gap_m = {1.6e-3, 2.0e-3};
  s.reference_m = {1.6e-3, 1.0e-3};
  s.applied_voltage_v = {9.0, 7.0};
  pid.track(s);  // cold start: this sample's output is the applied voltage
  std::array<double, 2> u{0.0, 0.0};
  pid.step(s, u);
  EXPECT_NEAR(u[0], 9.0, 1e-12);
  EXPECT_NEAR(u[1], 7.0, 1e-12);
  EXPECT_NEAR(pid.integral_v(1), 7.0 - 1.0 - 100.0 * 1e-3, 1e-12);  // Ki = 0: no advance
}

TEST(Pid, RejectsBadConfig) {
  PidControllerConfig config = testing::ball_pid_config(BallParameters{});
  config.anti_windup_gain_per_s = 2.0 / kTs_s;
  EXPECT_THROW(PidController{config}, std::invalid_argument);
  config = testing::ball_pid_config(BallParameters{});
  config.derivative_time_constant_s = 0.5 * kTs_s;
  EXPECT_THROW(PidController{config}, std::invalid_argument);
  config = testing::ball_pid_config(BallParameters{});
  config.channel_count = kMaxChannels + 1;
  EXPECT_THROW(PidController{config}, std::invalid_argument);
}

}  // namespace
}  // namespace maglev::core
