#include <gtest/gtest.h>

#include <cmath>

#include "core/design/expm.h"

namespace maglev::core::design {
namespace {

double relative_error(const Eigen::MatrixXd& actual, const Eigen::MatrixXd& expected) {
  return (actual - expected).norm() / expected.norm();
}

Eigen::MatrixXd rotation_generator(double theta) {
  Eigen::MatrixXd m(2, 2);
  m << 0, -theta, theta, 0;
  return m;
}

Eigen::MatrixXd rotation(double theta) {
  Eigen::MatrixXd m(2, 2);
  m << std::cos(theta), -std::sin(theta), std::sin(theta), std::cos(theta);
  return m;
}

TEST(Expm, RotationGeneratorAtEveryPadeDegreeAndWithScaling) {
  // ‖M‖₁ = θ spans all degrees (3, 5, 7, 9) and the scaled degree-13 branch up to 2^9 squarings.
  for (double theta : {1e-3, 0.2, 0.9, 2.0, 5.0, 30.0, 1000.0}) {
    const double error = relative_error(expm(rotation_generator(theta)), rotation(theta));
    // Each squaring can double the rounding error: allow eps·θ.
    EXPECT_LE(error, 1e-15 * std::max(4.0, 4.0 * theta)) << "theta " << theta;
  }
}

TEST(Expm, NilpotentIsAFiniteSeries) {
  Eigen::MatrixXd n = Eigen::MatrixXd::Zero(4, 4);
  n << 0, 2, -1, 3, 0, 0, 4, 1, 0, 0, 0, -5, 0, 0, 0, 0;
  const Eigen::MatrixXd n2 = n * n;
  const Eigen::MatrixXd expected = Eigen::MatrixXd::Identity(4, 4) + n + n2 / 2.0 + n2 * n / 6.0;
  EXPECT_LE(relative_error(expm(n), expected), 1e-15);
}

TEST(Expm, DiagonalisableMatchesEigenDecomposition) {
  Eigen::MatrixXd v(3, 3);
  v << 1, 2, 0, 0, 1, 1, 1, 0, 3;
  for (double scale : {0.01, 1.0, 8.0}) {
    const Eigen::Vector3d d(-1.0 * scale, 0.5 * scale, 2.0 * scale);
    const Eigen::MatrixXd m = v * d.asDiagonal() * v.inverse();
    const Eigen::MatrixXd expected = v * d.array().exp().matrix().asDiagonal() * v.inverse();
    EXPECT_LE(relative_error(expm(m), expected), 1e-13) << "scale " << scale;
  }
}

TEST(Expm, LargeNormStiffDiagonal) {
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(2, 2);
  m(0, 0) = -50.0;
  m(1, 1) = 30.0;
  const Eigen::MatrixXd e = expm(m);
  EXPECT_LE(std::abs(e(0, 0) - std::exp(-50.0)) / std::exp(-50.0), 1e-13);
  EXPECT_LE(std::abs(e(1, 1) - std::exp(30.0)) / std::exp(30.0), 1e-13);
  EXPECT_EQ(e(0, 1), 0.0);
}

TEST(Expm, RejectsNonSquare) {
  EXPECT_THROW(expm(Eigen::MatrixXd::Zero(2, 3)), std::invalid_argument);
}

}  // namespace
}  // namespace maglev::core::design
