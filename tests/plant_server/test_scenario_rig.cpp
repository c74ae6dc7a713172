// ScenarioRig around the simulated ball, with paper 000's controllers in an in-process loop: a
// force step sags the gap and the integrating servo brings it back while the PD keeps the
// closed-form offset; the force applied is the program's at every tick; readings sit on the ADC
// levels; the power stage's rails clip the drive; nothing allocates per tick.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>

#include "config/scenario.h"
#include "core/ball/ball_designs.h"
#include "core/ball/ball_plant.h"
#include "core/ball/pd_controller.h"
#include "core/derivative_filter.h"
#include "core/flexible_plate/flexible_plate_plant.h"
#include "core/servo_state_feedback.h"
#include "plant_server/disturbed_rig.h"
#include "tests/common/limit_malloc.h"

namespace maglev::plant_server {
namespace {

constexpr double kTs = 1e-4;
constexpr double kGap = 1.6e-3;

/// The ball, levitated at kGap, inside a ScenarioRig; `ball` points at the model inside.
struct Rig {
  core::BallPlant* ball = nullptr;
  std::unique_ptr<ScenarioRig> rig;

  Rig(const std::vector<core::DisturbanceSpec>& sources, core::SensorModel sensors = {},
      core::ActuatorSaturation actuator = {}) {
    auto plant = std::make_unique<core::BallPlant>();
    ball = plant.get();
    rig = std::make_unique<ScenarioRig>(std::move(plant), core::DisturbanceProgram(1, kTs, sources),
                                        std::move(sensors), actuator);
    ball->reset_to_equilibrium(kGap);  // SimulatedRig put it on its support
  }
};

struct LoopTrace {
  std::vector<double> t_s, gap_m, true_gap_m, force_n, current_a;
};

/// The plant loop of DESIGN.md in one process: read y_k, controller answers, the plant applies
/// u_k (the answer to k−1) over the tick.
LoopTrace run_loop(ScenarioRig& rig, core::Controller& controller, int ticks, double initial_v) {
  LoopTrace run;
  double applied_v = initial_v;
  std::array<double, 1> command{0.0};
  for (int k = 0; k < ticks; ++k) {
    core::PlantSignals s;
    rig.read(s);
    s.channel_count = 1;
    s.seq = static_cast<std::uint64_t>(k);
    s.t_s = k * kTs;
    s.reference_m[0] = kGap;
    s.applied_voltage_v[0] = applied_v;
    run.t_s.push_back(s.t_s);
    run.gap_m.push_back(s.gap_m[0]);
    run.true_gap_m.push_back(rig.true_gap_m()[0]);
    run.force_n.push_back(rig.disturbance_force_n()[0]);
    run.current_a.push_back(s.coil_current_a[0]);
    controller.track(s);
    controller.step(s, command);
    const std::array<double, 1> u{applied_v};
    rig.write(u);
    rig.finish_tick(kTs);
    applied_v = command[0];
  }
  return run;
}

TEST(ScenarioRig, ForceStepSagsTheGapAndTheServoReturnsItToTheReference) {
  const double step_n = 0.5, at_s = 0.50005;  // mid-tick: no doubt which tick is first
  Rig r({core::StepForce{0, step_n, at_s}});
  core::ServoStateFeedbackController servo(core::design_ball_servo(core::BallParameters{}));
  const LoopTrace run =
      run_loop(*r.rig, servo, 25000, r.ball->equilibrium_voltage_v(kGap));  // 2.5 s
  double peak_m = 0.0, peak_t = 0.0, before_m = 0.0;
  for (std::size_t k = 0; k < run.t_s.size(); ++k) {
    const double error = run.gap_m[k] - kGap;
    if (run.t_s[k] < at_s) before_m = std::max(before_m, std::abs(error));
    if (error > peak_m) {
      peak_m = error;
      peak_t = run.t_s[k];
    }
  }
  // Back within 2 % of the peak sag: the last time it was outside.
  double recovered_s = at_s;
  for (std::size_t k = 0; k < run.t_s.size(); ++k) {
    if (run.t_s[k] > peak_t && std::abs(run.gap_m[k] - kGap) > 0.02 * peak_m) {
      recovered_s = run.t_s[k];
    }
  }
  const double final_m = run.gap_m.back() - kGap;
  std::printf(
      "servo, %.1f N step at %.1f s: peak sag %.1f um at +%.1f ms, within 2 %% of it after "
      "+%.0f ms, final error %.3g um\n",
      step_n, at_s, peak_m * 1e6, (peak_t - at_s) * 1e3, (recovered_s - at_s) * 1e3, final_m * 1e6);
  EXPECT_LT(before_m, 1e-9);  // nothing happens before the step
  EXPECT_GT(peak_m, 20e-6);   // the force pushes the ball away from the magnet…
  EXPECT_LT(peak_m, 0.5e-3);  // …without landing it
  EXPECT_GT(peak_t, at_s);
  EXPECT_LT(std::abs(final_m), 0.01 * peak_m);  // the integrator takes the offset out
  EXPECT_LT(recovered_s - at_s, 1.0);
  EXPECT_FALSE(r.ball->is_landed());
  // The recorded force is the step.
  for (std::size_t k = 0; k < run.t_s.size(); ++k) {
    ASSERT_EQ(run.force_n[k], run.t_s[k] >= at_s ? step_n : 0.0) << run.t_s[k];
  }
}

TEST(ScenarioRig, PdKeepsTheClosedFormOffsetUnderAForceStep) {
  // Static balance under PD with operating-current feedforward (the current loop has unity DC
  // gain): m·g + F = k·((I_ff + Kp·Δx)/(X + Δx + x0))². Solved exactly here, and to first order
  // Δx = F/(Ki·Kp − Kx).
  const core::BallParameters p;
  const core::PdControllerConfig config = core::design_ball_pd(p);
  const double f_n = 0.1;
  Rig r({core::StepForce{0, f_n, 0.2}});
  core::PdController pd(config);
  const LoopTrace run = run_loop(*r.rig, pd, 12000, r.ball->equilibrium_voltage_v(kGap));
  const double measured = run.gap_m.back() - kGap;
  const double kp = config.gains.proportional_a_per_m;
  const double i_ff = (kGap + config.gap_offset_m) * config.equilibrium_current_per_gap_a_per_m;
  const double k = p.force_constant_n_m2_per_a2(), x0 = p.gap_offset_m();
  const auto residual = [&](double dx) {
    const double ratio = (i_ff + kp * dx) / (kGap + dx + x0);
    return k * ratio * ratio - p.mass_kg * p.gravity_m_s2 - f_n;
  };
  double lo = 0.0, hi = 1e-3;  // residual(0) = −F < 0, and the stiffer loop wins further out
  ASSERT_LT(residual(lo), 0.0);
  ASSERT_GT(residual(hi), 0.0);
  for (int i = 0; i < 200; ++i) ((residual(0.5 * (lo + hi)) < 0.0) ? lo : hi) = 0.5 * (lo + hi);
  const double exact = 0.5 * (lo + hi);
  const double linear =
      f_n / (p.current_gain_n_per_a(kGap) * kp - p.position_stiffness_n_per_m(kGap));
  std::printf("pd, %.1f N step: offset %.3f um, exact static %.3f um, linear %.3f um\n", f_n,
              measured * 1e6, exact * 1e6, linear * 1e6);
  EXPECT_NEAR(measured, exact, 1e-3 * exact);
  EXPECT_NEAR(measured, linear, 0.05 * linear);
}

TEST(ScenarioRig, TheForceOnThePlantIsTheProgramsAtEveryTick) {
  core::BandLimitedNoise noise;
  noise.rms_n = 0.05;
  noise.seed = 3;
  const std::vector<core::DisturbanceSpec> sources{
      noise, core::SineForce{0, 0.05, 7.0, 0.2},
      core::StepForce{0, 0.1, 0.30005, 0.60005}};  // mid-tick edges
  Rig r(sources);
  core::DisturbanceProgram expected(1, kTs, sources);
  // A twin ball driven by the same voltages with the expected force set by hand.
  core::BallPlant twin;
  twin.reset_to_equilibrium(kGap);
  core::ServoStateFeedbackController servo(core::design_ball_servo(core::BallParameters{}));
  double applied_v = r.ball->equilibrium_voltage_v(kGap);
  std::array<double, 1> command{0.0};
  for (int k = 0; k < 10000; ++k) {
    core::PlantSignals s;
    r.rig->read(s);
    const core::ChannelArray& f = expected.force_at(k * kTs);
    ASSERT_NEAR(r.rig->disturbance_force_n()[0], f[0], 1e-12) << k;
    // The twin gets the force the rig reports: if that is what the rig's model got, the two
    // balls stay bit-identical (the program ran at the model's accumulated time, which differs
    // from k·Ts by rounding, hence NEAR above and EQ below).
    twin.set_disturbance_force_n(std::span<const double>(r.rig->disturbance_force_n().data(), 1));
    s.channel_count = 1;
    s.seq = static_cast<std::uint64_t>(k);
    s.t_s = k * kTs;
    s.reference_m[0] = kGap;
    s.applied_voltage_v[0] = applied_v;
    servo.track(s);
    servo.step(s, command);
    const std::array<double, 1> u{applied_v};
    r.rig->write(u);
    r.rig->finish_tick(kTs);
    twin.advance(u, kTs);
    applied_v = command[0];
    ASSERT_EQ(r.ball->state().gap_m, twin.state().gap_m) << k;
  }
  EXPECT_GT(std::abs(r.ball->state().gap_m - kGap), 0.0);
}

TEST(ScenarioRig, ReadingsSitOnTheAdcLevelsAndTheTrueValuesAreKept) {
  const core::MeasurementModel gap{0.5e-6, 0.0, {12, 0.0, 0.005}};
  const core::MeasurementModel current{1e-3, 0.0, {12, -3.0, 3.0}};
  Rig r({core::StepForce{0, 0.5, 0.2}}, core::SensorModel(gap, current, 5));
  core::ServoStateFeedbackController servo(core::design_ball_servo(core::BallParameters{}));
  const LoopTrace run = run_loop(*r.rig, servo, 8000, r.ball->equilibrium_voltage_v(kGap));
  const double q_gap = 0.005 / 4096.0, q_current = 6.0 / 4096.0;
  double worst_m = 0.0;
  for (std::size_t k = 0; k < run.t_s.size(); ++k) {
    const double gap_code = run.gap_m[k] / q_gap;
    const double current_code = (run.current_a[k] + 3.0) / q_current;
    ASSERT_NEAR(gap_code, std::round(gap_code), 1e-6) << k;
    ASSERT_NEAR(current_code, std::round(current_code), 1e-6) << k;
    worst_m = std::max(worst_m, std::abs(run.gap_m[k] - run.true_gap_m[k]));
  }
  // Reading − truth = noise + quantisation: within q/2 + 5σ at every one of 8000 ticks.
  EXPECT_LT(worst_m, q_gap / 2 + 5.0 * 0.5e-6);
  EXPECT_GT(worst_m, 0.0);
  // The loop still holds the ball through the noisy, quantised sensor.
  EXPECT_NEAR(run.true_gap_m.back(), kGap, 5.0 * q_gap);
  EXPECT_FALSE(r.ball->is_landed());
}

TEST(ScenarioRig, TheActuatorRailsClipTheDrive) {
  Rig r({}, {}, core::ActuatorSaturation{true, -24.0, 24.0});
  core::BallPlant twin;
  twin.reset_to_equilibrium(kGap);
  const std::array<double, 1> high{100.0};
  r.rig->write(high);
  EXPECT_TRUE(r.rig->drive_clipped());
  EXPECT_EQ(r.rig->drive_v()[0], 24.0);
  r.rig->finish_tick(kTs);
  const std::array<double, 1> clipped{24.0};
  twin.advance(clipped, kTs);
  EXPECT_EQ(r.ball->state().coil_current_a, twin.state().coil_current_a);  // the coil saw 24 V
  const std::array<double, 1> inside{5.0};
  r.rig->write(inside);
  EXPECT_FALSE(r.rig->drive_clipped());
  EXPECT_EQ(r.rig->drive_v()[0], 5.0);
}

TEST(ScenarioRig, RefusesForcesWithoutAModelAndMismatchedChannels) {
  auto inner = std::make_unique<SimulatedRig>(std::make_unique<core::BallPlant>());
  EXPECT_THROW(
      ScenarioRig(std::move(inner), nullptr,
                  core::DisturbanceProgram(1, kTs, {core::StepForce{0, 1.0, 0.0}}), {}, {}),
      std::invalid_argument);
  // Real I/O with sensor and actuator models only is fine.
  auto real = std::make_unique<SimulatedRig>(std::make_unique<core::BallPlant>());
  EXPECT_NO_THROW(ScenarioRig(std::move(real), nullptr, {}, {}, {}));
  EXPECT_THROW(
      ScenarioRig(std::make_unique<core::BallPlant>(),
                  core::DisturbanceProgram(2, kTs, {core::StepForce{1, 1.0, 0.0}}), {}, {}),
      std::invalid_argument);
  EXPECT_THROW(ScenarioRig(std::unique_ptr<core::PlantModel>(), {}, {}, {}), std::invalid_argument);
}

/// Paper 003's experiment on the modal plate: the shipped scenario's 0–20 Hz noise through unit
/// No. 5 (index 4) under five decentralised PID gap loops (those of
/// tests/flexible_plate/test_plate_levitation.cpp) that see the scenario's noisy 12-bit sensors.
/// Returns the standard deviation of each unit's true gap over [1.5 s, end).
std::array<double, 5> plate_displacement_sd(const config::Scenario& scenario, bool with_noise,
                                            double seconds) {
  namespace fp = core::flexible_plate;
  auto owned = std::make_unique<fp::FlexiblePlatePlant>();
  fp::FlexiblePlatePlant* plant = owned.get();
  ScenarioRig rig(std::move(owned),
                  with_noise ? scenario.make_program() : core::DisturbanceProgram(5, kTs, {}),
                  scenario.make_sensors(), scenario.actuator);
  plant->reset_to_equilibrium(5e-3);
  const auto& unit = plant->parameters().unit;
  const double kp = 340.0, kd = 3.6, ki = 2000.0;  // A/m, A·s/m, A/(m·s)
  const double current_feedback = 1500.0 * unit.inductance_h() - unit.coil_resistance_ohm;
  const fp::FlexiblePlatePlant::UnitArray i0 = plant->equilibrium_current_a(5e-3);
  std::array<core::DerivativeFilter, 5> rate{
      core::DerivativeFilter(3e-4, kTs), core::DerivativeFilter(3e-4, kTs),
      core::DerivativeFilter(3e-4, kTs), core::DerivativeFilter(3e-4, kTs),
      core::DerivativeFilter(3e-4, kTs)};
  std::array<double, 5> integral{}, command{}, applied{}, sum{}, sum2{};
  for (int c = 0; c < 5; ++c) {  // start on the equilibrium drive, filters at 5 mm
    applied[static_cast<std::size_t>(c)] =
        unit.coil_resistance_ohm * i0[static_cast<std::size_t>(c)];
    rate[static_cast<std::size_t>(c)].update(5e-3);
  }
  command = applied;
  int count = 0;
  const int ticks = static_cast<int>(seconds / kTs);
  for (int k = 0; k < ticks; ++k) {
    core::PlantSignals s;
    rig.read(s);
    for (std::size_t c = 0; c < 5; ++c) {
      const double error = s.gap_m[c] - 5e-3;  // too far → more current
      integral[c] += kTs * error;
      const double i_ref =
          std::max(0.0, i0[c] + kp * error + kd * rate[c].update(s.gap_m[c]) + ki * integral[c]);
      command[c] =
          unit.coil_resistance_ohm * i_ref + current_feedback * (i_ref - s.coil_current_a[c]);
    }
    rig.write(applied);
    rig.finish_tick(kTs);
    applied = command;
    if (k * kTs >= 1.5) {
      for (std::size_t c = 0; c < 5; ++c) {
        sum[c] += rig.true_gap_m()[c];
        sum2[c] += rig.true_gap_m()[c] * rig.true_gap_m()[c];
      }
      ++count;
    }
  }
  EXPECT_FALSE(plant->is_landed());
  std::array<double, 5> sd{};
  for (std::size_t c = 0; c < 5; ++c) {
    const double mean = sum[c] / count;
    sd[c] = std::sqrt(std::max(0.0, sum2[c] / count - mean * mean));
  }
  return sd;
}

TEST(ScenarioRig, Paper003NoiseThroughUnitFiveShakesTheLevitatedPlate) {
  const config::Scenario scenario = config::load_scenario(
      std::filesystem::path(MAGLEV_SOURCE_DIR) / "experiments/scenarios/flexible_plate_noise.yaml",
      5, kTs);
  const std::array<double, 5> quiet = plate_displacement_sd(scenario, false, 6.0);
  const std::array<double, 5> shaken = plate_displacement_sd(scenario, true, 6.0);
  std::printf(
      "plate gap sd [um], units 1-5: sensors only %.2f %.2f %.2f %.2f %.2f; with the "
      "0-20 Hz noise through No. 5 %.2f %.2f %.2f %.2f %.2f\n",
      quiet[0] * 1e6, quiet[1] * 1e6, quiet[2] * 1e6, quiet[3] * 1e6, quiet[4] * 1e6,
      shaken[0] * 1e6, shaken[1] * 1e6, shaken[2] * 1e6, shaken[3] * 1e6, shaken[4] * 1e6);
  // The force enters at unit No. 5: its gap moves most, and far more than sensor noise alone
  // makes the loops move it.
  EXPECT_EQ(std::max_element(shaken.begin(), shaken.end()) - shaken.begin(), 4);
  EXPECT_GT(shaken[4], 5.0 * quiet[4]);
  // Same seeds, same run.
  EXPECT_EQ(plate_displacement_sd(scenario, true, 2.0), plate_displacement_sd(scenario, true, 2.0));
}

/// Real-I/O stand-in whose every second read() is a lost frame (returns false, holds the last).
class LossyBackend final : public RigBackend {
 public:
  std::string_view kind() const override { return "lossy"; }
  int channel_count() const override { return 1; }
  bool read(core::PlantSignals& signals) override {
    const bool valid = (reads_++ % 2) == 0;
    if (valid) gap_m_ += 1e-5;
    signals.gap_m[0] = gap_m_;
    signals.coil_current_a[0] = 0.9;
    return valid;
  }
  void write(std::span<const double> voltage_v) override { last_v_ = voltage_v[0]; }
  void finish_tick(double) override {}
  double last_v_ = 0.0;

 private:
  int reads_ = 0;
  double gap_m_ = 1.6e-3;
};

TEST(ScenarioRig, ALostFrameRepeatsTheLastReadingInsteadOfANewNoiseDraw) {
  auto owned = std::make_unique<LossyBackend>();
  LossyBackend* io = owned.get();
  ScenarioRig rig(std::move(owned), nullptr, {},
                  core::SensorModel({1e-6, 0.0, {12, 0.0, 0.005}}, {}, 4),
                  core::ActuatorSaturation{true, -24.0, 24.0});
  for (int pair = 0; pair < 5; ++pair) {
    core::PlantSignals fresh, held;
    ASSERT_TRUE(rig.read(fresh));
    const double true_gap_m = rig.true_gap_m()[0];
    ASSERT_FALSE(rig.read(held));  // the lost frame reads exactly the same, noise and all
    EXPECT_EQ(held.gap_m[0], fresh.gap_m[0]);
    EXPECT_EQ(held.coil_current_a[0], fresh.coil_current_a[0]);
    EXPECT_EQ(rig.true_gap_m()[0], true_gap_m);
    EXPECT_NE(fresh.gap_m[0], true_gap_m);  // and it is a sensed value, not the truth
  }
  const std::array<double, 1> high{50.0};
  rig.write(high);
  EXPECT_EQ(io->last_v_, 24.0);  // rails apply to real I/O as well
}

TEST(ScenarioRig, AllocatesNothingPerTick) {
  core::BandLimitedNoise noise;
  noise.rms_n = 0.05;
  Rig r({noise, core::StepForce{0, 0.2, 0.1}},
        core::SensorModel({1e-6, 0.0, {12, 0.0, 0.005}}, {1e-3, 0.0, {12, -3.0, 3.0}}, 1),
        core::ActuatorSaturation{true, -24.0, 24.0});
  core::ServoStateFeedbackController servo(core::design_ball_servo(core::BallParameters{}));
  double applied_v = r.ball->equilibrium_voltage_v(kGap);
  std::array<double, 1> command{0.0};
  {
    maglev::testing::LimitMalloc guard;
    for (int k = 0; k < 5000; ++k) {
      core::PlantSignals s;
      r.rig->read(s);
      s.channel_count = 1;
      s.seq = static_cast<std::uint64_t>(k);
      s.t_s = k * kTs;
      s.reference_m[0] = kGap;
      s.applied_voltage_v[0] = applied_v;
      servo.track(s);
      servo.step(s, command);
      const std::array<double, 1> u{applied_v};
      r.rig->write(u);
      r.rig->finish_tick(kTs);
      applied_v = command[0];
    }
  }
  EXPECT_FALSE(r.ball->is_landed());
}

}  // namespace
}  // namespace maglev::plant_server
