#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "core/ball/ball_plant.h"

namespace maglev::core {
namespace {

constexpr double kGap_m = 1.6e-3;

void expect_within(double actual, double expected, double relative) {
  EXPECT_NEAR(actual, expected, std::abs(expected) * relative) << "expected " << expected;
}

// Reference values: paper 000 Table 1 with the errata of /work/shared/seeds/README.md.
TEST(BallPlant, DerivedConstantsMatchPaperTable1) {
  const BallParameters p;
  expect_within(p.force_constant_n_m2_per_a2(), 2.356e-5, 5e-3);
  expect_within(p.gap_offset_m(), 16.67e-6, 5e-3);
  expect_within(p.inductance_h(), 0.02915, 5e-3);
  expect_within(p.inductance_h(), 0.0291, 5e-3);  // the printed Table 1 value
  expect_within(p.equilibrium_current_a(kGap_m), 0.9326, 5e-3);
  expect_within(p.equilibrium_voltage_v(kGap_m), 9.326, 5e-3);
  expect_within(p.position_stiffness_n_per_m(kGap_m), 9699.0, 5e-3);
  expect_within(p.current_gain_n_per_a(kGap_m), 16.81, 5e-3);
  expect_within(p.open_loop_unstable_pole_rad_s(kGap_m), 110.1, 5e-3);
  const BallPlant plant(p);
  expect_within(plant.equilibrium_current_a(kGap_m), 0.9326, 5e-3);
  expect_within(plant.open_loop_unstable_pole_rad_s(kGap_m), 110.1, 5e-3);
  expect_within(-p.coil_resistance_ohm / p.inductance_h(), -343.6, 5e-3);
}

TEST(BallPlant, InductanceOverrideIsUsed) {
  BallParameters p;
  p.inductance_override_h = 0.0291;
  const LinearModel model = BallPlant(p).linearize(kGap_m);
  EXPECT_DOUBLE_EQ(model.B(2, 0), 1.0 / 0.0291);
}

TEST(BallPlant, EquilibriumIsAFixedPointOfTheNonlinearModel) {
  BallPlant plant;
  plant.reset_to_equilibrium(kGap_m);
  const Eigen::Vector3d f = plant.derivative({kGap_m, 0.0, plant.equilibrium_current_a(kGap_m)},
                                             plant.equilibrium_voltage_v(kGap_m));
  EXPECT_NEAR(f.norm(), 0.0, 1e-9);
}

// Central differences of the nonlinear derivative function must reproduce A and B of eq. (11),
// with the sign of A(2,1) as in eq. (11) (the printed matrix has it wrong).
TEST(BallPlant, LinearisationMatchesFiniteDifferences) {
  const BallPlant plant;
  const LinearModel model = plant.linearize(kGap_m);
  ASSERT_EQ(model.A.rows(), 3);
  const Eigen::Vector3d x_op = model.x_op;
  const double u_op = model.u_op[0];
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
  EXPECT_GT(model.A(1, 0), 0.0);  // Kx/m destabilises
  EXPECT_NEAR(model.A(1, 0), 9699.0 / 0.8, 9699.0 / 0.8 * 5e-3);
  EXPECT_NEAR(model.A(1, 2), -16.81 / 0.8, 16.81 / 0.8 * 5e-3);

  const LinearModel current_input = plant.linearize_current_input(kGap_m);
  EXPECT_DOUBLE_EQ(current_input.A(1, 0), model.A(1, 0));
  EXPECT_DOUBLE_EQ(current_input.B(1, 0), model.A(1, 2));
  EXPECT_DOUBLE_EQ(current_input.u_op[0], model.x_op[2]);
}

TEST(BallPlant, RestingOnTheSupportWithZeroVoltageStaysPut) {
  BallPlant plant;
  plant.reset_to_rest();
  const std::array<double, 1> zero{0.0};
  for (int k = 0; k < 10000; ++k) plant.advance(zero, 1e-4);
  EXPECT_TRUE(plant.is_landed());
  EXPECT_DOUBLE_EQ(plant.state().gap_m, plant.parameters().support_gap_m);
  EXPECT_DOUBLE_EQ(plant.state().velocity_m_s, 0.0);
  EXPECT_DOUBLE_EQ(plant.state().coil_current_a, 0.0);
  EXPECT_NEAR(plant.time_s(), 1.0, 1e-9);
}

TEST(BallPlant, CannotPassTheMagnetFaceWithHugeVoltage) {
  BallPlant plant;
  plant.reset_to_rest();
  const std::array<double, 1> huge{1000.0};
  bool reached_face = false;
  for (int k = 0; k < 2000; ++k) {
    plant.advance(huge, 1e-4);
    ASSERT_GE(plant.state().gap_m, plant.parameters().magnet_face_gap_m);
    ASSERT_TRUE(std::isfinite(plant.state().velocity_m_s));
    reached_face = reached_face || plant.is_at_magnet_face();
  }
  EXPECT_TRUE(reached_face);
  EXPECT_TRUE(plant.is_at_magnet_face());
  EXPECT_DOUBLE_EQ(plant.state().velocity_m_s, 0.0);
  // De-energised, the current decays (L/R = 2.9 ms) and the ball falls back to the support.
  const std::array<double, 1> zero{0.0};
  for (int k = 0; k < 10000 && !plant.is_landed(); ++k) plant.advance(zero, 1e-4);
  EXPECT_TRUE(plant.is_landed());
}

TEST(BallPlant, FreeFallMatchesGravity) {
  BallParameters p;
  p.support_gap_m = 0.5;  // room to fall
  BallPlant plant(p);
  plant.set_state({1.6e-3, 0.0, 0.0});
  const std::array<double, 1> zero{0.0};
  for (int k = 0; k < 1000; ++k) plant.advance(zero, 1e-4);  // 0.1 s
  EXPECT_NEAR(plant.state().gap_m, 1.6e-3 + 0.5 * 9.8 * 0.01, 1e-9);
  EXPECT_NEAR(plant.state().velocity_m_s, 0.98, 1e-9);
}

TEST(BallPlant, RejectsBadParameters) {
  BallParameters p;
  p.mass_kg = -1.0;
  EXPECT_THROW(BallPlant{p}, std::invalid_argument);
  p = BallParameters{};
  p.support_gap_m = 1e-3;  // above the operating gap
  EXPECT_THROW(BallPlant{p}, std::invalid_argument);
}

}  // namespace
}  // namespace maglev::core
