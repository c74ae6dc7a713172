// AmbRotorPlant (paper 002, eqs. 7–18) against closed-form solutions of its own equations.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <array>
#include <cmath>
#include <numbers>

#include "core/rigid_plants/amb_rotor.h"

namespace maglev::core {
namespace {

CoilDriveParameters ideal_amplifier() {
  CoilDriveParameters d;
  d.kind = DriveKind::kCurrentAmplifier;
  d.transconductance_a_per_v = 1.0;
  d.current_limit_a = 3.0;
  return d;
}

// m·ẍ = ks·x + F·cos(ωt + γ) from rest at x = 0: x = A·cosh(pt) + B·sinh(pt) + C·cos(ωt + γ).
double forced_response_m(const AmbRotorParameters& p, double omega, double gamma, double t) {
  const double force_n = p.mass_kg * p.eccentricity_m * omega * omega;
  const double rate = std::sqrt(p.ks_n_per_m / p.mass_kg);
  const double c = -force_n / (p.mass_kg * omega * omega + p.ks_n_per_m);
  const double a = -c * std::cos(gamma);
  const double b = c * omega * std::sin(gamma) / rate;
  return a * std::cosh(rate * t) + b * std::sinh(rate * t) + c * std::cos(omega * t + gamma);
}

TEST(AmbRotor, UnbalanceForceHasAmplitudeMEpsOmegaSquaredAndPhaseGamma) {
  AmbRotorParameters p;
  p.dof = 2;
  p.current_model = AmbCurrentModel::kIdealCurrent;
  p.rotor_speed_rad_s = 300.0;
  p.unbalance_phase_rad = 0.7;
  AmbRotorPlant plant(p, ideal_amplifier());
  plant.reset_to_equilibrium();
  EXPECT_NEAR(plant.unbalance_force_amplitude_n(), 1.0 * 1e-5 * 9e4, 1e-12);  // 0.9 N
  const std::array<double, 2> zero{0.0, 0.0};
  const double ts = 1e-4;
  for (int k = 0; k < 100; ++k) plant.advance(zero, ts);  // 10 ms
  const double t = 100 * ts;
  // x sees cos(ωt + γ), y sees sin(ωt + γ) = cos(ωt + γ − π/2).
  const double x = forced_response_m(p, 300.0, 0.7, t);
  const double y = forced_response_m(p, 300.0, 0.7 - std::numbers::pi / 2, t);
  EXPECT_NEAR(plant.state().position_m[0], x, 1e-9 * std::abs(x) + 1e-13);
  EXPECT_NEAR(plant.state().position_m[1], y, 1e-9 * std::abs(y) + 1e-13);
  const auto w = plant.unbalance_force_n();
  EXPECT_NEAR(w[0], 0.9 * std::cos(300.0 * t + 0.7), 1e-9);
  EXPECT_NEAR(w[1], 0.9 * std::sin(300.0 * t + 0.7), 1e-9);
}

TEST(AmbRotor, SpeedChangeKeepsThePhaseContinuous) {
  AmbRotorParameters p;
  p.dof = 2;
  p.rotor_speed_rad_s = 200.0;
  AmbRotorPlant plant(p);
  plant.reset_to_equilibrium();
  const std::array<double, 2> zero{0.0, 0.0};
  for (int k = 0; k < 50; ++k) plant.advance(zero, 1e-4);
  const double angle_before = plant.rotor_angle_rad();
  const auto w_before = plant.unbalance_force_n();
  plant.set_rotor_speed_rad_s(400.0);
  EXPECT_DOUBLE_EQ(plant.rotor_angle_rad(), angle_before);
  const auto w_after = plant.unbalance_force_n();
  // Same direction, 4× the magnitude (ω² scaling).
  EXPECT_NEAR(std::atan2(w_after[1], w_after[0]), std::atan2(w_before[1], w_before[0]), 1e-12);
  EXPECT_NEAR(std::hypot(w_after[0], w_after[1]), 4.0 * std::hypot(w_before[0], w_before[1]),
              1e-12);
  plant.advance(zero, 1e-4);
  EXPECT_NEAR(plant.rotor_angle_rad(),
              std::remainder(angle_before + 400.0 * 1e-4, 2 * std::numbers::pi), 1e-12);
}

TEST(AmbRotor, GapIsNominalMinusDisplacementAndForceAwayFromMagnetOpensIt) {
  AmbRotorParameters p;
  p.eccentricity_m = 0.0;
  p.current_model = AmbCurrentModel::kIdealCurrent;
  AmbRotorPlant plant(p, ideal_amplifier());
  plant.reset_to_equilibrium();
  const std::array<double, 1> force{1.0};  // 1 N away from the magnet
  plant.set_disturbance_force_n(force);
  const std::array<double, 1> zero{0.0};
  for (int k = 0; k < 10; ++k) plant.advance(zero, 1e-4);
  PlantSignals s;
  plant.measure(s);
  EXPECT_LT(plant.state().position_m[0], 0.0);  // paper x: away from the magnet is negative
  EXPECT_DOUBLE_EQ(s.gap_m[0], p.nominal_gap_m - plant.state().position_m[0]);
  EXPECT_GT(s.gap_m[0], p.nominal_gap_m);
  // Positive current attracts: from rest at x = 0 a current step moves x towards the magnet
  // by ki·i/ks·(cosh(pt) − 1).
  plant.reset_to_equilibrium();
  plant.set_disturbance_force_n({});
  const std::array<double, 1> command{0.1};  // 0.1 A through the ideal amplifier
  for (int k = 0; k < 20; ++k) plant.advance(command, 1e-4);
  const double rate = std::sqrt(p.ks_n_per_m / p.mass_kg);
  const double expected = p.ki_n_per_a * 0.1 / p.ks_n_per_m * (std::cosh(rate * 2e-3) - 1.0);
  EXPECT_NEAR(plant.state().position_m[0], expected, 1e-9 * expected);
}

TEST(AmbRotor, RestsOnTheTouchdownBearingAndStopsAreInelastic) {
  AmbRotorParameters p;
  AmbRotorPlant plant(p);
  ASSERT_TRUE(plant.is_landed());
  PlantSignals s;
  plant.measure(s);
  EXPECT_DOUBLE_EQ(s.gap_m[0], p.nominal_gap_m + p.clearance_m);
  const std::array<double, 1> zero{0.0};
  for (int k = 0; k < 1000; ++k) plant.advance(zero, 1e-4);
  EXPECT_TRUE(plant.is_landed());
  EXPECT_DOUBLE_EQ(plant.state().position_m[0], -p.clearance_m);
  // 2-DOF: flung outwards at 45°, it ends on the circle |x_c| = c, not beyond.
  p.dof = 2;
  p.eccentricity_m = 0.0;
  AmbRotorPlant rotor(p);
  AmbRotorState st;
  st.position_m = {1e-4, 1e-4};
  st.velocity_m_s = {0.1, 0.1};
  rotor.set_state(st);
  const std::array<double, 2> zero2{0.0, 0.0};
  for (int k = 0; k < 200; ++k) rotor.advance(zero2, 1e-4);
  EXPECT_TRUE(rotor.is_landed());
  EXPECT_NEAR(std::hypot(rotor.state().position_m[0], rotor.state().position_m[1]), p.clearance_m,
              1e-15);
}

TEST(AmbRotor, VoltageDrivenCoilChargesWithTimeConstantLOverR) {
  AmbRotorParameters p;
  AmbRotorPlant plant(p);  // default drive: voltage
  plant.reset_to_rest();
  const std::array<double, 1> volts{1.0};
  for (int k = 0; k < 50; ++k) plant.advance(volts, 1e-4);
  const double tau = p.inductance_h / p.coil_resistance_ohm;
  EXPECT_NEAR(plant.state().current_a[0],
              (1.0 / p.coil_resistance_ohm) * (1 - std::exp(-5e-3 / tau)), 1e-9);
}

TEST(AmbRotor, LinearisationsHaveThePaperPoles) {
  AmbRotorParameters p;
  p.dof = 2;
  p.polar_inertia_kg_m2 = 0.003;
  p.transverse_inertia_kg_m2 = 0.01;
  p.rotor_speed_rad_s = 500.0;
  CoilDriveParameters amp = ideal_amplifier();
  amp.bandwidth_rad_s = 3000.0;
  AmbRotorPlant plant(p, amp);
  const LinearModel lin = plant.linearize_current_input();
  const Eigen::VectorXcd eig = Eigen::EigenSolver<Eigen::MatrixXd>(lin.A).eigenvalues();
  // Complex form: s² − j·γ·s − a0 = 0 and its conjugate, γ = (Ip/It)·ω = 150 rad/s.
  const std::complex<double> j(0.0, 1.0);
  const double gamma = 0.3 * 500.0;
  for (double sign : {1.0, -1.0}) {
    for (double root : {1.0, -1.0}) {
      const std::complex<double> s =
          (sign * j * gamma + root * std::sqrt(std::complex<double>(-gamma * gamma + 4 * p.a0()))) /
          2.0;
      double best = 1e9;
      for (int k = 0; k < eig.size(); ++k) best = std::min(best, std::abs(eig[k] - s));
      EXPECT_LT(best, 1e-9 * std::abs(s)) << s;
    }
  }
  const LinearModel cmd = plant.linearize_command_input();
  ASSERT_EQ(cmd.state_count(), 6);
  EXPECT_DOUBLE_EQ(cmd.A(4, 4), -3000.0);
  EXPECT_DOUBLE_EQ(cmd.B(4, 0), 3000.0);
  EXPECT_DOUBLE_EQ(cmd.A(2, 4), p.b0());
}

TEST(AmbRotor, RejectsInconsistentParameters) {
  AmbRotorParameters p;
  p.clearance_m = p.nominal_gap_m;
  EXPECT_THROW(AmbRotorPlant{p}, std::invalid_argument);
  p = {};
  p.polar_inertia_kg_m2 = 0.01;  // needs dof 2 and It
  EXPECT_THROW(AmbRotorPlant{p}, std::invalid_argument);
  p = {};
  p.current_model = AmbCurrentModel::kIdealCurrent;  // with a voltage drive
  EXPECT_THROW(AmbRotorPlant{p}, std::invalid_argument);
}

}  // namespace
}  // namespace maglev::core
