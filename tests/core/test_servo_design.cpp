#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <vector>

#include "core/ball/ball_designs.h"
#include "core/ball/ball_plant.h"
#include "core/design/servo.h"
#include "core/servo_state_feedback.h"

namespace maglev::core {
namespace {

const std::vector<std::complex<double>> kPaperPoles{{-50, 30}, {-50, -30}, {-60, 0}};

double max_relative_pole_error(const Eigen::MatrixXd& closed_loop,
                               std::vector<std::complex<double>> requested) {
  const Eigen::VectorXcd eig = closed_loop.eigenvalues();
  double worst = 0.0;
  for (Eigen::Index j = 0; j < eig.size(); ++j) {
    auto best = std::min_element(requested.begin(), requested.end(), [&](auto a, auto b) {
      return std::abs(a - eig[j]) < std::abs(b - eig[j]);
    });
    worst = std::max(worst, std::abs(*best - eig[j]) / std::abs(*best));
    requested.erase(best);
  }
  return worst;
}

Eigen::MatrixXd closed_loop(const LinearModel& augmented, const ServoGains& gains) {
  Eigen::RowVectorXd k_w(gains.state_gain.size() + 1);
  k_w << gains.state_gain, gains.integral_gain;
  return augmented.A + augmented.B * k_w;
}

TEST(ServoDesign, PhysicalModelPolesAreTheRequestedOnes) {
  const BallPlant plant;
  const LinearModel model = plant.linearize_current_input(1.6e-3);
  const ServoGains gains = design_servo_state_feedback(model, kPaperPoles);
  const LinearModel augmented = design::servo_augmented_model(model);
  const double error = max_relative_pole_error(closed_loop(augmented, gains), kPaperPoles);
  EXPECT_LE(error, 1e-6);
  // Closed form: det(sI − A_w − B_w·K_w) = s³ − b·k2·s² − (a + b·k1)·s + b·ki with a = Kx/m,
  // b = −Ki/m, to equal s³ + 160 s² + 9400 s + 204000.
  const double a = model.A(1, 0);
  const double b = model.B(1, 0);
  EXPECT_NEAR(gains.state_gain[0], -(9400.0 + a) / b, 1e-6 * 1024.0);
  EXPECT_NEAR(gains.state_gain[1], -160.0 / b, 1e-9 * 8.0);
  EXPECT_NEAR(gains.integral_gain, 204000.0 / b, 1e-6 * 9709.0);
  std::printf(
      "servo gains (SI, u = +K x): K = [%.2f A/m, %.4f A s/m], Ki = %.1f A/(m s); "
      "max pole error %.2e\n",
      gains.state_gain[0], gains.state_gain[1], gains.integral_gain, error);

  const ServoStateFeedbackConfig config = design_ball_servo(BallParameters{});
  EXPECT_DOUBLE_EQ(config.gap_gain_a_per_m, gains.state_gain[0]);
  EXPECT_NEAR(config.current_loop_gain_v_per_a, 1500.0 * 0.02915 - 10.0, 0.05);
}

// The paper prints Ki = 4.900, K = [−226.2, −3.844]. They come from a design model in mixed units:
// output in millimetres (C = [1000, 0]) while the states stay in metres, the stiffness in N/mm
// (A21 = Kx/m/1000), the input the amplifier voltage (KA = 2 A/V) and MATLAB's place()
// convention u = −K·x. The operating current was taken as X·sqrt(mg/k) (without x0), while Kx
// and Ki use X1 = X + x0; with that the printed gains are reproduced to ~0.2 %, and with the
// consistent I = X1·sqrt(mg/k) still within ~1 %.
LinearModel paper_mixed_unit_model(bool paper_current) {
  const BallParameters p;
  const double k = p.force_constant_n_m2_per_a2();
  const double x1 = p.operating_gap_m + p.gap_offset_m();
  const double current =
      (paper_current ? p.operating_gap_m : x1) * std::sqrt(p.mass_kg * p.gravity_m_s2 / k);
  const double kx = 2 * k * current * current / (x1 * x1 * x1);
  const double ki = 2 * k * current / (x1 * x1);
  const double amplifier_a_per_v = 2.0;
  LinearModel model;
  model.A.resize(2, 2);
  model.A << 0, 1, kx / p.mass_kg / 1000.0, 0;
  model.B.resize(2, 1);
  model.B << 0, -amplifier_a_per_v * ki / p.mass_kg;
  model.C.resize(1, 2);
  model.C << 1000.0, 0;
  model.D = Eigen::MatrixXd::Zero(1, 1);
  return model;
}

TEST(ServoDesign, PrintedGainsComeFromAMixedUnitModel) {
  for (const bool paper_current : {true, false}) {
    const ServoGains gains =
        design_servo_state_feedback(paper_mixed_unit_model(paper_current), kPaperPoles);
    // MATLAB convention u = −K·x: the printed numbers are minus ours.
    const double k1 = -gains.state_gain[0], k2 = -gains.state_gain[1], ki = -gains.integral_gain;
    const double tolerance = paper_current ? 0.005 : 0.015;
    std::printf(
        "mixed-unit model (%s I): K = [%.1f, %.3f], Ki = %.3f (printed -226.2, -3.844, "
        "4.900)\n",
        paper_current ? "paper's" : "consistent", k1, k2, ki);
    EXPECT_NEAR(k1, -226.2, 226.2 * tolerance);
    EXPECT_NEAR(k2, -3.844, 3.844 * tolerance);
    EXPECT_NEAR(ki, 4.900, 4.900 * tolerance);
  }
}

TEST(ServoDesign, PrintedGainsAreUnstableOnThePhysicalModel) {
  const BallPlant plant;
  const LinearModel augmented =
      design::servo_augmented_model(plant.linearize_current_input(1.6e-3));
  Eigen::RowVector3d printed(-226.2, -3.844, 4.900);
  // Whatever the sign convention (u = ±K·x) and whether the input is amperes or amplifier volts
  // (KA = 2 A/V), the closed loop has a right-half-plane pole.
  for (const double sign : {1.0, -1.0}) {
    for (const double amplifier : {1.0, 2.0}) {
      const Eigen::MatrixXd a_cl = augmented.A + augmented.B * (sign * amplifier * printed);
      const Eigen::VectorXcd eig = a_cl.eigenvalues();
      double max_real = -1e300;
      for (Eigen::Index j = 0; j < eig.size(); ++j) max_real = std::max(max_real, eig[j].real());
      EXPECT_GT(max_real, 1.0) << "sign " << sign << " amplifier " << amplifier;
    }
  }
}

}  // namespace
}  // namespace maglev::core
