// hinf_central / hinf_bisect / solve_are_stabilising against closed forms, solve_care, and the
// defining property of the central controller: a stable loop with ‖T_zw‖∞ < γ.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>
#include <stdexcept>
#include <string>

#include "core/design/care.h"
#include "core/design/hinf.h"
#include "core/design/lti.h"
#include "tests/design/design_test_util.h"

namespace maglev::core::design {
namespace {

using test_util::expect_throws_with;

Eigen::MatrixXd scalar(double v) { return Eigen::MatrixXd::Constant(1, 1, v); }

// ẋ = a·x + w1 + u, z = [x; u], y = x + w2: the scalar DGKF problem. Both Riccati equations read
// 2aX − (1 − γ⁻²)X² + 1 = 0, so X = Y = (a + √(a² + ε))/ε with ε = 1 − γ⁻², and (A3) X·Y < γ²
// binds: γ_opt solves X(γ) = γ.
GeneralizedPlant scalar_plant(double a) {
  GeneralizedPlant p;
  p.A = scalar(a);
  p.B1 = Eigen::RowVector2d(1, 0);
  p.B2 = scalar(1);
  p.C1 = Eigen::Vector2d(1, 0);
  p.D11 = Eigen::MatrixXd::Zero(2, 2);
  p.D12 = Eigen::Vector2d(0, 1);
  p.C2 = scalar(1);
  p.D21 = Eigen::RowVector2d(0, 1);
  p.D22 = scalar(0);
  return p;
}

double scalar_x(double a, double gamma) {
  const double eps = 1 - 1 / (gamma * gamma);
  return (a + std::sqrt(a * a + eps)) / eps;
}

double scalar_gamma_opt(double a) {
  double lo = 1.0 + 1e-12, hi = 1e3;  // X − γ > 0 at lo (X → ∞), < 0 at hi
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (scalar_x(a, mid) > mid ? lo : hi) = mid;
  }
  return hi;
}

StateSpace closed_loop(const GeneralizedPlant& p, const HinfResult& k) {
  const Eigen::Index n = p.A.rows(), nk = k.Ak.rows();
  Eigen::MatrixXd A(n + nk, n + nk), B(n + nk, p.B1.cols()), C(p.C1.rows(), n + nk);
  A << p.A, p.B2 * k.Ck, k.Bk * p.C2, k.Ak + k.Bk * p.D22 * k.Ck;
  B << p.B1, k.Bk * p.D21;
  C << p.C1, p.D12 * k.Ck;
  return StateSpace(A, B, C, p.D11);
}

// ‖G‖∞ by a dense log grid (a lower bound that converges from below as the grid refines).
double grid_hinf_norm(const StateSpace& g) {
  double best = 0.0;
  for (int i = 0; i <= 4000; ++i) {
    const double w = std::pow(10.0, -4.0 + 10.0 * i / 4000.0);
    const Eigen::MatrixXcd r = frequency_response(g, w);
    best = std::max(best, Eigen::JacobiSVD<Eigen::MatrixXcd>(r).singularValues()[0]);
  }
  return best;
}

TEST(HinfCentral, ScalarRiccatiClosedForm) {
  for (double a : {0.5, 2.0, 5.0}) {
    const double gamma = 1.5 * scalar_gamma_opt(a);
    const HinfResult r = hinf_central(scalar_plant(a), gamma);
    const double x = scalar_x(a, gamma);
    EXPECT_NEAR(r.X(0, 0), x, 1e-12 * x);
    EXPECT_NEAR(r.Y(0, 0), x, 1e-12 * x);
    EXPECT_NEAR(r.spectral_radius_XY, x * x, 1e-11 * x * x);
    EXPECT_TRUE(r.a3_coupling.passed);
    // Central controller in closed form: F = −X, L = 1/(1 − X²/γ²), H = Y.
    const double l = 1 / (1 - x * x / (gamma * gamma));
    EXPECT_NEAR(r.Ck(0, 0), -x * l, 1e-10 * x * l);
    EXPECT_NEAR(r.Bk(0, 0), x, 1e-12 * x);
    for (const auto p : r.closed_loop_poles) EXPECT_LT(p.real(), 0.0);
    EXPECT_LT(grid_hinf_norm(closed_loop(scalar_plant(a), r)), gamma);
  }
}

TEST(HinfBisect, FindsScalarGammaOptimum) {
  // Unstable a, where γ_opt > 1 and the closed form above applies (a = 0.5: γ_opt = 2 exactly).
  EXPECT_NEAR(scalar_gamma_opt(0.5), 2.0, 1e-12);
  for (double a : {0.5, 2.0, 5.0}) {
    const double g_opt = scalar_gamma_opt(a);
    const HinfBisection b = hinf_bisect(scalar_plant(a), 1.0001, 100.0, 1e-6);
    std::cout << "a = " << a << ": gamma_opt " << g_opt << " (closed form), bisection " << b.gamma
              << " in " << b.log.size() << " steps\n";
    EXPECT_GE(b.gamma, g_opt * (1 - 1e-9));
    EXPECT_LE(b.gamma, g_opt * (1 + 2e-6));
    EXPECT_NEAR(b.result.gamma, b.gamma, 0.0);
    ASSERT_FALSE(b.log.empty());
    bool saw_infeasible = false;
    for (const HinfIteration& it : b.log) {
      EXPECT_EQ(it.feasible, it.gamma >= g_opt) << it.gamma << ": " << it.message;
      saw_infeasible |= !it.feasible;
    }
    EXPECT_TRUE(saw_infeasible);
    // Below the optimum the failure is named: (A3) for this problem.
    expect_throws_with<std::domain_error>([&] { hinf_central(scalar_plant(a), 0.99 * g_opt); },
                                          "(A3)");
  }
}

TEST(HinfCentral, RandomPlantsWithCrossTermsAndD22MeetGamma) {
  // Non-orthogonal D12ᵀC1 ≠ 0, B1D21ᵀ ≠ 0, non-normalised D12, D21 and D22 ≠ 0: the paper's eq. 8
  // form must still give a stable loop with ‖T_zw‖∞ < γ, and come close to γ near the optimum.
  std::mt19937 rng(42);
  std::normal_distribution<double> nd(0.0, 1.0);
  auto rnd = [&](int r, int c) {
    Eigen::MatrixXd m(r, c);
    for (int i = 0; i < r; ++i)
      for (int j = 0; j < c; ++j) m(i, j) = nd(rng);
    return m;
  };
  for (int trial = 0; trial < 8; ++trial) {
    const int n = 2 + trial % 4, nw = 3, nu = 1 + trial % 2, nz = nu + 2, ny = 1 + trial % 2;
    GeneralizedPlant p;
    p.A = rnd(n, n);
    p.B1 = rnd(n, nw);
    p.B2 = rnd(n, nu);
    p.C1 = rnd(nz, n);
    p.C2 = rnd(ny, n);
    p.D11 = Eigen::MatrixXd::Zero(nz, nw);
    p.D12 = rnd(nz, nu);
    p.D21 = rnd(ny, nw);
    p.D22 = 0.3 * rnd(ny, nu);
    const HinfBisection b = hinf_bisect(p, 1e-3, 1e8, 1e-4);
    const double gamma = 1.2 * b.gamma;
    const HinfResult k = hinf_central(p, gamma);
    const StateSpace cl = closed_loop(p, k);
    for (const auto pole : cl.A.eigenvalues()) EXPECT_LT(pole.real(), 0.0) << "trial " << trial;
    const double norm = grid_hinf_norm(cl);
    EXPECT_LT(norm, gamma) << "trial " << trial;
    // No stabilising controller beats γ_opt, so the central one at 1.2·γ_opt lies in between.
    EXPECT_GT(norm, 0.95 * b.gamma) << "trial " << trial;
    std::cout << "trial " << trial << " (n=" << n << "): gamma_opt ~ " << b.gamma
              << ", central at 1.2 gamma_opt: ||Tzw|| = " << norm << "\n";
  }
}

TEST(SolveAreStabilising, AgreesWithSolveCareOnLqr) {
  std::mt19937 rng(7);
  std::normal_distribution<double> nd(0.0, 1.0);
  for (int n : {1, 3, 6, 10}) {
    Eigen::MatrixXd A(n, n), B(n, 2), C(n, n);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) A(i, j) = nd(rng), C(i, j) = nd(rng);
      B(i, 0) = nd(rng), B(i, 1) = nd(rng);
    }
    const Eigen::MatrixXd Q = C.transpose() * C;
    const Eigen::MatrixXd R = Eigen::Vector2d(1.0, 2.0).asDiagonal();
    const CareSolution ref = solve_care(A, B, Q, R);
    const Eigen::MatrixXd G = B * R.inverse() * B.transpose();
    const Eigen::MatrixXd X = solve_are_stabilising(A, 0.5 * (G + G.transpose()), Q);
    EXPECT_LE((X - ref.X).norm(), 1e-9 * ref.X.norm()) << "n = " << n;
  }
}

TEST(HinfCentral, ErrorsNameTheCause) {
  GeneralizedPlant p = scalar_plant(1.0);
  p.D11(0, 0) = 0.1;
  EXPECT_THROW(hinf_central(p, 10.0), std::invalid_argument);
  EXPECT_THROW(hinf_central(scalar_plant(1.0), -1.0), std::invalid_argument);
  p = scalar_plant(1.0);
  p.B1 = Eigen::MatrixXd::Zero(2, 2);  // wrong shape
  expect_throws_with<std::invalid_argument>([&] { hinf_central(p, 10.0); }, "B1");
  // An unstable mode that u cannot reach.
  p = scalar_plant(1.0);
  p.B2 = scalar(0.0);
  expect_throws_with<std::domain_error>([&] { hinf_central(p, 10.0); }, "not stabilisable");
  p = scalar_plant(1.0);
  p.C2 = scalar(0.0);
  expect_throws_with<std::domain_error>([&] { hinf_central(p, 10.0); }, "not detectable");
  // u not penalised in z.
  p = scalar_plant(1.0);
  p.D12 = Eigen::Vector2d(0, 0);
  expect_throws_with<std::domain_error>([&] { hinf_central(p, 10.0); }, "D12");
  // A noise-free measurement.
  p = scalar_plant(1.0);
  p.D21 = Eigen::RowVector2d(0, 0);
  expect_throws_with<std::domain_error>([&] { hinf_central(p, 10.0); }, "D21");
  // The whole bracket below the optimum.
  expect_throws_with<std::domain_error>([&] { hinf_bisect(scalar_plant(1.0), 1.01, 1.5); },
                                        "gamma_high");
  EXPECT_THROW(hinf_bisect(scalar_plant(1.0), 2.0, 1.0), std::invalid_argument);
}

TEST(HinfCentral, A4ScalarDiaWeight) {
  // (A4) without N reports the largest ν for N = ν·I; with N just below / above it, it must pass
  // / fail accordingly (the condition is monotone in N).
  const HinfResult free = hinf_central(scalar_plant(0.5), 5.0);
  ASSERT_TRUE(free.a4_dia.passed) << free.a4_dia.message;
  const double nu = free.a4_dia.value;
  ASSERT_TRUE(std::isfinite(nu) && nu > 0.0) << free.a4_dia.message;
  HinfOptions options;
  options.dia_weight_N = scalar(0.9 * nu);
  EXPECT_TRUE(hinf_central(scalar_plant(0.5), 5.0, options).a4_dia.passed);
  options.dia_weight_N = scalar(1.1 * nu);
  EXPECT_FALSE(hinf_central(scalar_plant(0.5), 5.0, options).a4_dia.passed);
}

}  // namespace
}  // namespace maglev::core::design
