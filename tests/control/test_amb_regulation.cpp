// Paper 002's regulation claims in closed-loop simulation at Ts = 100 µs: the designed laws run
// as CompensatorController on AmbRotorPlant (coil behind a 3000 rad/s current amplifier, one
// sample of computational delay), nominal and with m, ks, ki perturbed by ±20 %.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>
#include <utility>
#include <vector>

#include "core/control/amb_compensators.h"
#include "core/control/compensator_controller.h"
#include "core/rigid_plants/amb_rotor.h"
#include "tests/control/amb_loop.h"

namespace maglev::core::control {
namespace {

using Complex = std::complex<double>;
using core::testing::AmbLoop;

constexpr double kTs = 1e-4;
const double kOmega = 100.0 * std::numbers::pi;  // 50 Hz: a period is exactly 200 samples
const std::vector<Complex> kFourPoles{{-150, 150}, {-150, -150}, {-300, 0}, {-400, 0}};
const std::vector<Complex> kFivePoles{{-150, 150}, {-150, -150}, {-300, 0}, {-400, 0}, {-500, 0}};

CoilDriveParameters amplifier() {
  CoilDriveParameters d;
  d.kind = DriveKind::kCurrentAmplifier;
  d.transconductance_a_per_v = 1.0;
  d.bandwidth_rad_s = 3000.0;
  d.current_limit_a = 3.0;
  d.supply_voltage_v = 60.0;
  return d;
}

CompensatorControllerConfig law_config() {
  CompensatorControllerConfig c;
  c.sample_period_s = kTs;
  c.drive = amplifier();
  c.voltage_limits = {-3.0, 3.0};  // ±3 V = ±3 A through G = 1 A/V
  return c;
}

struct Perturbation {
  const char* name;
  double mass, ks, ki;
};
const std::vector<Perturbation> kCases{
    {"nominal", 1.0, 1.0, 1.0}, {"m-20%", 0.8, 1.0, 1.0},   {"m+20%", 1.2, 1.0, 1.0},
    {"ks-20%", 1.0, 0.8, 1.0},  {"ks+20%", 1.0, 1.2, 1.0},  {"ki-20%", 1.0, 1.0, 0.8},
    {"ki+20%", 1.0, 1.0, 1.2},  {"all+20%", 1.2, 1.2, 1.2}, {"all-20%", 0.8, 0.8, 0.8}};
// The corner where the magnet is 20 % stiffer and 20 % weaker at once (a0/b0 × 1.5): the
// designs lose stability there (see ClosedLoopStabilityOverThePerturbations).
const Perturbation kCorner{"ks+20% ki-20%", 1.0, 1.2, 0.8};

AmbRotorParameters perturbed(AmbRotorParameters p, const Perturbation& c) {
  p.mass_kg *= c.mass;
  p.ks_n_per_m *= c.ks;
  p.ki_n_per_a *= c.ki;
  // ε scaled so that the unbalance force m·ε·ω² stays that of the nominal rotor.
  p.eccentricity_m /= c.mass;
  return p;
}

// Steady state under a step force: returns {x [m], i [A]} at the end, paper coordinates.
std::array<double, 2> step_force_response(const AmbRotorParameters& rotor,
                                          const CompensatorDesign& design, double force_n) {
  AmbRotorPlant plant(rotor, amplifier());
  plant.reset_to_equilibrium();
  CompensatorController law(design, 1, law_config());
  AmbLoop loop(plant, kTs);
  loop.run(500, {&law}, 0);
  const std::array<double, 1> f{force_n};
  plant.set_disturbance_force_n(f);
  loop.run(20000, {&law}, 0);  // 2 s: the ki − 20 % loops have poles near −20 rad/s
  EXPECT_FALSE(plant.is_landed());
  return {plant.state().position_m[0], plant.state().current_a[0]};
}

TEST(AmbRegulation, ZeroPowerDrivesTheCurrentToZeroAndSettlesAtMinusA0OverKs) {
  const AmbRotorParameters nominal;
  const CompensatorDesign design =
      design_zero_power(AmbDesignModel::from(nominal, 0.0), Properness::kProper, kFourPoles);
  const double force_n = 2.0;  // away from the magnet: the paper's A0 = −2 N
  const double a0_n = -force_n;
  for (const Perturbation& c : kCases) {
    const AmbRotorParameters rotor = perturbed(nominal, c);
    const auto [x, i] = step_force_response(rotor, design, force_n);
    const double expected_x = -a0_n / rotor.ks_n_per_m;  // towards the magnet
    std::printf("zero-power %-14s x = %.6e m (−A0/ks = %.6e), i = %.3e A\n", c.name, x, expected_x,
                i);
    EXPECT_NEAR(x, expected_x, 1e-4 * expected_x) << c.name;
    EXPECT_NEAR(i, 0.0, 1e-5 * force_n / rotor.ki_n_per_a) << c.name;
  }
}

TEST(AmbRegulation, ZeroPowerOnAVoltageDrivenCoilThroughTheSoftwareCurrentLoop) {
  const AmbRotorParameters rotor;  // R = 2 Ω, L = 10 mH
  AmbRotorPlant plant(rotor);      // voltage drive
  plant.reset_to_equilibrium();
  CompensatorControllerConfig config;
  config.sample_period_s = kTs;
  config.drive.kind = DriveKind::kVoltage;
  config.coil_resistance_ohm = 2.0;
  config.current_loop_gain_v_per_a = 28.0;  // (R + Kc)/L = 3000 rad/s
  config.voltage_limits = {-30.0, 30.0};
  CompensatorController law(
      design_zero_power(AmbDesignModel::from(rotor, 0.0), Properness::kProper, kFourPoles), 1,
      config);
  AmbLoop loop(plant, kTs);
  const std::array<double, 1> f{2.0};
  plant.set_disturbance_force_n(f);
  loop.run(10000, {&law}, 0);
  EXPECT_NEAR(plant.state().position_m[0], 2.0 / rotor.ks_n_per_m, 1e-4 * 2.0 / rotor.ks_n_per_m);
  EXPECT_NEAR(plant.state().current_a[0], 0.0, 1e-7);
}

TEST(AmbRegulation, StrictlyProperZeroPowerToo) {
  const AmbRotorParameters nominal;
  const CompensatorDesign design = design_zero_power(AmbDesignModel::from(nominal, 0.0),
                                                     Properness::kStrictlyProper, kFivePoles);
  for (const Perturbation& c : {kCases[0], kCases[4], kCases[5]}) {
    const AmbRotorParameters rotor = perturbed(nominal, c);
    const auto [x, i] = step_force_response(rotor, design, 2.0);
    EXPECT_NEAR(x, 2.0 / rotor.ks_n_per_m, 1e-4 * 2.0 / rotor.ks_n_per_m) << c.name;
    EXPECT_NEAR(i, 0.0, 1e-6) << c.name;
  }
}

TEST(AmbRegulation, IntegralDrivesTheDisplacementToZero) {
  const AmbRotorParameters nominal;
  const CompensatorDesign design =
      design_integral(AmbDesignModel::from(nominal, 0.0), Properness::kProper, kFourPoles);
  for (const Perturbation& c : kCases) {
    const AmbRotorParameters rotor = perturbed(nominal, c);
    const auto [x, i] = step_force_response(rotor, design, 2.0);
    std::printf("integral   %-14s x = %.3e m, i = %.6f A (−A0/ki = %.6f)\n", c.name, x, i,
                2.0 / rotor.ki_n_per_a);
    EXPECT_NEAR(x, 0.0, 1e-9) << c.name;
    EXPECT_NEAR(i, 2.0 / rotor.ki_n_per_a, 1e-4 * 2.0 / rotor.ki_n_per_a) << c.name;
  }
}

// Whirl, current and bearing-force ripple of the 2-DOF rotor spinning at kOmega under `design`,
// over the last 10 periods after 2.5 s: RMS of |z − mean| for z = x_c, i_c, f_c.
struct Ripple {
  double whirl_m, current_a, force_n;
};

Ripple unbalance_ripple(const AmbRotorParameters& rotor, const CompensatorDesign& design) {
  AmbRotorPlant plant(rotor, amplifier());
  plant.reset_to_equilibrium();
  plant.set_rotor_speed_rad_s(kOmega);
  CompensatorController law(design, 2, law_config());
  AmbLoop loop(plant, kTs);
  loop.run(25000, {&law}, 0);  // 2.5 s: the ki − 20 % loops have poles near −20 rad/s
  std::vector<Complex> x, i, f;
  loop.run(2000, {&law}, 0, [&](const PlantSignals& s) {
    const Complex xc(rotor.nominal_gap_m - s.gap_m[0], rotor.nominal_gap_m - s.gap_m[1]);
    const Complex ic(s.coil_current_a[0], s.coil_current_a[1]);
    x.push_back(xc);
    i.push_back(ic);
    f.push_back(rotor.ks_n_per_m * xc + rotor.ki_n_per_a * ic);  // eq. (53)
  });
  EXPECT_FALSE(plant.is_landed());
  auto rms = [](const std::vector<Complex>& z) {
    Complex mean = 0.0;
    for (const Complex& v : z) mean += v;
    mean /= static_cast<double>(z.size());
    double sum = 0.0;
    for (const Complex& v : z) sum += std::norm(v - mean);
    return std::sqrt(sum / static_cast<double>(z.size()));
  };
  return {rms(x), rms(i), rms(f)};
}

AmbRotorParameters spinning_rotor() {
  AmbRotorParameters p;
  p.dof = 2;
  p.eccentricity_m = 1e-5;  // m·ε·ω² = 0.987 N at 50 Hz
  return p;
}

TEST(AmbRegulation, UnbalanceCompensatorsNullWhirlOrCurrentRippleStructurally) {
  const AmbRotorParameters nominal = spinning_rotor();
  const AmbDesignModel model = AmbDesignModel::from(nominal, kOmega);
  const CompensatorDesign base = design_integral(model, Properness::kProper, kFourPoles);
  const CompensatorDesign whirl =
      design_unbalance(model, kOmega, RegulatedOutput::kDisplacement, StaticRegulation::kIntegral,
                       Properness::kProper, kFivePoles);
  const CompensatorDesign current =
      design_unbalance(model, kOmega, RegulatedOutput::kCurrent, StaticRegulation::kIntegral,
                       Properness::kProper, kFivePoles);
  for (const Perturbation& c : kCases) {
    const AmbRotorParameters rotor = perturbed(nominal, c);
    const Ripple r0 = unbalance_ripple(rotor, base);
    const Ripple rx = unbalance_ripple(rotor, whirl);
    const Ripple ri = unbalance_ripple(rotor, current);
    std::printf(
        "unbalance %-14s base whirl %.3e m, current %.3e A | x-comp whirl %.3e (ratio %.1e) | "
        "i-comp current %.3e (ratio %.1e), whirl %.3e m\n",
        c.name, r0.whirl_m, r0.current_a, rx.whirl_m, rx.whirl_m / r0.whirl_m, ri.current_a,
        ri.current_a / r0.current_a, ri.whirl_m);
    EXPECT_GT(r0.whirl_m, 1e-7) << c.name;  // the base law does whirl
    EXPECT_LT(rx.whirl_m, 1e-3 * r0.whirl_m) << c.name;
    EXPECT_LT(ri.current_a, 1e-3 * r0.current_a) << c.name;
    // Zero current ripple: the rotor whirls with the free-body amplitude w/(m·ω² + ks), i.e.
    // spins about its principal axis (§5.2), as a0 ≪ ω² would make exact.
    const double free_whirl_m = rotor.mass_kg * rotor.eccentricity_m * kOmega * kOmega /
                                (rotor.mass_kg * kOmega * kOmega + rotor.ks_n_per_m) /
                                std::sqrt(1.0);
    EXPECT_NEAR(ri.whirl_m, free_whirl_m, 0.02 * free_whirl_m) << c.name;
  }
}

TEST(AmbRegulation, ForceRegulationIsNotStructurallyStable) {
  const AmbRotorParameters nominal = spinning_rotor();
  const AmbDesignModel model = AmbDesignModel::from(nominal, kOmega);
  const CompensatorDesign base = design_integral(model, Properness::kProper, kFourPoles);
  const CompensatorDesign force =
      design_unbalance(model, kOmega, RegulatedOutput::kForce, StaticRegulation::kIntegral,
                       Properness::kProper, kFivePoles);
  const Ripple r0 = unbalance_ripple(nominal, base);
  const Ripple rf = unbalance_ripple(nominal, force);
  std::printf("force nominal: base %.3e N, compensated %.3e N (ratio %.2e)\n", r0.force_n,
              rf.force_n, rf.force_n / r0.force_n);
  // Nominal: the residual is what the sample delay and the amplifier lag leave (eq. 55 holds
  // for the continuous current-input model only).
  EXPECT_LT(rf.force_n, 0.1 * r0.force_n);
  double worst_ratio = 0.0;
  for (const Perturbation& c : kCases) {
    if (&c == &kCases[0]) continue;
    const AmbRotorParameters rotor = perturbed(nominal, c);
    const double ratio =
        unbalance_ripple(rotor, force).force_n / unbalance_ripple(rotor, base).force_n;
    std::printf("force %-14s ratio %.2e\n", c.name, ratio);
    worst_ratio = std::max(worst_ratio, ratio);
  }
  // §5.5: condition (55) depends on a0 and b0, so ±20 % brings the transmitted force back.
  EXPECT_GT(worst_ratio, 3.0 * rf.force_n / r0.force_n);
}

TEST(AmbRegulation, GyroscopicRotorWhirlIsNulledWithTheGyroscopicDesign) {
  AmbRotorParameters rotor = spinning_rotor();
  rotor.polar_inertia_kg_m2 = 0.003;
  rotor.transverse_inertia_kg_m2 = 0.01;
  const AmbDesignModel model = AmbDesignModel::from(rotor, kOmega);
  const CompensatorDesign base = design_integral(model, Properness::kProper, kFourPoles);
  const CompensatorDesign whirl =
      design_unbalance(model, kOmega, RegulatedOutput::kDisplacement, StaticRegulation::kIntegral,
                       Properness::kProper, kFivePoles);
  for (const Perturbation& c : {kCases[0], kCases[2], kCases[4], kCases[6]}) {
    const AmbRotorParameters r = perturbed(rotor, c);
    const Ripple r0 = unbalance_ripple(r, base);
    const Ripple rx = unbalance_ripple(r, whirl);
    std::printf("gyro %-14s base whirl %.3e m, compensated %.3e m\n", c.name, r0.whirl_m,
                rx.whirl_m);
    EXPECT_LT(rx.whirl_m, 1e-3 * r0.whirl_m) << c.name;
  }
}

// Continuous current-input loops (no delay): slowest closed-loop pole of each design on each
// perturbed rotor. Every listed case is stable; at the ks+20 % ki−20 % corner the loops are
// slow or unstable.
TEST(AmbRegulation, ClosedLoopStabilityOverThePerturbations) {
  const AmbRotorParameters nominal = spinning_rotor();
  const AmbDesignModel model = AmbDesignModel::from(nominal, kOmega);
  const std::vector<std::pair<const char*, CompensatorDesign>> designs{
      {"zero-power", design_zero_power(model, Properness::kProper, kFourPoles)},
      {"integral", design_integral(model, Properness::kProper, kFourPoles)},
      {"unb-x+int", design_unbalance(model, kOmega, RegulatedOutput::kDisplacement,
                                     StaticRegulation::kIntegral, Properness::kProper, kFivePoles)},
      {"unb-i+int", design_unbalance(model, kOmega, RegulatedOutput::kCurrent,
                                     StaticRegulation::kIntegral, Properness::kProper, kFivePoles)},
      {"unb-f+int",
       design_unbalance(model, kOmega, RegulatedOutput::kForce, StaticRegulation::kIntegral,
                        Properness::kProper, kFivePoles)}};
  std::vector<Perturbation> all = kCases;
  all.push_back(kCorner);
  for (const auto& [name, design] : designs) {
    std::printf("%-10s slowest pole:", name);
    for (const Perturbation& c : all) {
      const AmbRotorPlant plant(perturbed(nominal, c));
      const Eigen::VectorXcd p =
          closed_loop_poles(plant.linearize_current_input(), realize(design, 2));
      const double slowest = p.real().maxCoeff();
      std::printf(" %s %.1f", c.name, slowest);
      if (&c != &all.back()) {
        EXPECT_LT(slowest, -1.0) << name << " " << c.name;
      } else {
        // The corner is 3× slower than nominal at best, unstable for i/f regulation.
        EXPECT_GT(slowest, -50.0) << name << " " << c.name;
      }
    }
    std::printf("\n");
  }
}

TEST(AmbRegulation, StandbyZeroPowerTracksAndTakesOverWithoutABump) {
  const AmbRotorParameters rotor;
  AmbRotorPlant plant(rotor, amplifier());
  plant.reset_to_equilibrium();
  core::testing::GapPid pid({7750.0, 6.75e5, 22.5, 0.0, 1.0 / 3000.0}, 1, kTs);
  const CompensatorDesign design =
      design_zero_power(AmbDesignModel::from(rotor, 0.0), Properness::kProper, kFourPoles);
  ASSERT_EQ(design.unstable_controller_pole_count, 1);
  CompensatorController zero_power(design, 1, law_config());
  EXPECT_LT(zero_power.tracking_spectral_radius(), 1.0);
  AmbLoop loop(plant, kTs);
  std::vector<double> applied;
  auto record = [&](const PlantSignals& s) { applied.push_back(s.applied_voltage_v[0]); };
  const std::array<double, 1> f{1.0};
  plant.set_disturbance_force_n(f);
  loop.run(3000, {&pid, &zero_power}, 0, record);  // 0.3 s in shadow, unstable pole and all
  EXPECT_NEAR(zero_power.current_command_a(0), loop.applied_v()[0], 1e-4);
  loop.run(5000, {&pid, &zero_power}, 1, record);
  double largest_step = 0.0;
  for (std::size_t k = 2990; k < 3010; ++k) {
    largest_step = std::max(largest_step, std::abs(applied[k + 1] - applied[k]));
  }
  std::printf("takeover: largest command step around the switch %.3e V (PID current %.4f A)\n",
              largest_step, applied[2999]);
  EXPECT_LT(largest_step, 1e-3);
  EXPECT_NEAR(plant.state().current_a[0], 0.0, 1e-5);  // zero power reached after the switch
}

TEST(AmbRegulation, PidFallbackGainsLevitateBothRigsFromTheTouchdownBearing) {
  // Per-axis gap PID placing (s + 300)³ on the current-input model with G = 1 A/V:
  // kd = 3·300·m/(ki·G), kp = (3·300²·m + ks)/(ki·G), ki_int = 300³·m/(ki·G).
  const core::testing::GapPid::Gains gains{7750.0, 6.75e5, 22.5, 0.0, 1.0 / 3000.0};
  for (int dof : {1, 2}) {
    AmbRotorParameters rotor;
    rotor.dof = dof;
    if (dof == 2) {  // as config/rigs/amb_2dof.yaml: spinning at 50 Hz, unbalanced, gyroscopic
      rotor.rotor_speed_rad_s = kOmega;
      rotor.polar_inertia_kg_m2 = 0.003;
      rotor.transverse_inertia_kg_m2 = 0.01;
    }
    AmbRotorPlant plant(rotor, amplifier());
    plant.reset_to_rest();
    core::testing::GapPid pid(gains, dof, kTs);
    AmbLoop loop(plant, kTs);
    // Lift-off as the guard does it: a reference ramp from the touchdown bearing.
    const double start = rotor.nominal_gap_m + rotor.clearance_m;
    loop.reference_m = [&](double t) { return std::max(rotor.nominal_gap_m, start - 0.005 * t); };
    loop.run(3000, {&pid}, 0);
    loop.run(2000, {&pid}, 0);
    EXPECT_FALSE(plant.is_landed()) << dof;
    const double r = std::hypot(plant.state().position_m[0], plant.state().position_m[1]);
    std::printf("PID dof %d: |x| = %.3e m after 0.5 s\n", dof, r);
    EXPECT_LT(r, dof == 1 ? 1e-8 : 2e-5) << dof;  // 2-DOF: the unbalance whirl remains
  }
}

}  // namespace
}  // namespace maglev::core::control
