// BallPlant behind a current amplifier (core/coil_drive.h): the coil current follows G·u with the
// stage's bandwidth, the supply slew-limits large steps, the current limit clamps, and the
// command linearisation agrees with the nonlinear model.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "core/ball/ball_plant.h"
#include "core/coil_drive.h"

namespace maglev::core {
namespace {

constexpr double kGap_m = 1.6e-3;

CoilDriveParameters current_amplifier() {
  CoilDriveParameters drive;
  drive.kind = DriveKind::kCurrentAmplifier;
  drive.transconductance_a_per_v = 0.1;
  drive.bandwidth_rad_s = 2000.0;
  drive.current_limit_a = 2.5;
  drive.supply_voltage_v = 30.0;
  return drive;
}

/// Runs the plant with a constant command for duration_s in steps of dt_s.
void hold(BallPlant& plant, double command_v, double duration_s, double dt_s = 1e-5) {
  const std::array<double, 1> command{command_v};
  const int steps = static_cast<int>(std::lround(duration_s / dt_s));
  for (int k = 0; k < steps; ++k) plant.advance(command, dt_s);
}

TEST(BallDrive, VoltageDriveIsTheDefaultAndLeavesTheModelUnchanged) {
  const BallPlant plant;
  EXPECT_EQ(plant.drive().kind, DriveKind::kVoltage);
  const LinearModel voltage = plant.linearize(kGap_m);
  const LinearModel command = plant.linearize_command(kGap_m);
  EXPECT_EQ(command.A, voltage.A);
  EXPECT_EQ(command.B, voltage.B);
  EXPECT_EQ(command.u_op, voltage.u_op);
  // e = command: the current derivative is (e − R·i)/L.
  const Eigen::Vector3d f = plant.derivative({kGap_m, 0.0, 0.5}, 12.0);
  EXPECT_DOUBLE_EQ(f[2], (12.0 - 10.0 * 0.5) / plant.parameters().inductance_h());
}

// On the support (0.5 A lifts 0.65 N of the 7.84 N weight) the ball stays put, so only the stage
// acts: the steady current is G·u whatever R is.
TEST(BallDrive, SteadyCurrentIsTransconductanceTimesCommand) {
  BallPlant plant(BallParameters{}, current_amplifier());
  plant.reset_to_rest();
  hold(plant, 5.0, 0.02);  // 40 time constants of the 2000 rad/s loop
  EXPECT_TRUE(plant.is_landed());
  EXPECT_NEAR(plant.state().coil_current_a, 0.1 * 5.0, 1e-9);
  hold(plant, -3.0, 0.02);  // negative commands drive negative current (still attracting)
  EXPECT_NEAR(plant.state().coil_current_a, -0.3, 1e-9);
}

// Unsaturated, e = L·ω_a·(i_ref − i) + R·i makes di/dt = ω_a·(i_ref − i): a first-order step with
// time constant 1/ω_a = 0.5 ms. A 0.5 → 0.6 A step needs at most 11.8 V, within the 30 V supply.
TEST(BallDrive, SmallCurrentStepHasTheAmplifierTimeConstant) {
  BallPlant plant(BallParameters{}, current_amplifier());
  plant.reset_to_rest();
  hold(plant, 5.0, 0.02);
  const double tau_s = 1.0 / 2000.0;
  for (int n = 1; n <= 4; ++n) {
    hold(plant, 6.0, tau_s);
    const double expected_a = 0.6 - 0.1 * std::exp(-static_cast<double>(n));
    EXPECT_NEAR(plant.state().coil_current_a, expected_a, 1e-8) << "after " << n << " tau";
  }
}

// 0 → 2.5 A asks for L·ω_a·2.5 = 146 V: the stage saturates at Vs = 30 V and the current rises as
// the coil's own RL response to 30 V, i = (Vs/R)·(1 − exp(−R·t/L)), until L·ω_a·(2.5 − i) + R·i
// falls to Vs at i = 2.397 A (t = 4.68 ms). An unsaturated stage would be at 2.45 A after 2 ms.
TEST(BallDrive, SupplySaturationSlewLimitsALargeStep) {
  const BallParameters p;
  BallPlant plant(p, current_amplifier());
  plant.reset_to_rest();
  const double l_h = p.inductance_h();
  const double r_ohm = p.coil_resistance_ohm;
  // Initial slope: di/dt = (Vs − R·0)/L.
  const Eigen::Vector3d f = plant.derivative({p.support_gap_m, 0.0, 0.0}, 25.0);
  EXPECT_NEAR(f[2], 30.0 / l_h, 1e-9 * 30.0 / l_h);
  for (const double t_s : {0.5e-3, 1e-3, 2e-3, 4e-3}) {
    BallPlant fresh(p, current_amplifier());
    fresh.reset_to_rest();
    hold(fresh, 25.0, t_s);
    const double expected_a = 30.0 / r_ohm * (1.0 - std::exp(-r_ohm * t_s / l_h));
    EXPECT_NEAR(fresh.state().coil_current_a, expected_a, 1e-7) << "t = " << t_s;
  }
  hold(plant, 25.0, 2e-3);
  EXPECT_LT(plant.state().coil_current_a, 1.6);  // far below the unsaturated 2.45 A
  hold(plant, 25.0, 0.05);
  EXPECT_NEAR(plant.state().coil_current_a, 2.5, 1e-9);  // it gets there in the end
}

// The reference is clamped to ±current_limit_a, so a 100 V command settles at the limit.
TEST(BallDrive, CurrentLimitClampsTheReference) {
  CoilDriveParameters drive = current_amplifier();
  drive.current_limit_a = 2.0;
  BallPlant plant(BallParameters{}, drive);
  plant.reset_to_rest();
  hold(plant, 100.0, 0.05);
  EXPECT_NEAR(plant.state().coil_current_a, 2.0, 1e-9);
  hold(plant, -100.0, 0.05);
  EXPECT_NEAR(plant.state().coil_current_a, -2.0, 1e-9);
}

TEST(BallDrive, CommandLinearisationMatchesFiniteDifferences) {
  const CoilDriveParameters drive = current_amplifier();
  const BallPlant plant(BallParameters{}, drive);
  const LinearModel model = plant.linearize_command(kGap_m);
  ASSERT_EQ(model.state_count(), 3);
  ASSERT_EQ(model.input_count(), 1);
  const Eigen::Vector3d x_op = model.x_op;
  const double u_op = model.u_op[0];
  EXPECT_NEAR(u_op, plant.equilibrium_current_a(kGap_m) / 0.1, 1e-12);
  EXPECT_NEAR(plant.derivative(x_op, u_op).norm(), 0.0, 1e-9);  // an equilibrium
  const Eigen::Vector3d step(1e-7, 1e-5, 1e-5);
  Eigen::Matrix3d a_fd;
  for (int j = 0; j < 3; ++j) {
    Eigen::Vector3d dx = Eigen::Vector3d::Zero();
    dx[j] = step[j];
    a_fd.col(j) =
        (plant.derivative(x_op + dx, u_op) - plant.derivative(x_op - dx, u_op)) / (2 * step[j]);
  }
  const Eigen::Vector3d b_fd =
      (plant.derivative(x_op, u_op + 1e-3) - plant.derivative(x_op, u_op - 1e-3)) / 2e-3;
  EXPECT_LT((a_fd - model.A).norm() / model.A.norm(), 1e-6) << "A\n" << model.A << "\nFD\n" << a_fd;
  EXPECT_LT((b_fd - model.B.col(0)).norm() / model.B.norm(), 1e-9);
  EXPECT_DOUBLE_EQ(model.A(2, 2), -2000.0);
  EXPECT_DOUBLE_EQ(model.B(2, 0), 2000.0 * 0.1);
  // Poles: ±sqrt(Kx/m) = ±110.1 rad/s of the ball and −ω_a of the stage.
  const Eigen::VectorXcd poles = model.A.eigenvalues();
  std::array<double, 3> re{poles[0].real(), poles[1].real(), poles[2].real()};
  std::sort(re.begin(), re.end());
  EXPECT_NEAR(re[0], -2000.0, 1e-6);
  EXPECT_NEAR(re[1], -110.1, 0.6);
  EXPECT_NEAR(re[2], 110.1, 0.6);
}

// The stage's command transfer is ω_a·G/(s + ω_a) to the current, so the (unstable) equilibria move
// as in the current-input model: Kx·x = Ki·i at DC, d(gap)/du = +G·Ki/Kx (more current, the ball
// balances further away).
TEST(BallDrive, CommandModelDcGainIsTransconductanceThroughCurrentModel) {
  const BallPlant plant(BallParameters{}, current_amplifier());
  const LinearModel model = plant.linearize_command(kGap_m);
  const Eigen::MatrixXd dc = -model.C * model.A.inverse() * model.B;
  const double kx = plant.parameters().position_stiffness_n_per_m(kGap_m);
  const double ki = plant.parameters().current_gain_n_per_a(kGap_m);
  EXPECT_NEAR(dc(0, 0), 0.1 * ki / kx, 1e-9 * 0.1 * ki / kx);
}

TEST(BallDrive, RejectsANonPositiveAmplifierParameter) {
  CoilDriveParameters drive = current_amplifier();
  drive.bandwidth_rad_s = 0.0;
  EXPECT_THROW(BallPlant(BallParameters{}, drive), std::invalid_argument);
  drive = current_amplifier();
  drive.transconductance_a_per_v = -0.1;
  EXPECT_THROW(BallPlant(BallParameters{}, drive), std::invalid_argument);
}

}  // namespace
}  // namespace maglev::core
