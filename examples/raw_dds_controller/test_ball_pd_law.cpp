// The raw controller's law on its own: the rig's numbers give the project's published PD
// figures, and a takeover continues the voltage another controller applied.
#include <gtest/gtest.h>

#include <cmath>

#include "ball_pd_law.h"

namespace raw_dds {
namespace {

constexpr double kGap = 1.6e-3;

// config/controllers/ball_pd.yaml's "current_loop_gain_v_per_a: 33.7" for 1500 rad/s, and
// core/ball/pd_controller.h's 576.8 A/m and 1/60000 m for the ball of paper 000's Table 1.
TEST(BallPdLaw, TheRigsNumbersGiveThePublishedCurrentLoopAndFeedforward) {
  const BallPdLaw law{BallPdParameters{}};
  EXPECT_NEAR(law.current_loop_gain_v_per_a(), 33.7, 0.05);
  EXPECT_NEAR(law.equilibrium_current_per_gap_a_per_m(), 576.8, 0.05);
  EXPECT_NEAR(law.gap_offset_m(), 1.0 / 60000.0, 1e-12);
}

TEST(BallPdLaw, AtTheOperatingPointItAsksForTheCoilsResistiveVoltage) {
  BallPdLaw law{BallPdParameters{}};
  const double i_eq = (kGap + law.gap_offset_m()) * law.equilibrium_current_per_gap_a_per_m();
  double v = 0.0;
  for (int k = 0; k < 10; ++k) v = law.step(kGap, kGap, i_eq);
  EXPECT_NEAR(v, 10.0 * i_eq, 1e-9);  // R·I: the current loop has nothing to correct
}

TEST(BallPdLaw, ATakeoverContinuesTheAppliedVoltageThenFadesToItsOwn) {
  BallPdLaw law{BallPdParameters{}};
  const double i_eq = (kGap + law.gap_offset_m()) * law.equilibrium_current_per_gap_a_per_m();
  const double own_v = 10.0 * i_eq, other_v = own_v - 0.5;  // another law's steady answer
  // Standby: the other controller's voltage is applied every tick.
  double v = 0.0;
  for (int k = 0; k < 100; ++k) {
    law.track(other_v, true, false);
    v = law.step(kGap, kGap, i_eq);
  }
  EXPECT_NEAR(v, other_v, 1e-9) << "standby, its answer must continue the applied voltage";
  // Active: its own answers are applied, and the 0.5 V offset fades (50 ms), by at most
  // 0.5 V·Ts/τ a tick: no step of its own.
  const double max_change_v = 0.5 * (1e-4 / 0.05) * 1.01;
  for (int k = 0; k < 5000; ++k) {
    law.track(v, true, true);
    const double next = law.step(kGap, kGap, i_eq);
    ASSERT_LT(std::abs(next - v), max_change_v) << "a step at tick " << k;
    v = next;
  }
  EXPECT_NEAR(v, own_v, 1e-3);
}

TEST(BallPdLaw, WithNoControllerDrivingThereIsNothingToTakeOverFrom) {
  BallPdLaw law{BallPdParameters{}};
  const double i_eq = (kGap + law.gap_offset_m()) * law.equilibrium_current_per_gap_a_per_m();
  double v = 0.0;
  for (int k = 0; k < 10; ++k) {
    law.track(0.0, false, false);  // ARMED: 0 V, no controller's answer
    v = law.step(kGap, kGap, i_eq);
  }
  EXPECT_NEAR(v, 10.0 * i_eq, 1e-9);
}

}  // namespace
}  // namespace raw_dds
