// place(): closed-loop eigenvalues against the requested ones, SISO against Ackermann's formula
// (an independent reference below: core's own Ackermann place_siso was retired in favour of
// place, and this keeps the check that the two agree), an ill-conditioned case, and the
// documented failures.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <iostream>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/design/place.h"
#include "tests/design/design_test_util.h"

namespace maglev::core::design {
namespace {

using Complex = std::complex<double>;
using test_util::expect_throws_with;

// Monic coefficients [1, c1, …, cn] of Π(s − p_i), real for a conjugation-closed set.
Eigen::VectorXd characteristic_polynomial(const std::vector<Complex>& poles) {
  const auto n = static_cast<Eigen::Index>(poles.size());
  Eigen::VectorXcd coefficients = Eigen::VectorXcd::Zero(n + 1);
  coefficients[0] = 1.0;
  for (Eigen::Index j = 0; j < n; ++j) {
    // Multiply by (s − p), highest power first.
    for (Eigen::Index m = j + 1; m >= 1; --m) {
      coefficients[m] -= poles[static_cast<std::size_t>(j)] * coefficients[m - 1];
    }
  }
  return coefficients.real();
}

// The reference: Ackermann's formula K = e_nᵀ·W⁻¹·φ(A), W = [B, A·B, …, A^(n−1)·B], φ the
// desired characteristic polynomial, so that eig(A − B·K) = poles for a single input. It shares
// nothing with place() (no eigenvectors, no SVD split of B), so agreement checks both.
Eigen::RowVectorXd ackermann(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                             const std::vector<Complex>& poles) {
  const Eigen::Index n = A.rows();
  const Eigen::VectorXd polynomial = characteristic_polynomial(poles);
  Eigen::MatrixXd controllability(n, n);
  controllability.col(0) = B;
  for (Eigen::Index j = 1; j < n; ++j) controllability.col(j) = A * controllability.col(j - 1);
  Eigen::MatrixXd phi = Eigen::MatrixXd::Identity(n, n);  // φ(A) by Horner
  for (Eigen::Index m = 1; m <= n; ++m) {
    phi = phi * A + polynomial[m] * Eigen::MatrixXd::Identity(n, n);
  }
  Eigen::VectorXd last_unit = Eigen::VectorXd::Zero(n);
  last_unit[n - 1] = 1.0;
  return controllability.transpose().fullPivLu().solve(last_unit).transpose() * phi;
}

// Largest relative distance |λ_achieved − λ_requested|/|λ_requested| after matching each
// requested pole to its nearest unused achieved one.
double worst_pole_error(const Eigen::VectorXcd& achieved, const std::vector<Complex>& requested) {
  std::vector<bool> used(static_cast<std::size_t>(achieved.size()), false);
  double worst = 0.0;
  for (const Complex p : requested) {
    double best = 1e300;
    Eigen::Index at = -1;
    for (Eigen::Index i = 0; i < achieved.size(); ++i) {
      if (used[static_cast<std::size_t>(i)]) continue;
      const double d = std::abs(achieved[i] - p);
      if (d < best) best = d, at = i;
    }
    used[static_cast<std::size_t>(at)] = true;
    worst = std::max(worst, best / std::max(1.0, std::abs(p)));
  }
  return worst;
}

std::vector<Complex> random_poles(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> re(-10.0, -0.5), im(0.5, 8.0);
  std::vector<Complex> poles;
  while (static_cast<int>(poles.size()) < n) {
    if (static_cast<int>(poles.size()) + 2 <= n && rng() % 2 == 0) {
      const Complex p(re(rng), im(rng));
      poles.push_back(p);
      poles.push_back(std::conj(p));
    } else {
      poles.push_back(re(rng));
    }
  }
  return poles;
}

void expect_invalid(const std::function<void()>& f, const std::string& fragment) {
  expect_throws_with<std::invalid_argument>(f, fragment);
}

TEST(Place, RandomMimoUpToTenStates) {
  std::mt19937 rng(2026);
  std::normal_distribution<double> nd(0.0, 1.0);
  double worst = 0.0;
  int cases = 0;
  for (int n = 1; n <= 10; ++n) {
    for (int m = 1; m <= std::min(4, n); ++m) {
      for (int trial = 0; trial < 3; ++trial) {
        Eigen::MatrixXd A(n, n), B(n, m);
        for (int i = 0; i < n; ++i) {
          for (int j = 0; j < n; ++j) A(i, j) = nd(rng);
          for (int j = 0; j < m; ++j) B(i, j) = nd(rng);
        }
        const std::vector<Complex> poles = random_poles(rng, n);
        const PlaceResult r = place(A, B, poles);
        const Eigen::VectorXcd achieved = (A - B * r.K).eigenvalues();
        const double err = worst_pole_error(achieved, poles);
        // Bauer–Fike: a closed loop with eigenvector condition κ moves its poles by ~κ·ε·‖A‖ under
        // rounding alone. With m ≥ 2 KNV keeps κ small and 1e-8 must hold; with m = 1 the
        // eigenvectors are fixed by the problem (random n ≥ 7 reaches κ ~ 1e10) and no method can
        // promise 1e-8, so there it is asserted only while κ ≤ 1e5 and otherwise reported.
        if (m >= 2 || r.eigenvector_condition <= 1e5) {
          EXPECT_LE(err, 1e-8) << "n = " << n << ", m = " << m << ", cond(X) "
                               << r.eigenvector_condition;
          worst = std::max(worst, err);
          ++cases;
        } else {
          std::cout << "SISO n = " << n << ": cond(X) " << r.eigenvector_condition
                    << ", relative pole error " << err << " (reported, not asserted)\n";
        }
      }
    }
  }
  std::cout << cases
            << " systems asserted at 1e-8 (all m >= 2, and m = 1 with cond X <= 1e5): worst "
            << worst << "\n";
}

TEST(Place, SisoAgreesWithAckermann) {
  std::mt19937 rng(5);
  std::normal_distribution<double> nd(0.0, 1.0);
  for (int n = 1; n <= 6; ++n) {
    Eigen::MatrixXd A(n, n), B(n, 1);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) A(i, j) = nd(rng);
      B(i, 0) = nd(rng);
    }
    const std::vector<Complex> poles = random_poles(rng, n);
    const Eigen::RowVectorXd ack = ackermann(A, B, poles);
    const PlaceResult r = place(A, B, poles);
    EXPECT_LE((r.K - ack).norm(), 1e-8 * ack.norm()) << "n = " << n;
  }
  // The ball's servo design of paper 000 (poles −50 ± 30j, −60) on a unit-scaled model.
  Eigen::MatrixXd A(3, 3);
  A << 0, 1, 0, 12122.0, 0, 0, -1, 0, 0;
  const Eigen::Vector3d B(0, -21.0, 0);
  const std::vector<Complex> poles = {{-50, 30}, {-50, -30}, -60};
  const Eigen::RowVectorXd ack = ackermann(A, B, poles);
  EXPECT_LE((place(A, B, poles).K - ack).norm(), 1e-9 * ack.norm());
}

TEST(Place, RepeatedPolesUpToRankB) {
  std::mt19937 rng(11);
  std::normal_distribution<double> nd(0.0, 1.0);
  Eigen::MatrixXd A(6, 6), B(6, 3);
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) A(i, j) = nd(rng);
    for (int j = 0; j < 3; ++j) B(i, j) = nd(rng);
  }
  // −2 three times (= rank B) and a repeated complex pair.
  const std::vector<Complex> poles = {-2.0, -2.0, -2.0, {-1, 3}, {-1, -3}, -5.0};
  const PlaceResult r = place(A, B, poles);
  const Eigen::MatrixXd Acl = A - B * r.K;
  EXPECT_LE(worst_pole_error(Acl.eigenvalues(), poles), 1e-8);
  // Non-defective: −2 has three independent eigenvectors, rank(Acl + 2I) = 3.
  Eigen::MatrixXd shifted = Acl + 2.0 * Eigen::MatrixXd::Identity(6, 6);
  const Eigen::VectorXd s = Eigen::JacobiSVD<Eigen::MatrixXd>(shifted).singularValues();
  EXPECT_LE(s[3] / s[0], 1e-9) << s.transpose();
  EXPECT_GT(s[2] / s[0], 1e-6) << s.transpose();
  const std::vector<Complex> pair_twice = {{-1, 3}, {-1, -3}, {-1, 3}, {-1, -3}, -4.0, -6.0};
  EXPECT_LE(worst_pole_error((A - B * place(A, B, pair_twice).K).eigenvalues(), pair_twice), 1e-8);
}

TEST(Place, IllConditionedVandermondeCase) {
  // A = diag(1..10), B = ones: the controllability matrix is a Vandermonde matrix (cond ~1e13),
  // on which Ackermann's formula loses most digits. Poles mirrored to −1..−10.
  const int n = 10;
  Eigen::MatrixXd A = Eigen::VectorXd::LinSpaced(n, 1, n).asDiagonal();
  std::vector<Complex> poles;
  for (int i = 1; i <= n; ++i) poles.push_back(-static_cast<double>(i));
  const double ack_err = worst_pole_error(
      (A - Eigen::VectorXd::Ones(n) * ackermann(A, Eigen::VectorXd::Ones(n), poles)).eigenvalues(),
      poles);
  const PlaceResult siso = place(A, Eigen::VectorXd::Ones(n), poles);
  const double siso_err =
      worst_pole_error((A - Eigen::VectorXd::Ones(n) * siso.K).eigenvalues(), poles);
  // With two inputs the eigenvectors are free and KNV makes them far better conditioned.
  Eigen::MatrixXd B2(n, 2);
  B2.col(0).setOnes();
  for (int i = 0; i < n; ++i) B2(i, 1) = (i % 2 == 0) ? 1.0 : -1.0;
  PlaceOptions no_sweeps;
  no_sweeps.max_sweeps = 0;
  const PlaceResult start = place(A, B2, poles, no_sweeps);
  const PlaceResult mimo = place(A, B2, poles);
  const double mimo_err = worst_pole_error((A - B2 * mimo.K).eigenvalues(), poles);
  std::cout << "Vandermonde n = 10: Ackermann pole error " << ack_err << "; place SISO " << siso_err
            << " (cond X " << siso.eigenvector_condition << "); place 2 inputs " << mimo_err
            << " (cond X " << start.eigenvector_condition << " -> " << mimo.eigenvector_condition
            << " in " << mimo.sweeps << " sweeps), |K| " << siso.K.norm() << " -> " << mimo.K.norm()
            << "\n";
  // One input: the problem itself is that ill-conditioned (cond X ~ 4e13), Ackermann is no better.
  // Two inputs: the freedom in the eigenvectors buys back about eight digits.
  EXPECT_LE(mimo_err, 1e-7);
  EXPECT_LT(mimo_err, 1e-6 * siso_err);
  EXPECT_LT(mimo.eigenvector_condition, 0.1 * start.eigenvector_condition);
  EXPECT_LT(mimo.eigenvector_condition, 1e-3 * siso.eigenvector_condition);
}

// The cases of core's retired place_siso tests, now on place() and checked against Ackermann.
TEST(Place, SisoDoubleIntegratorClosedForm) {
  Eigen::MatrixXd a(2, 2);
  a << 0, 1, 0, 0;
  Eigen::MatrixXd b(2, 1);
  b << 0, 1;
  // s² + k2·s + k1 = (s + 2)(s + 3)
  const std::vector<Complex> poles{-2.0, -3.0};
  const Eigen::MatrixXd k = place(a, b, poles).K;
  EXPECT_NEAR(k(0, 0), 6.0, 1e-12);
  EXPECT_NEAR(k(0, 1), 5.0, 1e-12);
  EXPECT_LE((k - ackermann(a, b, poles)).norm(), 1e-12);
}

TEST(Place, SisoComplexPairsOnAFourthOrderSystem) {
  Eigen::MatrixXd a(4, 4);
  a << 0, 1, 0, 0, 2, 0, -1, 0, 0, 0, 0, 1, -3, 0.5, 1, -0.2;
  Eigen::MatrixXd b(4, 1);
  b << 0, 1, 0, 0.3;
  // {-4, 0.5} without its conjugate must be refused.
  expect_invalid([&] { place(a, b, {{-1, 2}, {-1, -2}, {-3, 0}, {-4, 0.5}}); }, "conjugation");
  const std::vector<Complex> good{{-1, 2}, {-1, -2}, {-3, 0}, {-4, 0}};
  const Eigen::MatrixXd k = place(a, b, good).K;
  EXPECT_LE(worst_pole_error((a - b * k).eigenvalues(), good), 1e-9);
  const Eigen::RowVectorXd ack = ackermann(a, b, good);
  EXPECT_LE((k - ack).norm(), 1e-9 * ack.norm());
}

TEST(Place, SisoRejectsUncontrollablePairAndWrongShapes) {
  const Eigen::MatrixXd a = Eigen::Vector2d(-1, -2).asDiagonal();
  expect_invalid([&] { place(a, Eigen::Vector2d(1, 0), {-5.0, -6.0}); }, "not controllable");
  const Eigen::MatrixXd identity = Eigen::MatrixXd::Identity(2, 2);
  expect_invalid(
      [&] {
        place(identity, Eigen::MatrixXd::Ones(3, 1), {-1.0, -2.0});
      },
      "B must be 2xm");
  expect_invalid([&] { place(identity, Eigen::MatrixXd::Ones(2, 1), {-1.0}); }, "need 2 poles");
}

TEST(Place, FailuresNameTheCause) {
  const Eigen::MatrixXd A = Eigen::Vector3d(1, 2, 3).asDiagonal();
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(3, 2);
  B(0, 0) = 1;
  B(1, 1) = 1;  // the mode at 3 is not reachable
  expect_invalid([&] { place(A, B, {-1.0, -2.0, -3.0}); }, "not controllable");
  B(2, 0) = 1;
  expect_invalid([&] { place(A, B, {Complex(-1, 1), -2.0, -3.0}); }, "conjugation");
  expect_invalid([&] { place(A, B, {-1.0, -1.0, -1.0}); }, "rank(B) = 2");
  expect_invalid([&] { place(A, B, {-1.0, -2.0}); }, "need 3 poles");
  expect_invalid([&] { place(A, Eigen::MatrixXd::Zero(3, 1), {-1.0, -2.0, -3.0}); }, "B is zero");
  expect_invalid([&] { place(A, Eigen::MatrixXd::Ones(2, 1), {-1.0, -2.0, -3.0}); }, "B must be");
  // B with dependent columns has rank 1 here, so a double pole is already too many.
  Eigen::MatrixXd Bdep(3, 2);
  Bdep << 1, 2, 1, 2, 1, 2;
  expect_invalid([&] { place(A, Bdep, {-1.0, -1.0, -3.0}); }, "rank(B) = 1");
  const PlaceResult r = place(A, Bdep, {-1.0, -2.0, -3.0});
  EXPECT_LE(worst_pole_error((A - Bdep * r.K).eigenvalues(), {-1.0, -2.0, -3.0}), 1e-8);
}

}  // namespace
}  // namespace maglev::core::design
