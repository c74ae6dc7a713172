#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/ball/ball_plant.h"
#include "core/design/c2d.h"

namespace maglev::core::design {
namespace {

StateSpace first_order(double a, double b) {
  return StateSpace(Eigen::MatrixXd::Constant(1, 1, -a), Eigen::MatrixXd::Constant(1, 1, b),
                    Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Zero(1, 1));
}

TEST(C2dZoh, DoubleIntegratorClosedForm) {
  Eigen::MatrixXd a(2, 2);
  a << 0, 1, 0, 0;
  const StateSpace sys(a, Eigen::Vector2d(0, 1), Eigen::RowVector2d(1, 0),
                       Eigen::MatrixXd::Zero(1, 1));
  const double ts = 0.1;
  const DiscreteStateSpace d = c2d_zoh(sys, ts);
  Eigen::Matrix2d ad;
  ad << 1, ts, 0, 1;
  EXPECT_LE((d.Ad - ad).norm(), 1e-16);
  EXPECT_LE((d.Bd - Eigen::Vector2d(ts * ts / 2, ts)).norm(), 1e-17);
  EXPECT_EQ(d.Cd, sys.C);
  EXPECT_EQ(d.Ts, ts);
}

TEST(C2dZoh, FirstOrderLagClosedForm) {
  for (double ts : {1e-4, 0.01, 1.0}) {
    const DiscreteStateSpace d = c2d_zoh(first_order(343.6, 2.0), ts);
    const double ad = std::exp(-343.6 * ts);
    EXPECT_NEAR(d.Ad(0, 0), ad, 1e-15);
    EXPECT_LE(std::abs(d.Bd(0, 0) - 2.0 * (1.0 - ad) / 343.6),
              2e-14 * 2.0 / 343.6);  // 7e-15 at Ts = 1
  }
}

// Fine RK4 integration of dx/dt = A·x + B·u over one sample, a reference independent of expm.
Eigen::VectorXd rk4(const StateSpace& sys, Eigen::VectorXd x, const Eigen::VectorXd& u, double ts,
                    int steps) {
  const double h = ts / steps;
  auto f = [&](const Eigen::VectorXd& s) -> Eigen::VectorXd { return sys.A * s + sys.B * u; };
  for (int k = 0; k < steps; ++k) {
    const Eigen::VectorXd k1 = f(x);
    const Eigen::VectorXd k2 = f(x + h / 2 * k1);
    const Eigen::VectorXd k3 = f(x + h / 2 * k2);
    const Eigen::VectorXd k4 = f(x + h * k3);
    x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return x;
}

TEST(C2dZoh, BallVoltageModelMatchesRk4) {
  const StateSpace sys(BallPlant{}.linearize(1.6e-3));
  for (double ts : {1e-4, 1e-3}) {
    const DiscreteStateSpace d = c2d_zoh(sys, ts);
    Eigen::MatrixXd ad(3, 3);
    for (int j = 0; j < 3; ++j) {
      ad.col(j) = rk4(sys, Eigen::VectorXd::Unit(3, j), Eigen::VectorXd::Zero(1), ts, 2000);
    }
    const Eigen::VectorXd bd =
        rk4(sys, Eigen::VectorXd::Zero(3), Eigen::VectorXd::Ones(1), ts, 2000);
    // Compare column by column: the columns differ in size by their units.
    for (int j = 0; j < 3; ++j) {
      EXPECT_LE((d.Ad.col(j) - ad.col(j)).norm(), 1e-12 * ad.col(j).norm()) << "Ts " << ts;
    }
    EXPECT_LE((d.Bd.col(0) - bd).norm(), 1e-12 * bd.norm()) << "Ts " << ts;
  }
}

TEST(C2dTustin, FirstOrderClosedForm) {
  // a/(s + a) → a·T·(z + 1)/((2 + aT)·z − (2 − aT)): pole (2 − aT)/(2 + aT).
  const double a = 50.0;
  const double ts = 0.004;
  const DiscreteStateSpace d = c2d_tustin(first_order(a, a), ts);
  EXPECT_NEAR(d.Ad(0, 0), (2 - a * ts) / (2 + a * ts), 1e-15);
  for (double w : {0.0, 10.0, 200.0, 700.0}) {
    const std::complex<double> z = std::polar(1.0, w * ts);
    const std::complex<double> expected = a * ts * (z + 1.0) / ((2 + a * ts) * z - (2 - a * ts));
    EXPECT_LE(std::abs(frequency_response(d, w)(0, 0) - expected), 1e-14);
  }
}

TEST(C2dTustin, PrewarpMatchesTheContinuousResponseAtOmega0) {
  Eigen::MatrixXd a(2, 2);
  a << 0, 1, -400, -4;  // lightly damped mode at 20 rad/s
  const StateSpace sys(a, Eigen::Vector2d(0, 400), Eigen::RowVector2d(1, 0),
                       Eigen::MatrixXd::Zero(1, 1));
  const double ts = 0.05;  // ω0·Ts = 1: warping is large without prewarp
  const double w0 = 20.0;
  const std::complex<double> continuous = frequency_response(sys, w0)(0, 0);
  const std::complex<double> warped = frequency_response(c2d_tustin(sys, ts, w0), w0)(0, 0);
  const std::complex<double> plain = frequency_response(c2d_tustin(sys, ts), w0)(0, 0);
  EXPECT_LE(std::abs(warped - continuous), 1e-12 * std::abs(continuous));
  EXPECT_GT(std::abs(plain - continuous), 0.1 * std::abs(continuous));
  EXPECT_THROW(c2d_tustin(sys, ts, std::numbers::pi / ts), std::invalid_argument);
  EXPECT_THROW(c2d_tustin(sys, -1.0), std::invalid_argument);
}

}  // namespace
}  // namespace maglev::core::design
