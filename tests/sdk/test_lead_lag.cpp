// The example plugin's law (examples/my_controller/lead_lag.*) with the gains its lead_lag.yaml
// ships, on the rig it names: the closed loop its build() checks, the nonlinear ball with the
// one-tick delay next to the built-in PD (config/controllers/ball_pd.yaml), bumpless take-over,
// anti-windup and no allocation. The example is compiled here from its sources; the same files
// are built against the installed SDK in test_sdk_install.cpp.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>

#include "config/controller_config.h"
#include "config/controller_registry.h"
#include "config/rig_config.h"
#include "core/ball/ball_plant.h"
#include "examples/my_controller/lead_lag.h"
#include "tests/common/limit_malloc.h"
#include "tests/core/closed_loop.h"

namespace my_controller {
namespace {

namespace core = maglev::core;
namespace config = maglev::config;
using core::testing::ClosedLoop;
using core::testing::step_metrics;
using core::testing::StepMetrics;

const std::string kExample = std::string(MAGLEV_SOURCE_DIR) + "/examples/my_controller/";

struct Example {
  LeadLagGains gains;
  config::RigConfig rig;
  core::LinearModel model;
  double ts = 0.0;
  core::VoltageLimits limits;
};

/// The example's YAML as shipped: its gains, its rig, that rig's linearisation (what the host
/// hands a plugin as RigView::model_linearization).
Example shipped_example() {
  const YAML::Node file = YAML::LoadFile(kExample + "lead_lag.yaml");
  const YAML::Node d = file["design"];
  Example e;
  e.gains.gain_a_per_m = d["gain_a_per_m"].as<double>();
  e.gains.lead_zero_rad_s = d["lead_zero_rad_s"].as<double>();
  e.gains.lead_pole_rad_s = d["lead_pole_rad_s"].as<double>();
  e.gains.lag_zero_rad_s = d["lag_zero_rad_s"].as<double>();
  e.gains.lag_pole_rad_s = d["lag_pole_rad_s"].as<double>();
  e.gains.current_loop_bandwidth_rad_s = d["current_loop_bandwidth_rad_s"].as<double>();
  e.rig = config::load_rig(kExample + file["rig"].as<std::string>());
  e.model = config::linearize_rig(e.rig);
  e.ts = file["sample_period_s"].as<double>();
  e.limits = {file["limits"]["voltage_min_v"].as<double>(),
              file["limits"]["voltage_max_v"].as<double>()};
  return e;
}

std::unique_ptr<core::Controller> shipped_pd() {
  const config::ControllerConfig pd =
      config::load_controller(std::string(MAGLEV_SOURCE_DIR) + "/config/controllers/ball_pd.yaml");
  return config::make_controller(pd, config::load_design_rig(pd));
}

core::BallPlant plant_of(const config::RigConfig& rig) {
  return core::BallPlant(rig.ball, rig.actuator);
}

TEST(LeadLagExample, TheShippedGainsGiveAStableLoopWithThePdsDominantPair) {
  const Example e = shipped_example();
  ASSERT_EQ(e.ts, e.rig.sample_period_s);
  const auto law = design_lead_lag(e.gains, e.model, e.ts, e.limits);
  const auto poles = closed_loop_poles(*law, e.model);
  EXPECT_LT(poles.spectral_radius, 1.0);
  // What lead_lag.yaml says: -50 +/- 30.5j, -426 and the lag's -9.6 rad/s (as s = ln(z)/Ts).
  std::vector<std::complex<double>> s(poles.s.begin(), poles.s.end());
  auto near = [&](std::complex<double> want, double tolerance) {
    return std::any_of(s.begin(), s.end(),
                       [&](std::complex<double> p) { return std::abs(p - want) < tolerance; });
  };
  EXPECT_TRUE(near({-50.0, 30.5}, 1.0));
  EXPECT_TRUE(near({-50.0, -30.5}, 1.0));
  EXPECT_TRUE(near({-426.0, 0.0}, 5.0));
  EXPECT_TRUE(near({-9.6, 0.0}, 0.2));
  for (const auto& p : s) std::printf("closed-loop pole %.2f %+.2fj rad/s\n", p.real(), p.imag());
}

TEST(LeadLagExample, GainsThatCannotHoldTheBallAreRefusedNamingThePoles) {
  const Example e = shipped_example();
  // Too little gain for the magnet's negative stiffness (K·Ki < Kx): a real pole > 0.
  LeadLagGains weak = e.gains;
  weak.gain_a_per_m = 300.0;
  try {
    design_lead_lag(weak, e.model, e.ts, e.limits);
    ADD_FAILURE() << "K = 300 A/m was accepted";
  } catch (const std::runtime_error& error) {
    const std::string what = error.what();
    EXPECT_NE(what.find("unstable"), std::string::npos) << what;
    EXPECT_NE(what.find("rad/s"), std::string::npos) << what;
  }
  // 28 times the shipped gain pushes the crossover where the 1500 rad/s current loop, the
  // sample-and-hold and the one-tick delay leave no phase: an oscillation near 1100 rad/s.
  LeadLagGains fast = e.gains;
  fast.gain_a_per_m = 20000.0;
  EXPECT_THROW(design_lead_lag(fast, e.model, e.ts, e.limits), std::runtime_error);
}

TEST(LeadLagExample, TheCheckedLawIsTheOneThatRuns) {
  // step() on random gaps and currents at r = X, without clamping, against law(): what
  // check_closed_loop() judged is what runs on the 10 kHz path.
  const Example e = shipped_example();
  const auto law = design_lead_lag(e.gains, e.model, e.ts, {-1e6, 1e6});
  const auto ss = law->law();
  const BallOperatingPoint op = ball_operating_point(e.model);
  std::mt19937 random(17);
  std::normal_distribution<double> gap(0.0, 1e-4), current(0.0, 0.1);
  Eigen::Vector2d x = Eigen::Vector2d::Zero();
  core::PlantSignals s;
  s.channel_count = 1;
  s.reference_m[0] = op.gap_m;
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector2d u(gap(random), current(random));
    s.seq = static_cast<std::uint64_t>(k);
    s.gap_m[0] = op.gap_m + u[0];
    s.coil_current_a[0] = op.current_a + u[1];
    std::array<double, 1> v{};
    law->step(s, v);
    const Eigen::MatrixXd deviation_v = ss.Cd * x + ss.Dd * u;
    const double expected_v = deviation_v(0, 0) + op.coil_resistance_ohm * op.current_a;
    ASSERT_NEAR(v[0], expected_v, 1e-9 * (1.0 + std::abs(expected_v))) << "tick " << k;
    x = ss.Ad * x + ss.Bd * u;
  }
}

/// A 0.5 mm step on the nonlinear ball from equilibrium at the operating gap, as
/// tests/core/test_closed_loop.cpp runs the built-in laws.
StepMetrics run_step(core::Controller& law, const config::RigConfig& rig, double step_m,
                     const char* name) {
  core::BallPlant plant = plant_of(rig);
  const double gap_m = rig.ball.operating_gap_m;
  plant.reset_to_equilibrium(gap_m);
  ClosedLoop loop(plant, rig.sample_period_s, plant.equilibrium_voltage_v(gap_m));
  const double step_at_s = 0.1;
  loop.run(
      static_cast<int>(1.6 / rig.sample_period_s),
      [&](double t_s) { return t_s < step_at_s ? gap_m : gap_m + step_m; }, {&law}, 0);
  const StepMetrics m = step_metrics(loop.trace, step_at_s, gap_m, gap_m + step_m);
  std::printf("%-8s %+.1f mm: 2%% settling %.4f s, overshoot %.2f %%, final error %.2g m\n", name,
              step_m * 1e3, m.settling_time_s, 100 * m.overshoot_ratio, m.final_error_m);
  return m;
}

TEST(LeadLagExample, StepsOnTheNonlinearBallSettleLikeThePd) {
  const Example e = shipped_example();
  auto pd = shipped_pd();
  for (const double step_m : {5e-4, -5e-4}) {
    const auto law = design_lead_lag(e.gains, e.model, e.ts, e.limits);
    const StepMetrics lead_lag = run_step(*law, e.rig, step_m, "lead_lag");
    pd->reset();
    const StepMetrics reference = run_step(*pd, e.rig, step_m, "pd");
    EXPECT_LT(lead_lag.settling_time_s, 1.25 * reference.settling_time_s) << step_m;
    EXPECT_LT(lead_lag.settling_time_s, 0.15) << step_m;
    EXPECT_LT(lead_lag.overshoot_ratio, 0.05) << step_m;
    EXPECT_LT(lead_lag.final_error_m, 1e-7) << step_m;
  }
}

TEST(LeadLagExample, TheLagHoldsTheGapWhenTheBallIsHeavierThanTheModel) {
  // The feedforward assumes the rig file's mass. With 10 % more the PD settles where its static
  // stiffness Kp·Ki − Kx (2.7 kN/m) balances the missing force; the lead-lag's lag makes its
  // stiffness 4·K·Ki − Kx (39 kN/m) at DC. The plant starts at 1.6 mm, held; the error after 1.5 s.
  const Example e = shipped_example();
  config::RigConfig heavy = e.rig;
  heavy.ball.mass_kg *= 1.1;
  auto final_error = [&](core::Controller& law) {
    core::BallPlant plant = plant_of(heavy);
    const double gap_m = heavy.ball.operating_gap_m;
    plant.reset_to_equilibrium(gap_m);
    ClosedLoop loop(plant, e.ts, plant.equilibrium_voltage_v(gap_m));
    loop.run(
        static_cast<int>(1.5 / e.ts), [&](double) { return gap_m; }, {&law}, 0);
    return std::abs(loop.trace.gap_m.back() - gap_m);
  };
  const auto law = design_lead_lag(e.gains, e.model, e.ts, e.limits);
  auto pd = shipped_pd();
  const double lead_lag_m = final_error(*law), pd_m = final_error(*pd);
  std::printf("10 %% heavier ball: static error lead_lag %.3g m, pd %.3g m\n", lead_lag_m, pd_m);
  EXPECT_GT(pd_m, 1e-4);
  EXPECT_LT(lead_lag_m, pd_m / 4.0);
}

TEST(LeadLagExample, InStandbyItTracksThePdAndTakesOverWithoutABump) {
  const Example e = shipped_example();
  core::BallPlant plant = plant_of(e.rig);
  const double gap_m = e.rig.ball.operating_gap_m;
  plant.reset_to_equilibrium(gap_m);
  auto pd = shipped_pd();
  const auto law = design_lead_lag(e.gains, e.model, e.ts, e.limits);
  ClosedLoop loop(plant, e.ts, plant.equilibrium_voltage_v(gap_m));
  // PD active through a 0.3 mm step, so the laws disagree while the lead-lag shadows; the switch
  // comes at 0.15 s, mid-transient; then the lead-lag alone.
  auto reference = [&](double t_s) { return t_s < 0.05 ? gap_m : gap_m + 3e-4; };
  loop.run(static_cast<int>(0.15 / e.ts), reference, {pd.get(), law.get()}, 0);
  const std::size_t switch_at = loop.trace.t_s.size();
  loop.run(static_cast<int>(0.6 / e.ts), reference, {pd.get(), law.get()}, 1);
  const auto& v = loop.trace.applied_voltage_v;
  double pd_steps_v = 0.0;  // the largest tick-to-tick change under the PD around the switch
  for (std::size_t k = switch_at - 200; k < switch_at; ++k) {
    pd_steps_v = std::max(pd_steps_v, std::abs(v[k] - v[k - 1]));
  }
  const double bump_v = std::abs(v[switch_at] - v[switch_at - 1]);
  std::printf("switch pd -> lead_lag: %.4f V at the switch, PD's own steps up to %.4f V\n", bump_v,
              pd_steps_v);
  EXPECT_LT(bump_v, 2.0 * pd_steps_v + 1e-3);
  EXPECT_NEAR(loop.trace.gap_m.back(), gap_m + 3e-4, 1e-7);
}

TEST(LeadLagExample, ClampedByThePlantItDoesNotWindUp) {
  // The ball on its support (3 mm), the reference at 1.6 mm, and the plant's guard capping the
  // coil at 5 V for 0.5 s: too little to lift it, so the command saturates and the error stays
  // 1.4 mm. track() sees the capped voltage and keeps the lag where that voltage puts it: once
  // the cap goes, the ball lifts at the lag's pace and settles without overshoot. Without
  // track() the lag has integrated 0.5 s of error and slams the ball into the magnet face.
  const Example e = shipped_example();
  auto lift = [&](bool call_track) {
    core::BallPlant plant = plant_of(e.rig);
    plant.reset_to_rest();
    const auto law = design_lead_lag(e.gains, e.model, e.ts, e.limits);
    core::PlantSignals s;
    double applied_v = 0.0, min_gap_m = 1.0;
    for (int k = 0; k < static_cast<int>(3.0 / e.ts); ++k) {
      plant.measure(s);
      s.seq = static_cast<std::uint64_t>(k);
      s.reference_m[0] = e.rig.ball.operating_gap_m;
      s.applied_voltage_v[0] = applied_v;
      if (call_track) law->track(s);
      std::array<double, 1> command{};
      law->step(s, command);
      const std::array<double, 1> u{applied_v};
      plant.advance(u, e.ts);
      min_gap_m = std::min(min_gap_m, plant.state().gap_m);
      const double cap_v = k * e.ts < 0.5 ? 5.0 : e.rig.limits.voltage_max_v;
      applied_v = std::min(command[0], cap_v);
    }
    return std::pair{min_gap_m, plant.state().gap_m};
  };
  const auto [tracked_min_m, tracked_final_m] = lift(true);
  const auto [wound_min_m, wound_final_m] = lift(false);
  std::printf("after 0.5 s clamped: closest approach %.3f mm with track(), %.3f mm without\n",
              tracked_min_m * 1e3, wound_min_m * 1e3);
  EXPECT_GT(tracked_min_m, 1.6e-3 - 0.1e-3);
  EXPECT_NEAR(tracked_final_m, 1.6e-3, 1e-6);
  EXPECT_LT(wound_min_m, 0.1e-3) << "the test shows nothing: without track() it held too";
  (void)wound_final_m;
}

TEST(LeadLagExample, StepAndTrackAllocateNothing) {
  const Example e = shipped_example();
  core::BallPlant plant = plant_of(e.rig);
  plant.reset_to_equilibrium(e.rig.ball.operating_gap_m);
  const auto law = design_lead_lag(e.gains, e.model, e.ts, e.limits);
  core::PlantSignals s;
  std::array<double, 1> v{plant.equilibrium_voltage_v(e.rig.ball.operating_gap_m)};
  std::uint64_t seq = 0;
  maglev::testing::LimitMalloc guard;
  for (int k = 0; k < 1000; ++k) {
    plant.measure(s);
    seq += k % 100 == 99 ? 2 : 1;  // a lost sample now and then: track()'s cold start
    s.seq = seq;
    s.reference_m[0] = e.rig.ball.operating_gap_m + (k > 500 ? 1e-4 : 0.0);
    s.applied_voltage_v[0] = v[0] + (k % 7 == 0 ? 0.5 : 0.0);  // and a guard that disagrees
    law->track(s);
    law->step(s, v);
    plant.advance(v, e.ts);
  }
}

}  // namespace
}  // namespace my_controller
