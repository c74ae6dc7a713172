// Closed loops of the NONLINEAR ball (voltage-driven, RK4) with the discrete controllers at
// Ts = 100 µs and the one-sample delay: the behaviour paper 000 reports, checked end to end.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>

#include "core/ball/ball_designs.h"
#include "core/ball/ball_plant.h"
#include "core/ball/pd_controller.h"
#include "core/servo_state_feedback.h"
#include "tests/core/closed_loop.h"

namespace maglev::core {
namespace {

using testing::ClosedLoop;
using testing::step_metrics;
using testing::StepMetrics;

constexpr double kTs_s = 1e-4;
constexpr double kOperatingGap_m = 1.6e-3;
constexpr double kStepGap_m = 2.1e-3;
constexpr double kStepTime_s = 0.1;

double step_reference(double t_s) { return t_s < kStepTime_s ? kOperatingGap_m : kStepGap_m; }

StepMetrics run_step(Controller& controller, const char* name) {
  BallPlant plant;
  plant.reset_to_equilibrium(kOperatingGap_m);
  ClosedLoop loop(plant, kTs_s, plant.equilibrium_voltage_v(kOperatingGap_m));
  loop.run(static_cast<int>(1.3 / kTs_s), step_reference, {&controller}, 0);
  const StepMetrics m = step_metrics(loop.trace, kStepTime_s, kOperatingGap_m, kStepGap_m);
  const auto [vmin, vmax] =
      std::minmax_element(loop.trace.applied_voltage_v.begin(), loop.trace.applied_voltage_v.end());
  std::printf(
      "%s 1.6 -> 2.1 mm: 2%% settling %.4f s, overshoot %.3f %%, final error %.3g m, "
      "voltage %.2f .. %.2f V\n",
      name, m.settling_time_s, 100 * m.overshoot_ratio, m.final_error_m, *vmin, *vmax);
  // Before the step the loop must hold the equilibrium exactly (no start-up transient).
  EXPECT_NEAR(loop.trace.gap_m[static_cast<std::size_t>(0.09 / kTs_s)], kOperatingGap_m, 1e-8);
  return m;
}

TEST(ClosedLoop, ServoStepResponse) {
  ServoStateFeedbackController servo(design_ball_servo(BallParameters{}));
  const StepMetrics m = run_step(servo, "servo");
  EXPECT_GT(m.settling_time_s, 0.05);
  EXPECT_LT(m.settling_time_s, 0.2);
  EXPECT_LT(m.overshoot_ratio, 0.05);
  EXPECT_LT(m.final_error_m, 1e-6);
}

TEST(ClosedLoop, PdStepResponse) {
  PdController pd(design_ball_pd(BallParameters{}));
  const StepMetrics m = run_step(pd, "pd");
  EXPECT_GT(m.settling_time_s, 0.03);
  EXPECT_LT(m.settling_time_s, 0.2);
  // The poles are placed at 1.6 mm; at 2.1 mm Ki falls to 12.8 N/A and Kx to 7.4 kN/m, so the
  // damping drops from 0.86 to about 0.75 and the nonlinear step overshoots a few per cent.
  EXPECT_LT(m.overshoot_ratio, 0.08);
  EXPECT_LT(m.final_error_m, 1e-6);  // zero static error on the nominal model
}

// From rest on the support (3.0 mm, zero current) a reference ramp to 1.6 mm over 0.5 s lifts
// the ball; the loop starts with both the applied voltage and the controller state at zero.
void run_levitation(Controller& controller, const char* name) {
  BallPlant plant;
  plant.reset_to_rest();
  const double support_m = plant.parameters().support_gap_m;
  auto ramp = [support_m](double t_s) {
    const double fraction = std::clamp(t_s / 0.5, 0.0, 1.0);
    return support_m + fraction * (kOperatingGap_m - support_m);
  };
  ClosedLoop loop(plant, kTs_s, 0.0);
  loop.run(static_cast<int>(2.0 / kTs_s), ramp, {&controller}, 0);
  double lift_off_s = -1.0;
  for (std::size_t j = 0; j < loop.trace.t_s.size(); ++j) {
    if (loop.trace.gap_m[j] < support_m) {
      lift_off_s = loop.trace.t_s[j];
      break;
    }
  }
  const auto vmax =
      *std::max_element(loop.trace.applied_voltage_v.begin(), loop.trace.applied_voltage_v.end());
  std::printf(
      "%s levitation: lift-off at %.4f s, min gap %.3f mm, final gap %.6f mm, peak %.2f V\n", name,
      lift_off_s, 1e3 * loop.min_gap_m, 1e3 * plant.state().gap_m, vmax);
  EXPECT_GE(lift_off_s, 0.0);
  EXPECT_FALSE(plant.is_landed());
  EXPECT_GT(loop.min_gap_m, 0.5e-3);  // never near the magnet face
  EXPECT_NEAR(plant.state().gap_m, kOperatingGap_m, 1e-6);
  // It holds: the last 0.5 s stay within 1 µm.
  for (std::size_t j = loop.trace.t_s.size() - 5000; j < loop.trace.t_s.size(); ++j) {
    ASSERT_NEAR(loop.trace.gap_m[j], kOperatingGap_m, 1e-6) << "t = " << loop.trace.t_s[j];
  }
}

TEST(ClosedLoop, ServoLevitatesFromRest) {
  ServoStateFeedbackController servo(design_ball_servo(BallParameters{}));
  run_levitation(servo, "servo");
}

TEST(ClosedLoop, PdLevitatesFromRest) {
  PdController pd(design_ball_pd(BallParameters{}));
  run_levitation(pd, "pd");
}

// PD active through a reference step, servo in standby (shadow), then a switch to the servo.
// Returns the change of the applied voltage at the switch tick.
double switch_bump_v(bool standby_tracks, double* final_gap_m = nullptr) {
  BallPlant plant;
  plant.reset_to_equilibrium(kOperatingGap_m);
  PdController pd(design_ball_pd(BallParameters{}));
  ServoStateFeedbackController servo(design_ball_servo(BallParameters{}));
  ClosedLoop loop(plant, kTs_s, plant.equilibrium_voltage_v(kOperatingGap_m));
  const std::vector<Controller*> controllers{&pd, &servo};
  const int switch_tick = static_cast<int>(0.6 / kTs_s);
  loop.run(switch_tick, step_reference, controllers, 0, standby_tracks);
  loop.run(static_cast<int>(0.6 / kTs_s), step_reference, controllers, 1);
  const auto n = static_cast<std::size_t>(switch_tick);
  const auto& u = loop.trace.applied_voltage_v;
  if (final_gap_m != nullptr) *final_gap_m = plant.state().gap_m;
  // Tick-to-tick change just before the switch, for scale.
  std::printf(
      "switch PD -> servo (%s): applied %.6f V -> %.6f V (bump %.3g V; previous tick "
      "changed %.3g V)\n",
      standby_tracks ? "tracking" : "no track()", u[n - 1], u[n], u[n] - u[n - 1],
      u[n - 1] - u[n - 2]);
  return std::abs(u[n] - u[n - 1]);
}

TEST(ClosedLoop, TrackMakesTheSwitchBumpless) {
  const double range_v = VoltageLimits{}.range_v();
  double final_gap_m = 0.0;
  const double bump_v = switch_bump_v(true, &final_gap_m);
  EXPECT_LT(bump_v, 0.01 * range_v);
  EXPECT_NEAR(final_gap_m, kStepGap_m, 1e-6);
  // The same switch without track(): the standby servo's state is unrelated to the plant's input.
  const double untracked_bump_v = switch_bump_v(false);
  EXPECT_GT(untracked_bump_v, 0.05 * range_v);
}

// track() on the active controller: a no-op without clamping (identical trajectories) ...
TEST(ClosedLoop, TrackIsANoOpForTheUnclampedActiveController) {
  auto run = [](bool call_track) {
    BallPlant plant;
    plant.reset_to_equilibrium(kOperatingGap_m);
    ServoStateFeedbackController servo(design_ball_servo(BallParameters{}));
    ClosedLoop loop(plant, kTs_s, plant.equilibrium_voltage_v(kOperatingGap_m));
    // Cold start: the first track() initialises the integrator from the applied voltage; without
    // track() reset() state (w = 0) gives the same command at the equilibrium.
    loop.run(5000, step_reference, {&servo}, 0, call_track);
    return loop.trace;
  };
  const auto with = run(true);
  const auto without = run(false);
  double max_difference_m = 0.0;
  for (std::size_t j = 0; j < with.gap_m.size(); ++j) {
    max_difference_m = std::max(max_difference_m, std::abs(with.gap_m[j] - without.gap_m[j]));
  }
  EXPECT_LT(max_difference_m, 1e-12);
  const auto [vmin, vmax] =
      std::minmax_element(with.applied_voltage_v.begin(), with.applied_voltage_v.end());
  EXPECT_GT(*vmin, VoltageLimits{}.min_v);  // really unclamped
  EXPECT_LT(*vmax, VoltageLimits{}.max_v);
}

// ... and back-calculation anti-windup with clamping. Held signals with a 1 mm error drive the
// integrator until the output sits at the lower limit for 0.5 s; then the error reverses. With
// track() the integrator stopped where the output reached the limit, so the controller leaves
// saturation at once; without it the wound-up integrator keeps it saturated for a long time.
TEST(ServoController, TrackIsBackCalculationAntiWindup) {
  const ServoStateFeedbackConfig config = design_ball_servo(BallParameters{});
  auto saturated_ticks_after_reversal = [&config](bool call_track) {
    ServoStateFeedbackController servo(config);
    PlantSignals s;
    s.channel_count = 1;
    s.gap_m[0] = config.operating_gap_m;
    s.coil_current_a[0] = config.operating_current_a;
    s.applied_voltage_v[0] = config.coil_resistance_ohm * config.operating_current_a;
    std::array<double, 1> command{0.0};
    auto tick = [&](double reference_m) {
      s.reference_m[0] = reference_m;
      if (call_track) servo.track(s);
      servo.step(s, command);
      s.applied_voltage_v[0] = command[0];  // the servo is active
      ++s.seq;
      return command[0];
    };
    for (int k = 0; k < 6000; ++k) tick(config.operating_gap_m + 1e-3);
    EXPECT_DOUBLE_EQ(command[0], config.voltage_limits.min_v);
    int saturated = 0;
    while (saturated < 10000 &&
           tick(config.operating_gap_m - 1e-3) <= config.voltage_limits.min_v) {
      ++saturated;
    }
    return saturated;
  };
  const int with_track = saturated_ticks_after_reversal(true);
  const int without_track = saturated_ticks_after_reversal(false);
  std::printf("ticks still saturated after the error reverses: %d with track(), %d without\n",
              with_track, without_track);
  EXPECT_LE(with_track, 1);
  EXPECT_GT(without_track, 1000);
}

}  // namespace
}  // namespace maglev::core
