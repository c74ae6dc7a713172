// The registry types of paper 002's compensators (config/amb_controllers.h: zero_power, integral,
// unbalance) loaded from the shipped files exactly as controller_node loads them, then flown
// in-process on the rig's own simulator (make_plant, no DDS): the closed forms of eqs. 60–63, the
// steady states the paper claims, the 50 Hz harmonics, bumpless takeover from the rig's PID, a
// shadow that never diverges, and bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>
#include <vector>

#include "config/amb_controllers.h"
#include "config/amb_rotor_type.h"
#include "config/controller_registry.h"
#include "core/control/compensator_controller.h"
#include "core/rigid_plants/amb_rotor.h"
#include "tests/control/amb_loop.h"
#include "tests/control/controller_file_harness.h"

namespace maglev::config {
namespace {

using Complex = std::complex<double>;
namespace ctl = core::control;
using testing::controller_file;
using testing::expect_error;
using testing::load;
using testing::Loaded;
using testing::takeover;
using testing::Takeover;
using testing::Variant;

std::unique_ptr<core::AmbRotorPlant> amb_plant(const RigConfig& rig) {
  std::unique_ptr<core::PlantModel> plant = make_plant(rig);
  auto* rotor = dynamic_cast<core::AmbRotorPlant*>(plant.get());
  EXPECT_NE(rotor, nullptr);
  plant.release();
  std::unique_ptr<core::AmbRotorPlant> out(rotor);
  out->reset_to_equilibrium();
  return out;
}

// --- paper 002: zero power ----------------------------------------------------------------------

TEST(AmbControllerTypes, ZeroPowerLoadsWithItsWarningAndTheClosedFormCompensator) {
  const Loaded l = load(controller_file("amb_zero_power.yaml"));
  EXPECT_EQ(l.config.type, "zero_power");
  EXPECT_EQ(l.law->kind(), "amb_compensator");
  EXPECT_EQ(l.law->channel_count(), 1);
  const auto& rotor = l.rig.plant_as<AmbRotorPlantParameters>("amb_rotor").rotor;
  const ctl::CompensatorDesign d = design_amb_compensator(l.config, l.rig);
  // Eqs. 60–63 (errata applied): g0 = −d0/a0, g1 = d3, h̃1 = (d1 + a0·d3)/b0, h̃2 = (d2 + d0/a0
  // + a0)/b0, for t_d(s) = (s² + 300 s + 45000)(s + 300)(s + 400).
  const std::vector<Complex> poles{{-150, 150}, {-150, -150}, {-300, 0}, {-400, 0}};
  const ctl::Polynomial td = ctl::polynomial_from_roots(poles);
  const double a0 = rotor.ks_n_per_m / rotor.mass_kg, b0 = rotor.ki_n_per_a / rotor.mass_kg;
  const auto closed = ctl::zero_power_proper_closed_form(
      a0, b0, {td[0].real(), td[1].real(), td[2].real(), td[3].real()});
  EXPECT_NEAR(d.g[0].real(), -td[0].real() / a0, 1e-9 * std::abs(closed[0]));
  EXPECT_NEAR(d.g[0].real(), closed[0], 1e-9 * std::abs(closed[0]));
  EXPECT_NEAR(d.g[1].real(), closed[1], 1e-9 * std::abs(closed[1]));
  EXPECT_NEAR(d.h[1].real(), closed[2], 1e-9 * std::abs(closed[2]));
  EXPECT_NEAR(d.h[2].real(), closed[3], 1e-9 * std::abs(closed[3]));
  // The unstable controller pole: the positive root of s² + g1·s + g0.
  const double unstable = (-closed[1] + std::sqrt(closed[1] * closed[1] - 4 * closed[0])) / 2;
  ASSERT_EQ(d.unstable_controller_pole_count, 1);
  double found = 0.0;
  for (const Complex p : d.controller_poles) found = std::max(found, p.real());
  std::printf(
      "zero power: g0 = %.6g (-d0/a0), unstable controller pole %.4f rad/s (closed form "
      "%.4f)\n",
      d.g[0].real(), found, unstable);
  EXPECT_NEAR(found, unstable, 1e-9 * unstable);
  // Closed loop on the rig's current-input model: exactly the requested poles.
  const core::AmbRotorPlant plant(rotor, l.rig.actuator);
  const Eigen::VectorXcd cl =
      ctl::closed_loop_poles(plant.linearize_current_input(), ctl::realize(d, 1));
  ASSERT_EQ(cl.size(), 4);
  for (const Complex want : poles) {
    double nearest = 1e300;
    for (const Complex p : cl) nearest = std::min(nearest, std::abs(p - want));
    EXPECT_LT(nearest, 1e-6 * std::abs(want)) << want;
  }
  const std::vector<std::string> warnings = controller_warnings(l.config, l.rig);
  ASSERT_EQ(warnings.size(), 1u);
  std::printf("load warning: %s\n", warnings[0].c_str());
  EXPECT_NE(warnings[0].find("unstable controller pole"), std::string::npos);
  EXPECT_NE(warnings[0].find("never run open loop"), std::string::npos);
  // The integral and the shipped unbalance compensator (integral action, internal model on the
  // imaginary axis) have none.
  for (const char* name : {"amb_integral.yaml", "amb_unbalance_50hz.yaml"}) {
    const Loaded i = load(controller_file(name));
    EXPECT_TRUE(controller_warnings(i.config, i.rig).empty()) << name;
  }
}

// Step force `force_n` (positive away from the magnet) on the rig's simulator under the file's
// law; returns {x [m] (towards the magnet), coil current [A]} after 2 s.
std::array<double, 2> step_force(const Loaded& l, double force_n) {
  auto plant = amb_plant(l.rig);
  core::testing::AmbLoop loop(*plant, l.rig.sample_period_s);
  loop.run(500, {l.law.get()}, 0);
  const std::array<double, 1> f{force_n};
  plant->set_disturbance_force_n(f);
  loop.run(20000, {l.law.get()}, 0);
  EXPECT_FALSE(plant->is_landed());
  return {plant->state().position_m[0], plant->state().current_a[0]};
}

TEST(AmbControllerTypes, ZeroPowerFromItsFileDrivesTheCurrentToZeroAtMinusA0OverKs) {
  const Loaded l = load(controller_file("amb_zero_power.yaml"));
  const auto& rotor = l.rig.plant_as<AmbRotorPlantParameters>("amb_rotor").rotor;
  const double force_n = 2.0;  // away from the magnet: A0 = −2 N
  const auto [x, i] = step_force(l, force_n);
  const double expected = force_n / rotor.ks_n_per_m;  // −A0/ks, towards the magnet
  std::printf("zero power (file): x = %.6e m (-A0/ks = %.6e), i = %.3e A\n", x, expected, i);
  EXPECT_NEAR(x, expected, 1e-4 * expected);
  EXPECT_NEAR(i, 0.0, 1e-5 * force_n / rotor.ki_n_per_a);
}

TEST(AmbControllerTypes, IntegralFromItsFileDrivesTheDisplacementToZero) {
  const Loaded l = load(controller_file("amb_integral.yaml"));
  const auto& rotor = l.rig.plant_as<AmbRotorPlantParameters>("amb_rotor").rotor;
  const auto [x, i] = step_force(l, 2.0);
  std::printf("integral (file): x = %.3e m, i = %.6f A (-A0/ki = %.6f)\n", x, i,
              2.0 / rotor.ki_n_per_a);
  EXPECT_NEAR(x, 0.0, 1e-9);
  EXPECT_NEAR(i, 2.0 / rotor.ki_n_per_a, 1e-4 * 2.0 / rotor.ki_n_per_a);
}

// --- paper 002: unbalance -----------------------------------------------------------------------

struct Harmonics {
  double whirl_m, current_a;
};

// 50 Hz components of x + j·y and of i_x + j·i_y on the spinning 2-DOF rig under `law`, over the
// 10 whole periods after 2.5 s (the rig spins at its file's 314.159 rad/s).
Harmonics unbalance_harmonics(const RigConfig& rig, core::Controller& law) {
  auto plant = amb_plant(rig);
  core::testing::AmbLoop loop(*plant, rig.sample_period_s);
  loop.run(25000, {&law}, 0);
  const double nominal = rig.plant_as<AmbRotorPlantParameters>("amb_rotor").rotor.nominal_gap_m;
  std::vector<Complex> x, i;
  std::vector<double> t;
  loop.run(2000, {&law}, 0, [&](const core::PlantSignals& s) {
    x.emplace_back(nominal - s.gap_m[0], nominal - s.gap_m[1]);
    i.emplace_back(s.coil_current_a[0], s.coil_current_a[1]);
    t.push_back(s.t_s);
  });
  EXPECT_FALSE(plant->is_landed());
  const double w = plant->rotor_speed_rad_s();
  return {core::testing::harmonic_amplitude(x, t, w), core::testing::harmonic_amplitude(i, t, w)};
}

TEST(AmbControllerTypes, UnbalanceAt50HzNullsTheWhirlOrTheCurrentRipple) {
  const Loaded pid = load(controller_file("amb_2dof_pid.yaml"));
  const Harmonics base = unbalance_harmonics(pid.rig, *pid.law);
  const Loaded whirl = load(controller_file("amb_unbalance_50hz.yaml"));
  EXPECT_EQ(whirl.law->channel_count(), 2);
  const ctl::CompensatorDesign d = design_amb_compensator(whirl.config, whirl.rig);
  EXPECT_TRUE(d.complex_coefficients);
  EXPECT_NEAR(d.disturbance_frequency_rad_s, 100.0 * std::numbers::pi, 1e-9);
  // Eq. 33: the controller has the internal model g(jω) = 0.
  const double w50 = 100.0 * std::numbers::pi;
  EXPECT_LT(std::abs(ctl::polynomial_value(d.g, {0.0, w50})),
            1e-9 * std::pow(w50, static_cast<double>(d.g.size() - 1)));
  const Harmonics x = unbalance_harmonics(whirl.rig, *whirl.law);
  const Variant current_file("amb_unbalance_50hz.yaml", "regulate: displacement",
                             "regulate: current");
  const Loaded current = load(current_file.path());
  const Harmonics c = unbalance_harmonics(current.rig, *current.law);
  const auto& rotor = whirl.rig.plant_as<AmbRotorPlantParameters>("amb_rotor").rotor;
  const double w = rotor.rotor_speed_rad_s;
  // With no control current the rotor is a free body in the magnet's negative stiffness: at
  // s = jω eq. 15 gives X = d0·W/a(jω), a(jω) = −ω² + (Ip/It)·ω² − a0, W = m·ε·ω², so
  // |x| = ε·ω²/(ω² − (Ip/It)·ω² + a0) (the gyroscopic term stiffens the forward whirl).
  const double free_whirl_m =
      rotor.eccentricity_m * w * w / (w * w - rotor.gyroscopic_ratio() * w * w + rotor.a0());
  std::printf(
      "50 Hz whirl: PID %.3e m, unbalance(displacement) %.3e m (ratio %.1e); 50 Hz "
      "current: PID %.3e A, unbalance(current) %.3e A (ratio %.1e), its whirl %.4e m "
      "(free body eps*w^2/(w^2 - (Ip/It)*w^2 + a0) = %.4e m)\n",
      base.whirl_m, x.whirl_m, x.whirl_m / base.whirl_m, base.current_a, c.current_a,
      c.current_a / base.current_a, c.whirl_m, free_whirl_m);
  EXPECT_GT(base.whirl_m, 1e-7);
  EXPECT_LT(x.whirl_m, 1e-3 * base.whirl_m);
  EXPECT_LT(c.current_a, 1e-3 * base.current_a);
  // Zero current ripple: the rotor whirls as a free body about its principal axis (§5.2).
  EXPECT_NEAR(c.whirl_m, free_whirl_m, 1e-3 * free_whirl_m);
}

TEST(AmbControllerTypes, CompensatorsTakeOverFromTheRigPidWithoutABump) {
  for (const char* name : {"amb_zero_power.yaml", "amb_integral.yaml", "amb_unbalance_50hz.yaml"}) {
    const Loaded law = load(controller_file(name));
    const bool two = law.rig.channel_count() == 2;
    const Loaded pid = load(controller_file(two ? "amb_2dof_pid.yaml" : "amb_pid.yaml"));
    auto plant = amb_plant(law.rig);
    const double reference_gap_m =
        law.rig.plant_as<AmbRotorPlantParameters>("amb_rotor").rotor.nominal_gap_m;
    const std::array<double, 2> f{1.0, 0.5};
    plant->set_disturbance_force_n(f);
    const Takeover t =
        takeover(*plant, law.rig.sample_period_s, *pid.law, *law.law, 5000, reference_gap_m);
    std::printf(
        "%s: first command after 0.5 s of shadow differs from the PID's by %.3e V; "
        "largest command step around the switch %.3e V\n",
        name, t.first_output_error_v, t.largest_step_v);
    EXPECT_LT(t.first_output_error_v, 1e-3) << name;
    EXPECT_LT(t.largest_step_v, 2e-3) << name;
    EXPECT_FALSE(plant->is_landed()) << name;
  }
}

TEST(AmbControllerTypes, ZeroPowerShadowNeverDivergesButOpenLoopItWould) {
  const Loaded l = load(controller_file("amb_zero_power.yaml"));
  const Loaded pid = load(controller_file("amb_pid.yaml"));
  auto plant = amb_plant(l.rig);
  const double reference_gap_m =
      l.rig.plant_as<AmbRotorPlantParameters>("amb_rotor").rotor.nominal_gap_m;
  const std::array<double, 1> f{1.0};
  plant->set_disturbance_force_n(f);
  // 3 s in shadow of the PID (the unstable pole e^{120 t} would grow by 1e156 in that time).
  core::testing::AmbLoop loop(*plant, l.rig.sample_period_s);
  double worst = 0.0;
  bool finite = true;
  const auto& law = dynamic_cast<const ctl::CompensatorController&>(*l.law);
  loop.run(30000, {pid.law.get(), l.law.get()}, 0, [&](const core::PlantSignals& s) {
    if (s.seq < 100) return;
    finite = finite && std::isfinite(law.current_command_a(0));
    worst = std::max(worst, std::abs(law.current_command_a(0) - s.applied_voltage_v[0]));
  });
  std::printf("zero power in shadow for 3 s: largest |own current command - applied| %.3e A\n",
              worst);
  EXPECT_TRUE(finite);
  EXPECT_LT(worst, 0.05);  // the PID's applied command, within the tracking transient
  // The same law run open loop (no track(), a constant 1 µm offset) runs away within 0.2 s.
  auto open = make_controller(l.config, l.rig);
  core::PlantSignals s;
  s.channel_count = 1;
  s.reference_m[0] = reference_gap_m + 1e-6;
  s.gap_m[0] = reference_gap_m;
  std::array<double, 1> v{};
  for (int k = 0; k < 2000; ++k) open->step(s, v);
  const double runaway =
      dynamic_cast<const ctl::CompensatorController&>(*open).current_command_a(0);
  std::printf("zero power open loop: current command %.3e A after 0.2 s\n", runaway);
  EXPECT_GT(std::abs(runaway), 1e3);
  EXPECT_LE(std::abs(v[0]), 3.0);  // the command itself stays clamped to the file's limits
}

// --- bad input ----------------------------------------------------------------------------------

TEST(AmbControllerTypes, StrictlyProperAndZeroPowerUnbalanceVariantsHoldTheirClaims) {
  {
    // Eq. 64 instead of eq. 57: one more pole, no direct term; the steady state is the same.
    const Variant v("amb_zero_power.yaml",
                    "[-400, 0]]   # roots of a*g + b0*h [rad/s]\n  properness: proper",
                    "[-400, 0], [-500, 0]]\n  properness: strictly_proper");
    const Loaded l = load(v.path());
    const auto& rotor = l.rig.plant_as<AmbRotorPlantParameters>("amb_rotor").rotor;
    EXPECT_EQ(design_amb_compensator(l.config, l.rig).unstable_controller_pole_count, 1);
    const auto [x, i] = step_force(l, 2.0);
    std::printf("strictly proper zero power: x = %.6e m (-A0/ks = %.6e), i = %.3e A\n", x,
                2.0 / rotor.ks_n_per_m, i);
    EXPECT_NEAR(x, 2.0 / rotor.ks_n_per_m, 1e-4 * 2.0 / rotor.ks_n_per_m);
    EXPECT_NEAR(i, 0.0, 1e-6);
  }
  {
    // Unbalance compensation with zero power against a constant 1 N on x (eqs. 29-37 with the
    // s = 0 constraint of eq. 26): no 50 Hz whirl, and on average no current, x at -A0/ks.
    const Variant v("amb_unbalance_50hz.yaml", "static_regulation: integral",
                    "static_regulation: zero_power");
    const Loaded l = load(v.path());
    const auto& rotor = l.rig.plant_as<AmbRotorPlantParameters>("amb_rotor").rotor;
    // The complex law's zero-power constraint leaves unstable controller poles too: warned.
    const ctl::CompensatorDesign d = design_amb_compensator(l.config, l.rig);
    std::printf("unbalance + zero power: unstable_controller_pole_count %d (Re > 0), roots:",
                d.unstable_controller_pole_count);
    for (const Complex p : d.controller_poles) {
      if (p.real() > 0.0) std::printf(" %.2f%+.2fj", p.real(), p.imag());
    }
    std::printf(" rad/s\n");
    const std::vector<std::string> warnings = controller_warnings(l.config, l.rig);
    ASSERT_EQ(warnings.size(), 1u);
    std::printf("  %s\n", warnings[0].c_str());
    // One genuinely unstable root of the complex g; the internal model's e^{jωt} pole is
    // marginal (on the axis by construction) and not counted.
    EXPECT_NE(warnings[0].find("has 1 unstable controller pole"), std::string::npos);
    EXPECT_NE(warnings[0].find("never run open loop"), std::string::npos);
    auto plant = amb_plant(l.rig);
    const std::array<double, 2> f{1.0, 0.0};
    plant->set_disturbance_force_n(f);
    core::testing::AmbLoop loop(*plant, l.rig.sample_period_s);
    loop.run(25000, {l.law.get()}, 0);
    std::vector<Complex> x;
    std::vector<double> t;
    Complex mean_x = 0.0, mean_i = 0.0;
    loop.run(2000, {l.law.get()}, 0, [&](const core::PlantSignals& s) {
      x.emplace_back(rotor.nominal_gap_m - s.gap_m[0], rotor.nominal_gap_m - s.gap_m[1]);
      t.push_back(s.t_s);
      mean_x += x.back() / 2000.0;
      mean_i += Complex(s.coil_current_a[0], s.coil_current_a[1]) / 2000.0;
    });
    const double whirl = core::testing::harmonic_amplitude(x, t, plant->rotor_speed_rad_s());
    std::printf(
        "unbalance + zero power: 50 Hz whirl %.3e m, mean x %.6e m (-A0/ks = %.6e), mean "
        "|i| %.3e A\n",
        whirl, mean_x.real(), 1.0 / rotor.ks_n_per_m, std::abs(mean_i));
    EXPECT_LT(whirl, 1e-3 * 3.4e-6);  // the PID whirls 3.4e-6 m (UnbalanceAt50Hz… above)
    EXPECT_NEAR(mean_x.real(), 1.0 / rotor.ks_n_per_m, 1e-3 / rotor.ks_n_per_m);
    EXPECT_LT(std::abs(mean_i), 1e-5);
  }
}

TEST(AmbControllerTypes, BadCompensatorFilesAreRejectedWithFileLineAndKey) {
  {
    const Variant v("amb_unbalance_50hz.yaml", "regulate: displacement", "regulate: whirl");
    expect_error(v.path(), v.line(), "design.regulate", "expected displacement | current | force");
  }
  {
    const Variant v("amb_unbalance_50hz.yaml", "frequency_hz: 50", "frequency_hz: -50");
    expect_error(v.path(), v.line(), "design.frequency_hz", "must be > 0 Hz, got -50");
  }
  {
    const Variant v("amb_unbalance_50hz.yaml", "static_regulation: integral",
                    "static_regulation: integral\n  regulte: current");
    expect_error(v.path(), v.line() + 1, "design.regulte", "unknown key");
  }
  {
    const Variant v("amb_unbalance_50hz.yaml", "../rigs/amb_2dof.yaml", "../rigs/amb_1dof.yaml");
    expect_error(v.path(), v.line(), "rig", "needs a 2-DOF rig");
  }
  {
    const Variant v("amb_zero_power.yaml", "[-400, 0]]", "[-400, 0], [-500, 0]]");
    expect_error(v.path(), v.line(), "design.poles", "has 4 closed-loop poles, got 5");
  }
  {
    const Variant v("amb_zero_power.yaml", "properness: proper", "properness: improper");
    expect_error(v.path(), v.line(), "design.properness", "expected proper | strictly_proper");
  }
  {
    const Variant v("amb_integral.yaml", "takeover_time_constant_s: 0.02",
                    "takeover_time_constant_s: 0.02\n  current_loop_bandwidth_rad_s: 3000");
    expect_error(v.path(), v.line() + 1, "design.current_loop_bandwidth_rad_s",
                 "has a current amplifier");
  }
}

}  // namespace
}  // namespace maglev::config
