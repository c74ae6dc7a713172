// The multi-channel sampled loop of core/design/sampled_loop.h against the single-channel analysis
// of design_observer_servo (an independent code path: its margins use the continuous plant times
// the hold's response, these the exact ZOH plant), and on two uncoupled balls, where breaking one
// loop must not see the other.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <stdexcept>
#include <vector>

#include "core/ball/ball_plant.h"
#include "core/design/c2d.h"
#include "core/design/observer_servo.h"
#include "core/design/sampled_loop.h"
#include "core/design/servo.h"

namespace {

using namespace maglev::core;
using namespace maglev::core::design;
using Complex = std::complex<double>;
using Eigen::MatrixXd;

constexpr double kTs = 1e-4;

ObserverServoDesign ball_design(const LinearModel& m) {
  return design_observer_servo(m, place_servo(m, {{-50, 30}, {-50, -30}, -60.0, -343.0}),
                               {-400.0, -450.0, -500.0}, kTs, Discretisation::tustin);
}

TEST(SampledLoop, OneChannelIsTheObserverServosOwnAnalysis) {
  const LinearModel m = BallPlant{}.linearize(1.6e-3);
  const ObserverServoDesign d = ball_design(m);
  const DiscreteStateSpace plant = c2d_zoh(StateSpace(m), kTs);
  const SampledLoopPoles poles = sampled_loop_poles(plant, d.law);
  ASSERT_EQ(poles.s.size(), d.sampled_loop_poles.size());
  for (Eigen::Index i = 0; i < poles.s.size(); ++i) {
    EXPECT_LE((d.sampled_loop_poles.array() - poles.s[i]).abs().minCoeff(),
              1e-9 * std::abs(poles.s[i]));
  }
  EXPECT_NEAR(poles.spectral_radius, d.sampled_loop_spectral_radius, 1e-12);
  const StabilityMargins a = loop_at_a_time_margins(plant, d.law, 0);
  std::printf("  ball: |S|max %.6g (servo analysis %.6g), PM %.6g deg (%.6g)\n", a.peak_sensitivity,
              d.margins.peak_sensitivity, a.phase_margin_deg, d.margins.phase_margin_deg);
  EXPECT_NEAR(a.peak_sensitivity, d.margins.peak_sensitivity, 1e-4 * d.margins.peak_sensitivity);
  EXPECT_NEAR(a.phase_margin_deg, d.margins.phase_margin_deg, 1e-3);
  EXPECT_NEAR(a.gain_margin_db, d.margins.gain_margin_db, 1e-3);
}

TEST(SampledLoop, BreakingOneOfTwoUncoupledLoopsSeesOnlyItsOwn) {
  // Two balls side by side (one gap twice as far as the other), each with its own law.
  const LinearModel m1 = BallPlant{}.linearize(1.6e-3), m2 = BallPlant{}.linearize(3.2e-3);
  const ObserverServoDesign d1 = ball_design(m1), d2 = ball_design(m2);
  auto block = [](const MatrixXd& a, const MatrixXd& b) {
    MatrixXd out = MatrixXd::Zero(a.rows() + b.rows(), a.cols() + b.cols());
    out.topLeftCorner(a.rows(), a.cols()) = a;
    out.bottomRightCorner(b.rows(), b.cols()) = b;
    return out;
  };
  const DiscreteStateSpace plant(
      block(c2d_zoh(StateSpace(m1), kTs).Ad, c2d_zoh(StateSpace(m2), kTs).Ad),
      block(c2d_zoh(StateSpace(m1), kTs).Bd, c2d_zoh(StateSpace(m2), kTs).Bd), block(m1.C, m2.C),
      MatrixXd::Zero(2, 2), kTs);
  const DiscreteStateSpace law(block(d1.law.Ad, d2.law.Ad), block(d1.law.Bd, d2.law.Bd),
                               block(d1.law.Cd, d2.law.Cd), block(d1.law.Dd, d2.law.Dd), kTs);
  const SampledLoopPoles poles = sampled_loop_poles(plant, law);
  EXPECT_EQ(poles.s.size(), d1.sampled_loop_poles.size() + d2.sampled_loop_poles.size());
  EXPECT_NEAR(poles.spectral_radius,
              std::max(d1.sampled_loop_spectral_radius, d2.sampled_loop_spectral_radius), 1e-9);
  const StabilityMargins a1 = loop_at_a_time_margins(plant, law, 0);
  const StabilityMargins a2 = loop_at_a_time_margins(plant, law, 1);
  EXPECT_NEAR(a1.peak_sensitivity, d1.margins.peak_sensitivity, 1e-4 * d1.margins.peak_sensitivity);
  EXPECT_NEAR(a2.peak_sensitivity, d2.margins.peak_sensitivity, 1e-4 * d2.margins.peak_sensitivity);
  EXPECT_GT(std::abs(a1.peak_sensitivity - a2.peak_sensitivity), 0.01);  // the two differ
  EXPECT_THROW(loop_at_a_time_margins(plant, law, 2), std::invalid_argument);
  const DiscreteStateSpace one_input(law.Ad, law.Bd.leftCols(1), law.Cd, law.Dd.leftCols(1), kTs);
  EXPECT_THROW(sampled_loop_poles(plant, one_input), std::invalid_argument);
}

}  // namespace
