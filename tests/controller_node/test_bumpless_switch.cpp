// Bumpless takeover through the hosts, the way the plant runs them: a PD drives a simulated ball
// while a servo host answers every sample in standby, tracking the voltage the PD makes the plant
// apply; at tick N the plant names the servo, and u_N (the servo's answer to sample N−1) must
// continue u_{N−1} (the PD's answer to N−2) without a bump.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>

#include "host_test_util.h"
#include "transport/wire_types.h"

namespace maglev::controller_node {
namespace {

struct SwitchRun {
  double bump_v = 0.0;             ///< |u_N − u_{N−1}|
  double max_step_before_v = 0.0;  ///< largest |u_k − u_{k−1}| in the settled window before N
  double final_gap_m = 0.0;
  std::uint32_t servo_flags_before = 0, servo_flags_after = 0;
};

/// `servo_tracks_plant`: when false, the standby servo is told that its own previous answer was
/// applied, which makes its track() a no-op: a shadow controller that does not follow the plant.
SwitchRun run_switch(bool servo_tracks_plant) {
  const config::ControllerConfig pd_config =
      config::load_controller(std::string(MAGLEV_SOURCE_DIR) + "/config/controllers/ball_pd.yaml");
  const config::RigConfig rig = config::load_design_rig(pd_config);
  core::BallPlant plant(rig.ball);
  plant.reset_to_equilibrium(1.6e-3);

  ControllerHost pd(testing::shipped_controller("ball_pd.yaml"), "pd");
  ControllerHost servo(testing::shipped_controller("ball_servo.yaml"), "servo");
  const double ts = rig.sample_period_s;
  const std::uint64_t switch_at = 4000;  // 0.4 s: the PD has settled on the 1.5 mm reference
  const std::uint64_t end = 9000;
  // Off the servo's operating gap, so its integrator must hold a non-zero value after takeover.
  auto reference_m = [&](std::uint64_t k) { return k * ts < 0.05 ? 1.6e-3 : 1.5e-3; };

  SwitchRun run;
  double applied_v = plant.equilibrium_voltage_v(1.6e-3);
  double previous_applied_v = applied_v;
  double pd_answer_v = applied_v, servo_answer_v = applied_v;  // answers to the previous sample
  for (std::uint64_t k = 0; k < end; ++k) {
    const bool servo_active = k >= switch_at;
    // PROTOCOL.md: u_k is the active controller's answer to sample k−1.
    if (k > 0) applied_v = servo_active ? servo_answer_v : pd_answer_v;
    if (k == switch_at) run.bump_v = std::abs(applied_v - previous_applied_v);
    if (k > switch_at - 1000 && k < switch_at) {
      run.max_step_before_v =
          std::max(run.max_step_before_v, std::abs(applied_v - previous_applied_v));
    }
    const std::uint32_t active_key = servo_active ? servo.key() : pd.key();
    const wire::PlantSample sample =
        testing::sample_of(plant, k, reference_m(k), applied_v, active_key);
    if (const auto* c = pd.on_sample(sample, 0)) pd_answer_v = c->voltage_v()[0];
    {
      wire::PlantSample servo_view = sample;
      if (!servo_tracks_plant && !servo_active && k > 0) {
        servo_view.applied_voltage_v()[0] = servo_answer_v;
      }
      const auto* c = servo.on_sample(servo_view, 0);
      EXPECT_NE(c, nullptr) << "tick " << k;
      if (c != nullptr) {
        servo_answer_v = c->voltage_v()[0];
        if (k == switch_at - 1) run.servo_flags_before = c->flags();
        if (k == switch_at) run.servo_flags_after = c->flags();
      }
    }
    const std::array<double, 1> u{applied_v};
    plant.advance(u, ts);
    previous_applied_v = applied_v;
  }
  run.final_gap_m = plant.state().gap_m;
  return run;
}

TEST(BumplessSwitch, StandbyServoTakesOverFromPdWithoutABump) {
  const SwitchRun run = run_switch(true);
  const double range_v = 60.0;  // ball_servo.yaml limits: −30 … 30 V
  EXPECT_LT(run.bump_v, 0.01 * range_v);
  // Not larger than the tick-to-tick changes of the settled loop itself (plus a margin).
  EXPECT_LT(run.bump_v, run.max_step_before_v + 0.01);
  EXPECT_EQ(run.servo_flags_before, wire::COMMAND_FLAG_TRACKING);
  EXPECT_EQ(run.servo_flags_after, wire::COMMAND_FLAG_ACTIVE | wire::COMMAND_FLAG_TRACKING);
  // And the servo keeps the ball on the reference afterwards.
  EXPECT_NEAR(run.final_gap_m, 1.5e-3, 5e-6);
}

TEST(BumplessSwitch, WithoutTrackingTheSameSwitchBumps) {
  // The same run with a shadow servo that does not follow the applied voltage: its integrator
  // disagrees with the PD's operating current, so taking over jumps. This is what the test above
  // would see if the host skipped track() or passed it the wrong voltage.
  const SwitchRun tracked = run_switch(true);
  const SwitchRun untracked = run_switch(false);
  EXPECT_GT(untracked.bump_v, 0.01 * 60.0);
  EXPECT_GT(untracked.bump_v, 10.0 * tracked.bump_v);
  std::printf("bump at the switch: tracked %.4f V, untracked %.4f V\n", tracked.bump_v,
              untracked.bump_v);
}

}  // namespace
}  // namespace maglev::controller_node
