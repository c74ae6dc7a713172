#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>
#include <stdexcept>
#include <string>

#include "core/ball/ball_plant.h"
#include "core/design/care.h"
#include "tests/design/design_test_util.h"

namespace maglev::core::design {
namespace {

using test_util::expect_throws_with;

Eigen::MatrixXd scalar(double v) { return Eigen::MatrixXd::Constant(1, 1, v); }

void expect_hurwitz(const CareSolution& s) {
  for (const auto p : s.closed_loop_poles) EXPECT_LT(p.real(), 0.0) << p;
}

TEST(SolveCare, ScalarClosedForm) {
  // 2ax − (b²/r)x² + q = 0  ⇒  x = r·(a + √(a² + b²q/r))/b².
  for (double a : {-3.0, 0.0, 2.5}) {
    const double b = 0.7, q = 4.0, r = 0.3;
    const CareSolution s = solve_care(scalar(a), scalar(b), scalar(q), scalar(r));
    const double x = r * (a + std::sqrt(a * a + b * b * q / r)) / (b * b);
    EXPECT_NEAR(s.X(0, 0), x, 1e-14 * x);
    EXPECT_NEAR(s.K(0, 0), b * x / r, 1e-14 * b * x / r);
    EXPECT_NEAR(s.closed_loop_poles[0].real(), -std::sqrt(a * a + b * b * q / r), 1e-13);
    EXPECT_LE(s.residual, 1e-15);
  }
}

TEST(SolveCare, DoubleIntegratorLqrClosedForm) {
  Eigen::MatrixXd a(2, 2);
  a << 0, 1, 0, 0;
  const Eigen::MatrixXd b = Eigen::Vector2d(0, 1);
  // Q = I: x12 = 1, x22 = √3, x11 = √3  ⇒  K = [1, √3].
  CareSolution s = solve_care(a, b, Eigen::MatrixXd::Identity(2, 2), scalar(1.0));
  EXPECT_LE((s.K - Eigen::RowVector2d(1.0, std::sqrt(3.0))).norm(), 1e-14);
  // Q = diag(1, 0) (position only): K = [1, √2], poles −(1 ± j)/√2.
  s = solve_care(a, b, Eigen::Vector2d(1, 0).asDiagonal(), scalar(1.0));
  EXPECT_LE((s.K - Eigen::RowVector2d(1.0, std::sqrt(2.0))).norm(), 1e-14);
  for (const auto p : s.closed_loop_poles) EXPECT_NEAR(p.real(), -std::sqrt(0.5), 1e-14);
  EXPECT_LE(s.residual, 1e-15);
}

TEST(SolveCare, CarexLaubExample1) {
  // CAREX 1.1 (Laub 1979, ex. 1): X = [[2, 1], [1, 2]].
  Eigen::MatrixXd a(2, 2);
  a << 0, 1, 0, 0;
  const CareSolution s =
      solve_care(a, Eigen::Vector2d(0, 1), Eigen::Vector2d(1, 2).asDiagonal(), scalar(1.0));
  Eigen::Matrix2d x;
  x << 2, 1, 1, 2;
  EXPECT_LE((s.X - x).norm(), 1e-14);
}

TEST(SolveCare, CarexNearlyUncontrollableMode) {
  // CAREX 2.1 (Laub): A = diag(1, −2), B = [ε; 0], Q = [[1, 1], [1, 1]], R = 1. The unstable mode
  // is nearly uncontrollable, X grows like 2/ε². Closed form from the three scalar equations:
  // x11 = (1 + √(1 + ε²))/ε², x12 = 1/(1 + ε²·x11), x22 = (1 − ε²·x12²)/4.
  for (double eps : {1.0, 1e-3, 1e-6}) {
    Eigen::MatrixXd a = Eigen::Vector2d(1, -2).asDiagonal();
    const CareSolution s =
        solve_care(a, Eigen::Vector2d(eps, 0), Eigen::MatrixXd::Ones(2, 2), scalar(1.0));
    const double x11 = (1 + std::sqrt(1 + eps * eps)) / (eps * eps);
    const double x12 = 1 / (1 + eps * eps * x11);
    const double x22 = (1 - eps * eps * x12 * x12) / 4;
    EXPECT_LE(std::abs(s.X(0, 0) - x11) / x11, 1e-9) << "eps " << eps;
    EXPECT_LE(std::abs(s.X(0, 1) - x12) / x12, 1e-9) << "eps " << eps;
    EXPECT_LE(std::abs(s.X(1, 1) - x22) / x22, 1e-9) << "eps " << eps;
    EXPECT_LE(s.residual, 1e-10) << "eps " << eps;
    expect_hurwitz(s);
    std::cout << "CAREX 2.1 eps " << eps << ": residual " << s.residual << ", X11 rel. error "
              << std::abs(s.X(0, 0) - x11) / x11 << "\n";
  }
}

TEST(SolveCare, BadlyScaledBySimilarityTransform) {
  // The same problem in states scaled by D = diag(1e-4, 1, 1e4): A_s = D·A·D⁻¹, B_s = D·B,
  // Q_s = D⁻¹·Q·D⁻¹ has X_s = D⁻¹·X·D⁻¹ exactly, entries spanning 16 orders of magnitude.
  Eigen::MatrixXd a(3, 3);
  a << 0, 1, 0, 2, 0, -1, 0, 0, -3;
  const Eigen::MatrixXd b = Eigen::Vector3d(0, 0, 1);
  const Eigen::MatrixXd q = Eigen::Vector3d(10, 1, 0.1).asDiagonal();
  const CareSolution reference = solve_care(a, b, q, scalar(0.01));
  const Eigen::Vector3d d(1e-4, 1, 1e4);
  const Eigen::MatrixXd dm = d.asDiagonal();
  const Eigen::MatrixXd di = d.cwiseInverse().asDiagonal();
  const CareSolution s = solve_care(dm * a * di, dm * b, di * q * di, scalar(0.01));
  const Eigen::MatrixXd x_back = dm * s.X * dm;
  EXPECT_LE((x_back - reference.X).norm() / reference.X.norm(), 1e-8);
  EXPECT_LE(s.residual, 1e-12);
  std::cout << "badly scaled: residual " << s.residual << ", X error after unscaling "
            << (x_back - reference.X).norm() / reference.X.norm() << "\n";
}

TEST(SolveCare, BallVoltageModelInSiUnits) {
  // Physical units: A has entries up to 6e3, states are m, m/s and A; Q weights the gap by 1e10.
  const LinearModel m = BallPlant{}.linearize(1.6e-3);
  const Eigen::MatrixXd q = Eigen::Vector3d(1e10, 1e4, 1.0).asDiagonal();
  const CareSolution s = solve_care(m.A, m.B, q, scalar(1.0));
  EXPECT_LE(s.residual, 1e-12);
  expect_hurwitz(s);
  std::cout << "ball voltage model: residual " << s.residual << "\n";
}

TEST(SolveCare, RandomStabilisableSystemsUpToOrder20) {
  double worst = 0.0;
  int count = 0;
  for (unsigned seed = 1; seed <= 60; ++seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> normal;
    // One input per four states: random single-input systems of order 16–20 are so close to
    // uncontrollable (‖X‖ ~ 1e10) that the attainable residual is ~1e-7 in double precision.
    const int n = 1 + static_cast<int>(seed % 20);
    const int inputs = 1 + n / 4;
    auto random = [&](int r, int c) {
      Eigen::MatrixXd x(r, c);
      for (int i = 0; i < r; ++i)
        for (int j = 0; j < c; ++j) x(i, j) = normal(rng);
      return x;
    };
    // Entries of variance 1/n: spectrum in about the unit disc, about half the modes unstable.
    const Eigen::MatrixXd a = random(n, n) / std::sqrt(static_cast<double>(n));
    const Eigen::MatrixXd b = random(n, inputs);
    const Eigen::MatrixXd mq = random(n, n);
    const Eigen::MatrixXd mr = random(inputs, inputs);
    const Eigen::MatrixXd q = mq.transpose() * mq;
    const Eigen::MatrixXd r = mr.transpose() * mr + Eigen::MatrixXd::Identity(inputs, inputs);
    const CareSolution s = solve_care(a, b, q, r);
    EXPECT_LE(s.residual, 1e-10) << "seed " << seed << " n " << n;
    expect_hurwitz(s);
    EXPECT_LE((s.X - s.X.transpose()).norm(), 0.0);
    // X is positive semidefinite for Q ≥ 0.
    EXPECT_GE(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(s.X).eigenvalues().minCoeff(),
              -1e-10 * s.X.norm());
    worst = std::max(worst, s.residual);
    ++count;
  }
  std::cout << count << " random systems, worst relative residual " << worst << "\n";
}

TEST(SolveCare, UnstabilisablePairIsReported) {
  const Eigen::MatrixXd a = Eigen::Vector2d(1, -1).asDiagonal();
  expect_throws_with<std::domain_error>(
      [&] { solve_care(a, Eigen::Vector2d(0, 1), Eigen::MatrixXd::Identity(2, 2), scalar(1.0)); },
      "not stabilisable");
}

TEST(SolveCare, ImaginaryAxisModeUnobservableThroughQIsReported) {
  // An undamped oscillator with Q = 0: its modes ±j are eigenvalues of the Hamiltonian.
  Eigen::MatrixXd a(2, 2);
  a << 0, 1, -1, 0;
  expect_throws_with<std::domain_error>(
      [&] { solve_care(a, Eigen::Vector2d(0, 1), Eigen::MatrixXd::Zero(2, 2), scalar(1.0)); },
      "imaginary axis");
}

TEST(SolveCare, IndefiniteQWithHamiltonianOnTheAxisIsReported) {
  // a = 0, b = r = 1, q = −1: H = [[0, −1], [1, 0]] has eigenvalues ±j.
  expect_throws_with<std::domain_error>(
      [&] { solve_care(scalar(0.0), scalar(1.0), scalar(-1.0), scalar(1.0)); }, "imaginary axis");
}

TEST(SolveCare, RejectsBadInputs) {
  const Eigen::MatrixXd a = Eigen::MatrixXd::Identity(2, 2);
  const Eigen::MatrixXd b = Eigen::MatrixXd::Identity(2, 2);
  Eigen::MatrixXd q(2, 2);
  q << 1, 0.5, 0, 1;
  EXPECT_THROW(solve_care(a, b, q, Eigen::MatrixXd::Identity(2, 2)), std::invalid_argument);
  EXPECT_THROW(solve_care(a, b, Eigen::MatrixXd::Identity(2, 2), -Eigen::MatrixXd::Identity(2, 2)),
               std::invalid_argument);
  EXPECT_THROW(solve_care(a, b, Eigen::MatrixXd::Identity(3, 3), Eigen::MatrixXd::Identity(2, 2)),
               std::invalid_argument);
  EXPECT_THROW(solve_care(a, b, Eigen::MatrixXd::Identity(2, 2), scalar(1.0)),
               std::invalid_argument);
}

}  // namespace
}  // namespace maglev::core::design
