#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <numbers>

#include "core/ball/ball_plant.h"
#include "core/design/c2d.h"
#include "core/design/margins.h"

namespace maglev::core::design {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

// L(s) = k/(s(s+1)(s+2)) = k/(s³ + 3s² + 2s), controllable canonical form.
StateSpace third_order_loop(double k) {
  Eigen::MatrixXd a(3, 3);
  a << 0, 1, 0, 0, 0, 1, 0, -2, -3;
  Eigen::MatrixXd c(1, 3);
  c << k, 0, 0;
  return StateSpace(a, Eigen::Vector3d(0, 0, 1), c, Eigen::MatrixXd::Zero(1, 1));
}

StateSpace first_order_loop(double k) {
  return StateSpace(Eigen::MatrixXd::Constant(1, 1, -1.0), Eigen::MatrixXd::Ones(1, 1),
                    Eigen::MatrixXd::Constant(1, 1, k), Eigen::MatrixXd::Zero(1, 1));
}

TEST(StabilityMargins, ThirdOrderLoopGainMarginClosedForm) {
  // ∠L(jω) = −90° − atan ω − atan(ω/2) = −180° at ω = √2, where |L| = k/6: GM = 6/k.
  for (double k : {0.5, 2.0, 4.0}) {
    const StabilityMargins m = stability_margins(third_order_loop(k));
    ASSERT_TRUE(m.phase_crossover_rad_s.has_value());
    EXPECT_NEAR(*m.phase_crossover_rad_s, std::sqrt(2.0), 1e-10);
    EXPECT_NEAR(m.gain_margin_db, 20.0 * std::log10(6.0 / k), 1e-9);
  }
}

TEST(StabilityMargins, ThirdOrderLoopPhaseMarginAgainstSolvedCrossover) {
  // |L(jω)| = 1 ⇔ u(u + 1)(u + 4) = k² with u = ω², solved here by Newton's method.
  const double k = 2.0;
  double u = 1.0;
  for (int i = 0; i < 50; ++i) {
    const double f = u * (u + 1) * (u + 4) - k * k;
    const double df = 3 * u * u + 10 * u + 4;
    u -= f / df;
  }
  const double w = std::sqrt(u);
  const double pm = 180.0 - 90.0 - std::atan(w) * kDeg - std::atan(w / 2) * kDeg;
  const StabilityMargins m = stability_margins(third_order_loop(k));
  ASSERT_TRUE(m.gain_crossover_rad_s.has_value());
  EXPECT_NEAR(*m.gain_crossover_rad_s, w, 1e-10);
  EXPECT_NEAR(m.phase_margin_deg, pm, 1e-8);
  std::cout << "k = 2: GM " << m.gain_margin_db << " dB at " << *m.phase_crossover_rad_s
            << " rad/s, PM " << m.phase_margin_deg << " deg at " << w << " rad/s (reference " << pm
            << ")\n";
}

TEST(StabilityMargins, FirstOrderLagHasInfiniteGainMargin) {
  StabilityMargins m = stability_margins(first_order_loop(1.0));
  EXPECT_EQ(m.gain_margin_db, std::numeric_limits<double>::infinity());
  EXPECT_FALSE(m.phase_crossover_rad_s.has_value());
  // |L| = 1/√(1 + ω²) < 1 for every ω > 0: no gain crossover either.
  EXPECT_EQ(m.phase_margin_deg, std::numeric_limits<double>::infinity());
  EXPECT_FALSE(m.gain_crossover_rad_s.has_value());
  // L = 2/(s + 1): crossover at √3, PM = 180° − 60° = 120°.
  m = stability_margins(first_order_loop(2.0));
  ASSERT_TRUE(m.gain_crossover_rad_s.has_value());
  EXPECT_NEAR(*m.gain_crossover_rad_s, std::sqrt(3.0), 1e-10);
  EXPECT_NEAR(m.phase_margin_deg, 120.0, 1e-8);
  EXPECT_EQ(m.gain_margin_db, std::numeric_limits<double>::infinity());
}

TEST(StabilityMargins, PeakSensitivityAgainstDenseSweep) {
  const double k = 2.0;
  const StabilityMargins m = stability_margins(third_order_loop(k));
  // Brute force: |S(jω)| = |s(s+1)(s+2)/(s(s+1)(s+2) + k)| on 2e6 points of [0.01, 10].
  double peak = 0.0;
  double peak_w = 0.0;
  for (int i = 0; i <= 2000000; ++i) {
    const double w = 0.01 + (10.0 - 0.01) * i / 2000000.0;
    const std::complex<double> s(0.0, w);
    const std::complex<double> p = s * (s + 1.0) * (s + 2.0);
    const double value = std::abs(p / (p + k));
    if (value > peak) {
      peak = value;
      peak_w = w;
    }
  }
  EXPECT_NEAR(m.peak_sensitivity, peak, 1e-9 * peak);
  EXPECT_NEAR(m.peak_sensitivity_rad_s, peak_w, 1e-4);
  EXPECT_GE(m.peak_sensitivity, peak);  // the refined peak is never below a sampled value
  EXPECT_EQ(m.zone, iso14839_zone(peak));
  std::cout << "k = 2: |S|max " << m.peak_sensitivity << " at " << m.peak_sensitivity_rad_s
            << " rad/s, brute force " << peak << " at " << peak_w << ", zone " << to_string(m.zone)
            << "\n";
}

TEST(StabilityMargins, UnstableBallUnderPdHasAGainReductionMarginAtDc) {
  // Current-input ball, u = −(kp + kd·s)·x: L(s) = c·(kp + kd·s)/(s² − ω0²), c = Ki/m. L(0) =
  // −c·kp/ω0² is real and below −1, so reducing the gain by c·kp/ω0² drops the ball:
  // GM = −20·log10(c·kp/ω0²) at ω = 0. For ω > 0, Im L ≠ 0: no other phase crossover.
  const BallPlant plant;
  const LinearModel model = plant.linearize_current_input(1.6e-3);
  const double c = -model.B(1, 0);
  const double w0_sq = model.A(1, 0);
  const double kp = 2.0 * w0_sq / c;  // DC loop gain 2
  const double kd = 0.02 * kp;
  Eigen::MatrixXd cl(1, 2);
  cl << kp, kd;
  const StabilityMargins m =
      stability_margins(StateSpace(model.A, model.B, -cl, Eigen::MatrixXd::Zero(1, 1)));
  ASSERT_TRUE(m.phase_crossover_rad_s.has_value());
  EXPECT_EQ(*m.phase_crossover_rad_s, 0.0);
  EXPECT_NEAR(m.gain_margin_db, -20.0 * std::log10(2.0), 1e-9);
  // |L| = 1 ⇔ (u + ω0²)² = c²·(kp² + kd²·u), u = ω²; PM = atan(kd·ω/kp).
  const double p = 2 * w0_sq - c * c * kd * kd;
  const double q = w0_sq * w0_sq - c * c * kp * kp;
  const double u = (-p + std::sqrt(p * p - 4 * q)) / 2;
  ASSERT_TRUE(m.gain_crossover_rad_s.has_value());
  EXPECT_NEAR(*m.gain_crossover_rad_s, std::sqrt(u), 1e-9 * std::sqrt(u));
  EXPECT_NEAR(m.phase_margin_deg, std::atan(kd * std::sqrt(u) / kp) * kDeg, 1e-7);
  std::cout << "ball PD: GM " << m.gain_margin_db << " dB at 0, PM " << m.phase_margin_deg
            << " deg at " << *m.gain_crossover_rad_s << " rad/s, |S|max " << m.peak_sensitivity
            << " (zone " << to_string(m.zone) << ")\n";
}

TEST(StabilityMargins, FunctionInterfaceWithDelay) {
  // L = e^{−jω·0.1}/(jω): crossover at ω = 1, PM = 90° − 0.1 rad.
  const LoopResponse loop = [](double w) {
    return std::polar(1.0, -0.1 * w) / std::complex<double>(0.0, w);
  };
  const StabilityMargins m = stability_margins(loop, {1e-2, 1e3, 200});
  ASSERT_TRUE(m.gain_crossover_rad_s.has_value());
  EXPECT_NEAR(*m.gain_crossover_rad_s, 1.0, 1e-10);
  EXPECT_NEAR(m.phase_margin_deg, 90.0 - 0.1 * kDeg, 1e-8);
  // Phase −180° at ω·0.1 = π/2, |L| = 1/ω: GM = 20·log10(5π).
  ASSERT_TRUE(m.phase_crossover_rad_s.has_value());
  EXPECT_NEAR(*m.phase_crossover_rad_s, 5 * std::numbers::pi, 1e-8);
  EXPECT_NEAR(m.gain_margin_db, 20 * std::log10(5 * std::numbers::pi), 1e-9);
}

TEST(StabilityMargins, DiscreteLoopApproachesTheContinuousOne) {
  const DiscreteStateSpace d = c2d_tustin(third_order_loop(2.0), 1e-3);
  const StabilityMargins m = stability_margins(d);
  ASSERT_TRUE(m.phase_crossover_rad_s.has_value());
  EXPECT_NEAR(*m.phase_crossover_rad_s, std::sqrt(2.0), 1e-5);
  EXPECT_NEAR(m.gain_margin_db, 20 * std::log10(3.0), 1e-4);
}

TEST(SensitivityZone, BoundariesOfIso14839) {
  EXPECT_EQ(iso14839_zone(1.2), SensitivityZone::A);
  EXPECT_EQ(iso14839_zone(2.999), SensitivityZone::A);
  EXPECT_EQ(iso14839_zone(3.0), SensitivityZone::B);
  EXPECT_EQ(iso14839_zone(4.0), SensitivityZone::B);
  EXPECT_EQ(iso14839_zone(4.001), SensitivityZone::C);
  EXPECT_EQ(iso14839_zone(5.0), SensitivityZone::C);
  EXPECT_EQ(iso14839_zone(5.001), SensitivityZone::D);
  EXPECT_STREQ(to_string(SensitivityZone::D), "D");
  EXPECT_STREQ(to_string(SensitivityZone::C), "C");
}

TEST(StabilityMargins, RejectsNonSisoAndBadGrids) {
  const StateSpace mimo(Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Identity(2, 2),
                        Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Zero(2, 2));
  EXPECT_THROW(stability_margins(mimo), std::invalid_argument);
  const LoopResponse loop = [](double) { return std::complex<double>(1.0, 0.0); };
  EXPECT_THROW(stability_margins(loop, {0.0, 1.0, 100}), std::invalid_argument);
}

}  // namespace
}  // namespace maglev::core::design
