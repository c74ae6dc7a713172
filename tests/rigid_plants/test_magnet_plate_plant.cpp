// MagnetPlatePlant against paper 001 (Table 3 closed forms, both plates), its rigid-body modal
// structure, its own nonlinear derivative, the stops and the disturbance input.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "core/rigid_plants/magnet_plate_plant.h"

namespace maglev::core {
namespace {

constexpr double kGap_m = 5.0e-3;  // Table 3: X
constexpr double kX1_m = 5.0e-3 + 2.8e-3;
constexpr double kK = 8.5e-4;  // Table 3: k [N·m²/A²]

using Plant = MagnetPlatePlant;

void expect_within(double actual, double expected, double relative) {
  EXPECT_NEAR(actual, expected, std::abs(expected) * relative) << "expected " << expected;
}

std::vector<double> sorted_real_parts(const Eigen::MatrixXd& a) {
  const Eigen::VectorXcd poles = a.eigenvalues();
  std::vector<double> re;
  for (Eigen::Index j = 0; j < poles.size(); ++j) {
    EXPECT_NEAR(poles[j].imag(), 0.0, 1e-6) << "open-loop poles of the plate are real";
    re.push_back(poles[j].real());
  }
  std::sort(re.begin(), re.end());
  return re;
}

// Table 3 (plate 1): m = 0.134 kg (a quarter of 0.537), X = 5 mm, k = 8.50e-4, x0 = 2.80e-3,
// I = 0.309 A; Kx = 2kI²/(X + x0)³, Ki = 2kI/(X + x0)² (eq. 12). The model holds m, k, x0, X and
// takes I from the force balance, so it lands 0.7 % below the printed I (the 1.6 % force
// mismatch of Table 3, halved by the square root).
TEST(MagnetPlate, Plate1OperatingPointMatchesTable3) {
  const MagnetPlateParameters p = MagnetPlateParameters::plate1();
  expect_within(p.per_magnet_mass_kg(), 0.134, 2e-3);
  const double i_a = p.per_magnet_equilibrium_current_a(kGap_m);
  expect_within(i_a, kX1_m * std::sqrt(0.537 / 4 * 9.8 / kK), 1e-12);
  expect_within(i_a, 0.3069, 1e-4);
  expect_within(i_a, 0.309, 8e-3);  // printed
  const double kx = p.position_stiffness_n_per_m(kGap_m);
  const double ki = p.current_gain_n_per_a(kGap_m);
  expect_within(kx, 2.0 * (0.537 / 4) * 9.8 / kX1_m, 1e-12);  // = 2kI²/X1³ at the balance
  expect_within(kx, 337.35, 1e-4);
  expect_within(ki, 8.5746, 1e-4);
  // Table 3's closed forms with the printed current, within the paper's own 1.6 % imbalance.
  const double kx_table3 = 2.0 * kK * 0.309 * 0.309 / (kX1_m * kX1_m * kX1_m);  // 342.0 N/m
  const double ki_table3 = 2.0 * kK * 0.309 / (kX1_m * kX1_m);                  // 8.634 N/A
  expect_within(kx, kx_table3, 0.016);
  expect_within(ki, ki_table3, 0.008);
  // The unstable pole sqrt(Kx/m) = sqrt(2g/(X + x0)) = 50.13 rad/s (Table 3 values: 50.52).
  expect_within(p.open_loop_unstable_pole_rad_s(kGap_m), std::sqrt(2.0 * 9.8 / kX1_m), 1e-12);
  expect_within(p.open_loop_unstable_pole_rad_s(kGap_m), std::sqrt(kx_table3 / 0.134), 0.008);

  const Plant plant(p);
  const LinearModel siso = plant.per_magnet_linearization(kGap_m);
  ASSERT_EQ(siso.state_count(), 2);
  expect_within(siso.A(1, 0), kx / p.per_magnet_mass_kg(), 1e-12);
  expect_within(siso.B(1, 0), -ki / p.per_magnet_mass_kg(), 1e-12);
  expect_within(siso.u_op[0], i_a, 1e-12);
  const std::vector<double> poles = sorted_real_parts(siso.A);
  expect_within(poles[1], 50.128, 1e-4);
  expect_within(poles[0], -50.128, 1e-4);
}

// Plate 2 under the same magnets (Table 3's k, x0, X, the mass of Table 2): more current, stiffer
// spring, the same unstable pole, since sqrt(Kx/m) = sqrt(2g/(X + x0)) does not depend on m.
TEST(MagnetPlate, Plate2OperatingPointFollowsTable3ClosedForms) {
  const MagnetPlateParameters p = MagnetPlateParameters::plate2();
  expect_within(p.per_magnet_mass_kg(), 0.937 / 4, 1e-12);
  const double i_a = p.per_magnet_equilibrium_current_a(kGap_m);
  expect_within(i_a, kX1_m * std::sqrt(0.937 / 4 * 9.8 / kK), 1e-12);
  expect_within(i_a, 0.40536, 1e-4);
  expect_within(p.position_stiffness_n_per_m(kGap_m), 2.0 * kK * i_a * i_a / std::pow(kX1_m, 3),
                1e-12);
  expect_within(p.position_stiffness_n_per_m(kGap_m), 588.63, 1e-4);
  expect_within(p.current_gain_n_per_a(kGap_m), 2.0 * kK * i_a / (kX1_m * kX1_m), 1e-12);
  expect_within(p.current_gain_n_per_a(kGap_m), 11.327, 1e-4);
  expect_within(p.open_loop_unstable_pole_rad_s(kGap_m),
                MagnetPlateParameters::plate1().open_loop_unstable_pole_rad_s(kGap_m), 1e-12);
  // The swap is a parameter change only: mass and thickness.
  MagnetPlateParameters swapped = MagnetPlateParameters::plate1();
  swapped.mass_kg = 0.937;
  swapped.thickness_m = 0.5e-3;
  const Plant a(swapped);
  const Plant b(p);
  EXPECT_EQ(a.linearize(kGap_m).A, b.linearize(kGap_m).A);
  EXPECT_EQ(a.linearize(kGap_m).B, b.linearize(kGap_m).B);
}

TEST(MagnetPlate, EquilibriumIsAFixedPointWithEqualShares) {
  for (const MagnetPlateParameters& p :
       {MagnetPlateParameters::plate1(), MagnetPlateParameters::plate2()}) {
    const Plant plant(p);
    const Plant::MagnetVector force_n = plant.equilibrium_forces_n();
    const Plant::MagnetVector current_a = plant.equilibrium_currents_a(kGap_m);
    for (int c = 0; c < 4; ++c) {
      expect_within(force_n[c], p.mass_kg * 9.8 / 4, 1e-12);
      expect_within(current_a[c], p.per_magnet_equilibrium_current_a(kGap_m), 1e-12);
    }
    const LinearModel model = plant.linearize(kGap_m);
    const Plant::StateVector x_op = model.x_op;
    const Plant::MagnetVector u_op = model.u_op;
    EXPECT_NEAR(plant.derivative(x_op, u_op).norm(), 0.0, 1e-10);
    for (int c = 0; c < 4; ++c) expect_within(u_op[c], 10.0 * current_a[c], 1e-12);  // R·I
  }
}

// Heave ±sqrt(4Kx/m), pitch and roll ±sqrt(4Kx·d²/J) with J = m(a² + t²)/12 and d = a/4 (the
// layout), and four coil poles −R/L for the voltage model.
TEST(MagnetPlate, OpenLoopPolesAreTheRigidBodyModes) {
  for (const MagnetPlateParameters& p :
       {MagnetPlateParameters::plate1(), MagnetPlateParameters::plate2()}) {
    const Plant plant(p);
    const double kx = p.position_stiffness_n_per_m(kGap_m);
    const double heave = std::sqrt(4.0 * kx / p.mass_kg);
    const double j = p.mass_kg * (0.25 + p.thickness_m * p.thickness_m) / 12.0;
    expect_within(p.tilt_inertia_kg_m2(), j, 1e-12);
    const double tilt = std::sqrt(4.0 * kx * 0.125 * 0.125 / j);
    expect_within(heave, 50.128, 1e-4);
    expect_within(tilt, 43.412, 1e-4);  // sqrt(3)/2 of heave: the quadrant lumping
    const std::vector<double> current_poles =
        sorted_real_parts(plant.linearize_current_input(kGap_m).A);
    const std::vector<double> expected{-heave, -tilt, -tilt, tilt, tilt, heave};
    ASSERT_EQ(current_poles.size(), expected.size());
    for (std::size_t n = 0; n < expected.size(); ++n) {
      EXPECT_NEAR(current_poles[n], expected[n], 1e-8 * heave) << n;
    }
    const std::vector<double> voltage_poles = sorted_real_parts(plant.linearize(kGap_m).A);
    const double coil = -10.0 / 0.218;
    const std::vector<double> expected_v{-heave, coil,  coil, coil, coil,
                                         -tilt,  -tilt, tilt, tilt, heave};
    ASSERT_EQ(voltage_poles.size(), expected_v.size());
    for (std::size_t n = 0; n < expected_v.size(); ++n) {
      EXPECT_NEAR(voltage_poles[n], expected_v[n], 1e-6 * heave) << n;
    }
  }
}

// Symmetric plate: heave, pitch and roll are decoupled, each driven by one current pattern, and
// the fourth pattern (twist) moves nothing: a rigid plate has three gap modes for four sensors.
TEST(MagnetPlate, HeavePitchRollDecoupleOnTheSymmetricPlate) {
  const Plant plant(MagnetPlateParameters::plate1());
  const MagnetPlateParameters& p = plant.parameters();
  const LinearModel model = plant.linearize_current_input(kGap_m);
  const Eigen::Matrix3d stiffness = model.A.block<3, 3>(3, 0);
  EXPECT_LT((stiffness - Eigen::Matrix3d(stiffness.diagonal().asDiagonal())).norm(),
            1e-12 * stiffness.norm());
  // Corner signs in x and y for c0 (+,+), c1 (−,+), c2 (−,−), c3 (+,−).
  const Eigen::Vector4d heave(1, 1, 1, 1), pitch(1, -1, -1, 1), roll(1, 1, -1, -1),
      twist(1, -1, 1, -1);
  const Eigen::MatrixXd b = model.B.bottomRows(3);
  const double ki = p.current_gain_n_per_a(kGap_m);
  const Eigen::Vector3d heave_acc = b * heave, pitch_acc = b * pitch, roll_acc = b * roll,
                        twist_acc = b * twist;
  const double scale = ki / p.mass_kg;
  EXPECT_NEAR(heave_acc[0], -4.0 * ki / p.mass_kg, 1e-12 * scale);
  EXPECT_NEAR(heave_acc.tail<2>().norm(), 0.0, 1e-12 * scale);
  EXPECT_NEAR(pitch_acc[1], -4.0 * 0.125 * ki / p.tilt_inertia_kg_m2(), 1e-12 * scale);
  EXPECT_NEAR(pitch_acc[0], 0.0, 1e-12 * scale);
  EXPECT_NEAR(pitch_acc[2], 0.0, 1e-12 * scale);
  EXPECT_NEAR(roll_acc[2], -4.0 * 0.125 * ki / p.tilt_inertia_kg_m2(), 1e-12 * scale);
  EXPECT_NEAR(roll_acc.head<2>().norm(), 0.0, 1e-12 * scale);
  EXPECT_NEAR(twist_acc.norm(), 0.0, 1e-12 * scale);
  // The heave mode is the paper's per-magnet SISO model exactly.
  const LinearModel siso = plant.per_magnet_linearization(kGap_m);
  EXPECT_NEAR(model.A(3, 0), siso.A(1, 0), 1e-12 * siso.A(1, 0));
  EXPECT_NEAR(heave_acc[0], siso.B(1, 0), 1e-12 * scale);  // one common δi on all four

  // Nonlinear: a common current offset leaves the level plate level.
  Plant sim(MagnetPlateParameters::plate1());
  sim.reset_to_equilibrium(kGap_m);
  const Eigen::Vector4d u = plant.linearize(kGap_m).u_op + Eigen::Vector4d::Constant(0.05);
  const std::array<double, 4> command{u[0], u[1], u[2], u[3]};
  for (int k = 0; k < 100; ++k) sim.advance(command, 1e-4);
  EXPECT_LT(sim.state()[0], kGap_m - 1e-6);  // pulled up
  EXPECT_NEAR(sim.state()[1], 0.0, 1e-15);
  EXPECT_NEAR(sim.state()[2], 0.0, 1e-15);
}

void expect_matches_finite_differences(const Plant& plant, const LinearModel& model) {
  ASSERT_EQ(model.state_count(), 10);
  ASSERT_EQ(model.input_count(), 4);
  const Plant::StateVector x_op = model.x_op;
  const Plant::MagnetVector u_op = model.u_op;
  EXPECT_NEAR(plant.derivative(x_op, u_op).norm(), 0.0, 1e-10);
  Plant::StateVector step;
  step << 1e-7, 1e-6, 1e-6, 1e-5, 1e-4, 1e-4, 1e-5, 1e-5, 1e-5, 1e-5;
  Eigen::Matrix<double, 10, 10> a_fd;
  for (int j = 0; j < 10; ++j) {
    Plant::StateVector dx = Plant::StateVector::Zero();
    dx[j] = step[j];
    a_fd.col(j) =
        (plant.derivative(x_op + dx, u_op) - plant.derivative(x_op - dx, u_op)) / (2 * step[j]);
  }
  Eigen::Matrix<double, 10, 4> b_fd;
  for (int c = 0; c < 4; ++c) {
    Plant::MagnetVector du = Plant::MagnetVector::Zero();
    du[c] = 1e-3;
    b_fd.col(c) = (plant.derivative(x_op, u_op + du) - plant.derivative(x_op, u_op - du)) / 2e-3;
  }
  EXPECT_LT((a_fd - model.A).norm() / model.A.norm(), 1e-7) << "A\n" << model.A << "\nFD\n" << a_fd;
  EXPECT_LT((b_fd - model.B).norm() / model.B.norm(), 1e-9) << "B\n" << model.B << "\nFD\n" << b_fd;
  // Outputs are the four gaps, linear in the configuration (small-angle kinematics).
  Plant::StateVector dx = Plant::StateVector::Zero();
  dx.head<3>() << 2e-4, -3e-4, 5e-4;
  const Eigen::Vector4d gap_change = plant.magnet_gaps_m(x_op + dx) - plant.magnet_gaps_m(x_op);
  EXPECT_LT((gap_change - model.C * dx).norm(), 1e-18);
  EXPECT_EQ(model.D.norm(), 0.0);
}

TEST(MagnetPlate, VoltageLinearisationMatchesFiniteDifferences) {
  for (const MagnetPlateParameters& p :
       {MagnetPlateParameters::plate1(), MagnetPlateParameters::plate2()}) {
    const Plant plant(p);
    expect_matches_finite_differences(plant, plant.linearize(kGap_m));
    const LinearModel command = plant.linearize_command(kGap_m);
    EXPECT_EQ(command.A, plant.linearize(kGap_m).A);  // voltage drive: the same model
  }
}

TEST(MagnetPlate, CurrentAmplifierLinearisationMatchesFiniteDifferences) {
  CoilDriveParameters drive;
  drive.kind = DriveKind::kCurrentAmplifier;
  drive.transconductance_a_per_v = 0.1;
  drive.bandwidth_rad_s = 2000.0;
  const Plant plant(MagnetPlateParameters::plate2(), drive);
  const LinearModel model = plant.linearize_command(kGap_m);
  expect_matches_finite_differences(plant, model);
  for (int c = 0; c < 4; ++c) {
    EXPECT_DOUBLE_EQ(model.A(6 + c, 6 + c), -2000.0);
    EXPECT_DOUBLE_EQ(model.B(6 + c, c), 200.0);
    EXPECT_NEAR(model.u_op[c], 0.40536 / 0.1, 1e-3);
  }
}

// A non-symmetric layout: the weight share is no longer equal, the linearisation still matches.
TEST(MagnetPlate, AsymmetricLayoutStillLinearisesCorrectly) {
  MagnetPlateParameters p = MagnetPlateParameters::plate1();
  p.magnet_positions_m = {{{0.2, 0.15}, {-0.1, 0.2}, {-0.15, -0.1}, {0.12, -0.2}}};
  const Plant plant(p);
  const Plant::MagnetVector f = plant.equilibrium_forces_n();
  EXPECT_NEAR(f.sum(), p.mass_kg * 9.8, 1e-12);
  double moment_x = 0.0, moment_y = 0.0;
  for (int c = 0; c < 4; ++c) {
    moment_x += f[c] * p.magnet_positions_m[c][0];
    moment_y += f[c] * p.magnet_positions_m[c][1];
  }
  EXPECT_NEAR(moment_x, 0.0, 1e-12);
  EXPECT_NEAR(moment_y, 0.0, 1e-12);
  EXPECT_GT(f.maxCoeff() - f.minCoeff(), 0.01);
  expect_matches_finite_differences(plant, plant.linearize(kGap_m));
}

TEST(MagnetPlate, RestingFlatOnTheSupportsWithZeroVoltageStaysPut) {
  Plant plant(MagnetPlateParameters::plate2());
  plant.reset_to_rest();
  EXPECT_TRUE(plant.is_landed());
  const std::array<double, 4> zero{};
  for (int k = 0; k < 10000; ++k) plant.advance(zero, 1e-4);
  EXPECT_TRUE(plant.is_landed());
  const Plant::MagnetVector gaps = plant.magnet_gaps_m(plant.state());
  for (int c = 0; c < 4; ++c) EXPECT_NEAR(gaps[c], 8e-3, 1e-15);
  EXPECT_NEAR(plant.state().segment<5>(1).norm(), 0.0, 1e-15);  // level and still
  EXPECT_NEAR(plant.time_s(), 1.0, 1e-9);
  PlantSignals s;
  plant.measure(s);
  EXPECT_EQ(s.channel_count, 4);
  EXPECT_NEAR(s.gap_m[3], 8e-3, 1e-15);
  EXPECT_EQ(s.coil_current_a[3], 0.0);
}

// One corner driven hard: that corner hits its face, the contact impulse swings the far corner up
// (the plate pivots about the pinned corner) and it falls back; no gap ever leaves
// [face, support]. It settles pinned at c0, resting on c2, c1 = c3 midway (a rigid plane). De-
// energised, it falls back and comes to rest flat on all four supports.
TEST(MagnetPlate, StopsHoldEveryCornerAndThePlateLandsFlat) {
  Plant plant(MagnetPlateParameters::plate1());
  plant.reset_to_rest();
  const std::array<double, 4> one_corner{30.0, 0.0, 0.0, 0.0};
  bool reached_face = false;
  double far_corner_min_m = 1.0;
  for (int k = 0; k < 3000; ++k) {
    plant.advance(one_corner, 1e-4);
    const Plant::MagnetVector gaps = plant.magnet_gaps_m(plant.state());
    ASSERT_GE(gaps.minCoeff(), -1e-13) << "tick " << k;
    ASSERT_LE(gaps.maxCoeff(), 8e-3 + 1e-13) << "tick " << k;
    ASSERT_TRUE(plant.state().allFinite());
    reached_face = reached_face || plant.is_at_magnet_face();
    far_corner_min_m = std::min(far_corner_min_m, gaps[2]);
  }
  EXPECT_TRUE(reached_face);
  EXPECT_TRUE(plant.is_at_magnet_face());
  EXPECT_TRUE(plant.is_landed());
  EXPECT_LT(far_corner_min_m, 4e-3);  // the swing after the impact
  const Plant::MagnetVector pinned = plant.magnet_gaps_m(plant.state());
  EXPECT_NEAR(pinned[0], 0.0, 1e-12);
  EXPECT_NEAR(pinned[1], 4e-3, 1e-12);
  EXPECT_NEAR(pinned[2], 8e-3, 1e-12);
  EXPECT_NEAR(pinned[3], 4e-3, 1e-12);
  EXPECT_NEAR(plant.state().segment<3>(3).norm(), 0.0, 1e-12);
  const std::array<double, 4> zero{};
  for (int k = 0; k < 20000; ++k) plant.advance(zero, 1e-4);
  const Plant::MagnetVector gaps = plant.magnet_gaps_m(plant.state());
  for (int c = 0; c < 4; ++c) EXPECT_NEAR(gaps[c], 8e-3, 1e-12) << c;
  EXPECT_NEAR(plant.state().segment<3>(3).norm(), 0.0, 1e-12);
}

TEST(MagnetPlate, FreeFallAndFreeRotationAreExact) {
  MagnetPlateParameters p = MagnetPlateParameters::plate1();
  p.support_gap_m = 0.5;  // room to fall
  Plant plant(p);
  Plant::StateVector x = Plant::StateVector::Zero();
  x[0] = kGap_m;
  x[4] = 0.01;  // pitch rate [rad/s]: no torque acts without current
  plant.set_state(x);
  const std::array<double, 4> zero{};
  for (int k = 0; k < 1000; ++k) plant.advance(zero, 1e-4);  // 0.1 s
  EXPECT_NEAR(plant.state()[0], kGap_m + 0.5 * 9.8 * 0.01, 1e-12);
  EXPECT_NEAR(plant.state()[3], 0.98, 1e-12);
  EXPECT_NEAR(plant.state()[1], 0.001, 1e-15);
  EXPECT_NEAR(plant.state()[4], 0.01, 1e-15);
}

// A force at one magnet accelerates that corner by F·(1/m + x²/J + y²/J) = 2.5·F/m for the
// quadrant layout, and the plate as a whole by F/m; equal forces at all four give 4F/m of heave.
TEST(MagnetPlate, DisturbanceForceGivesTheExpectedAcceleration) {
  const MagnetPlateParameters p = MagnetPlateParameters::plate1();
  Plant plant(p);
  plant.reset_to_equilibrium(kGap_m);
  const Plant::MagnetVector u_op = plant.linearize(kGap_m).u_op;
  const std::array<double, 4> one{0.1, 0.0, 0.0, 0.0};
  plant.set_disturbance_force_n(one);
  const Plant::StateVector d = plant.derivative(plant.state(), u_op);
  const double j = p.tilt_inertia_kg_m2();
  EXPECT_NEAR(d[3], 0.1 / p.mass_kg, 1e-9);
  EXPECT_NEAR(d[4], 0.1 * 0.125 / j, 1e-9);
  EXPECT_NEAR(d[5], 0.1 * 0.125 / j, 1e-9);
  const double corner_acc = d[3] + 0.125 * d[4] + 0.125 * d[5];
  const double thin = 0.25 / (0.25 + p.thickness_m * p.thickness_m);  // J's thickness term
  EXPECT_NEAR(corner_acc, 0.1 / p.mass_kg * (1.0 + 1.5 * thin), 1e-9);
  // Integrated: ½·a·t² at corner 0 after 2 ms, to the magnetic spring's (ω·t)²/12 ≈ 8e-4.
  const std::array<double, 4> command{u_op[0], u_op[1], u_op[2], u_op[3]};
  for (int k = 0; k < 20; ++k) plant.advance(command, 1e-4);
  const double moved_m = plant.magnet_gaps_m(plant.state())[0] - kGap_m;
  EXPECT_NEAR(moved_m, 0.5 * corner_acc * 4e-6, 2e-3 * 0.5 * corner_acc * 4e-6);
  // Equal forces at all four magnets: pure heave.
  const std::array<double, 4> all{0.1, 0.1, 0.1, 0.1};
  plant.reset_to_equilibrium(kGap_m);
  plant.set_disturbance_force_n(all);
  const Plant::StateVector h = plant.derivative(plant.state(), u_op);
  EXPECT_NEAR(h[3], 0.4 / p.mass_kg, 1e-9);
  EXPECT_NEAR(h.segment<2>(4).norm(), 0.0, 1e-9);
  // reset_to_rest() clears it; missing entries count as zero.
  plant.reset_to_rest();
  EXPECT_NEAR(plant.derivative(plant.state(), Plant::MagnetVector::Zero())[3], 9.8, 1e-12);
  plant.set_disturbance_force_n(std::span<const double>(one.data(), 0));
  EXPECT_NEAR(plant.derivative(plant.state(), Plant::MagnetVector::Zero())[3], 9.8, 1e-12);
}

TEST(MagnetPlate, RejectsBadParameters) {
  MagnetPlateParameters p;
  p.mass_kg = -1.0;
  EXPECT_THROW(Plant{p}, std::invalid_argument);
  p = MagnetPlateParameters{};
  p.support_gap_m = 4e-3;  // above the operating gap
  EXPECT_THROW(Plant{p}, std::invalid_argument);
  p = MagnetPlateParameters{};
  p.magnet_positions_m[0] = {0.3, 0.0};  // off the 0.5 m plate
  EXPECT_THROW(Plant{p}, std::invalid_argument);
  p = MagnetPlateParameters{};
  p.magnet_positions_m = {{{0.1, 0.1}, {0.0, 0.0}, {-0.1, -0.1}, {0.1, -0.1}}};  // 3 collinear
  EXPECT_THROW(Plant{p}, std::invalid_argument);
  p = MagnetPlateParameters{};
  p.magnet_positions_m = {{{0.2, 0.2}, {0.1, 0.2}, {0.1, 0.1}, {0.2, 0.1}}};  // centroid outside
  EXPECT_THROW(Plant{p}, std::invalid_argument);
  CoilDriveParameters drive;
  drive.kind = DriveKind::kCurrentAmplifier;
  drive.bandwidth_rad_s = -1.0;
  EXPECT_THROW(Plant(MagnetPlateParameters{}, drive), std::invalid_argument);
}

}  // namespace
}  // namespace maglev::core
