#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "core/ball/ball_plant.h"
#include "core/design/lti.h"

namespace maglev::core::design {
namespace {

TEST(StateSpace, RejectsMismatchedShapesNamingTheMatrix) {
  const Eigen::MatrixXd a = Eigen::MatrixXd::Zero(2, 2);
  try {
    StateSpace(a, Eigen::MatrixXd::Zero(3, 1), Eigen::MatrixXd::Zero(1, 2),
               Eigen::MatrixXd::Zero(1, 1));
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("B must have 2 rows"), std::string::npos) << e.what();
  }
  EXPECT_THROW(StateSpace(Eigen::MatrixXd::Zero(2, 3), Eigen::MatrixXd::Zero(2, 1),
                          Eigen::MatrixXd::Zero(1, 2), Eigen::MatrixXd::Zero(1, 1)),
               std::invalid_argument);
  EXPECT_THROW(StateSpace(a, Eigen::MatrixXd::Zero(2, 1), Eigen::MatrixXd::Zero(1, 2),
                          Eigen::MatrixXd::Zero(2, 1)),
               std::invalid_argument);
  Eigen::MatrixXd nan_a = a;
  nan_a(0, 1) = std::nan("");
  EXPECT_THROW(StateSpace(nan_a, Eigen::MatrixXd::Zero(2, 1), Eigen::MatrixXd::Zero(1, 2),
                          Eigen::MatrixXd::Zero(1, 1)),
               std::invalid_argument);
  EXPECT_THROW(DiscreteStateSpace(a, Eigen::MatrixXd::Zero(2, 1), Eigen::MatrixXd::Zero(1, 2),
                                  Eigen::MatrixXd::Zero(1, 1), 0.0),
               std::invalid_argument);
}

TEST(FrequencyResponse, FirstOrderLagClosedForm) {
  // G(s) = 3/(s + 2): G(jω) = 3/(2 + jω).
  const StateSpace sys(Eigen::MatrixXd::Constant(1, 1, -2.0), Eigen::MatrixXd::Constant(1, 1, 3.0),
                       Eigen::MatrixXd::Constant(1, 1, 1.0), Eigen::MatrixXd::Zero(1, 1));
  for (double w : {0.0, 0.1, 2.0, 50.0}) {
    const std::complex<double> expected = 3.0 / std::complex<double>(2.0, w);
    EXPECT_NEAR(std::abs(frequency_response(sys, w)(0, 0) - expected), 0.0, 1e-15);
  }
}

TEST(FrequencyResponse, BallVoltageModelMatchesItsTransferFunction) {
  // x/e = −(Ki/(m·L)) / ((s² − Kx/m)(s + R/L)) for the 3-state model of core::BallPlant.
  const BallPlant plant;
  const StateSpace sys(plant.linearize(1.6e-3));
  const BallParameters& p = plant.parameters();
  const double kx = p.position_stiffness_n_per_m(1.6e-3);
  const double ki = p.current_gain_n_per_a(1.6e-3);
  const double m = p.mass_kg;
  const double l = p.inductance_h();
  const double r = p.coil_resistance_ohm;
  for (double w : {1.0, 110.0, 1000.0}) {
    const std::complex<double> s(0.0, w);
    const std::complex<double> expected = -(ki / (m * l)) / ((s * s - kx / m) * (s + r / l));
    EXPECT_LE(std::abs(frequency_response(sys, w)(0, 0) - expected), 1e-12 * std::abs(expected));
  }
}

TEST(FrequencyResponse, ThrowsAtAPole) {
  const StateSpace integrator(Eigen::MatrixXd::Zero(1, 1), Eigen::MatrixXd::Ones(1, 1),
                              Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Zero(1, 1));
  EXPECT_THROW(frequency_response(integrator, 0.0), std::domain_error);
  EXPECT_NEAR(std::abs(frequency_response(integrator, 4.0)(0, 0)), 0.25, 1e-15);
}

TEST(FrequencyResponse, DiscreteEvaluatesOnTheUnitCircle) {
  // x[k+1] = 0.5·x[k] + u[k], y = x: G(z) = 1/(z − 0.5) at z = e^{jωTs}.
  const DiscreteStateSpace sys(Eigen::MatrixXd::Constant(1, 1, 0.5), Eigen::MatrixXd::Ones(1, 1),
                               Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Zero(1, 1), 0.01);
  for (double w : {0.0, 10.0, 300.0}) {
    const std::complex<double> expected = 1.0 / (std::polar(1.0, w * 0.01) - 0.5);
    EXPECT_NEAR(std::abs(frequency_response(sys, w)(0, 0) - expected), 0.0, 1e-15);
  }
}

}  // namespace
}  // namespace maglev::core::design
