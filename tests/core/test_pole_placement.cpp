#include <gtest/gtest.h>

#include <algorithm>
#include <complex>
#include <vector>

#include "core/pole_placement.h"

namespace maglev::core {
namespace {

// Greedy nearest matching: every requested pole must have its own eigenvalue within rel_tol.
void expect_eigenvalues(const Eigen::MatrixXd& closed_loop,
                        std::vector<std::complex<double>> requested, double rel_tol) {
  const Eigen::VectorXcd eig = closed_loop.eigenvalues();
  ASSERT_EQ(static_cast<std::size_t>(eig.size()), requested.size());
  for (Eigen::Index j = 0; j < eig.size(); ++j) {
    auto best = std::min_element(requested.begin(), requested.end(), [&](auto a, auto b) {
      return std::abs(a - eig[j]) < std::abs(b - eig[j]);
    });
    EXPECT_LE(std::abs(*best - eig[j]), rel_tol * std::abs(*best))
        << "eigenvalue " << eig[j] << " vs requested " << *best;
    requested.erase(best);
  }
}

TEST(PlaceSiso, DoubleIntegratorClosedForm) {
  Eigen::MatrixXd a(2, 2);
  a << 0, 1, 0, 0;
  Eigen::MatrixXd b(2, 1);
  b << 0, 1;
  // s² + k2·s + k1 = (s + 2)(s + 3)
  const Eigen::RowVectorXd k = place_siso(a, b, {{-2, 0}, {-3, 0}});
  EXPECT_NEAR(k[0], 6.0, 1e-12);
  EXPECT_NEAR(k[1], 5.0, 1e-12);
}

TEST(PlaceSiso, ComplexPairsOnAFourthOrderSystem) {
  Eigen::MatrixXd a(4, 4);
  a << 0, 1, 0, 0, 2, 0, -1, 0, 0, 0, 0, 1, -3, 0.5, 1, -0.2;
  Eigen::MatrixXd b(4, 1);
  b << 0, 1, 0, 0.3;
  const std::vector<std::complex<double>> poles{{-1, 2}, {-1, -2}, {-3, 0}, {-4, 0.5}};
  // {-4, 0.5} without its conjugate must be refused.
  EXPECT_THROW(place_siso(a, b, poles), std::invalid_argument);
  const std::vector<std::complex<double>> good{{-1, 2}, {-1, -2}, {-3, 0}, {-4, 0}};
  const Eigen::RowVectorXd k = place_siso(a, b, good);
  expect_eigenvalues(a - b * k, good, 1e-9);
}

TEST(PlaceSiso, RejectsUncontrollablePair) {
  Eigen::MatrixXd a(2, 2);
  a << -1, 0, 0, -2;
  Eigen::MatrixXd b(2, 1);
  b << 1, 0;
  try {
    place_siso(a, b, {{-5, 0}, {-6, 0}});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("not controllable"), std::string::npos) << e.what();
  }
}

TEST(PlaceSiso, RejectsWrongShapes) {
  const Eigen::MatrixXd a = Eigen::MatrixXd::Identity(2, 2);
  EXPECT_THROW(place_siso(a, Eigen::MatrixXd::Ones(3, 1), {{-1, 0}, {-2, 0}}),
               std::invalid_argument);
  EXPECT_THROW(place_siso(a, Eigen::MatrixXd::Ones(2, 1), {{-1, 0}}), std::invalid_argument);
}

}  // namespace
}  // namespace maglev::core
