#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>

#include "core/ball/ball_designs.h"
#include "core/ball/ball_plant.h"
#include "core/ball/pd_controller.h"

namespace maglev::core {
namespace {

TEST(PdDesign, ClosedLoopPolesOnTheCurrentInputModel) {
  const BallParameters nominal;
  const PdControllerConfig config = design_ball_pd(nominal);
  const LinearModel model = BallPlant(nominal).linearize_current_input(1.6e-3);
  Eigen::RowVector2d k(config.gains.proportional_a_per_m, config.gains.derivative_a_s_per_m);
  const Eigen::Vector2cd eig = (model.A + model.B * k).eigenvalues();
  std::printf("PD gains Kp = %.2f A/m, Kd = %.4f A s/m; poles %.3f%+.3fj, %.3f%+.3fj\n", k[0], k[1],
              eig[0].real(), eig[0].imag(), eig[1].real(), eig[1].imag());
  for (int j = 0; j < 2; ++j) {
    EXPECT_NEAR(eig[j].real(), -50.0, 50.0 * 1e-9);
    EXPECT_NEAR(std::abs(eig[j].imag()), 30.0, 30.0 * 1e-9);
  }
  // More current when the ball falls away (gap grows): both gains positive.
  EXPECT_GT(k[0], 0.0);
  EXPECT_GT(k[1], 0.0);
  // m s² + Ki·Kd·s + Ki·Kp − Kx = 0.8 (s² + 100 s + 3400).
  EXPECT_NEAR(k[0], (0.8 * 3400 + 9699) / 16.81, 1.0);
  EXPECT_NEAR(k[1], 0.8 * 100 / 16.81, 0.01);
  // Static error: the feedforward is I_eq(r) of the nominal model.
  EXPECT_NEAR((2.1e-3 + config.gap_offset_m) * config.equilibrium_current_per_gap_a_per_m,
              nominal.equilibrium_current_a(2.1e-3), 1e-12);
}

// Documents why the defaults are not the paper's Kp = 1500, Kd = 50 (KA = 2 A/V, KF = 5 N/A):
// on the physical model (Ki = 16.81 N/A) they are badly placed either way.
TEST(PdDesign, PaperGainsOnThePhysicalModel) {
  const BallPlant plant;
  const LinearModel model = plant.linearize_current_input(1.6e-3);
  for (const double per_unit : {1.0, 1000.0}) {  // gains read per metre, then per millimetre
    Eigen::RowVector2d k(2.0 * 1500.0 * per_unit, 2.0 * 50.0 * per_unit);
    const Eigen::Vector2cd eig = (model.A + model.B * k).eigenvalues();
    std::printf("paper PD gains per %s: poles %.4g, %.4g rad/s\n", per_unit == 1.0 ? "m" : "mm",
                eig[0].real(), eig[1].real());
    EXPECT_LT(eig[0].real(), 0.0);
    EXPECT_LT(eig[1].real(), 0.0);
    // One pole is far faster than the 1500 rad/s current loop the design relies on.
    EXPECT_GT(std::max(std::abs(eig[0].real()), std::abs(eig[1].real())), 1500.0);
  }
}

}  // namespace
}  // namespace maglev::core
