// Paper 001 (steel plate on four electromagnets, H∞ DIA control): the reconstructed generalized
// plant of the seeds README must give the printed K_DIA(s) of eq. 21 at γ = 1, and the same
// controller must hold both plates (the paper's plate swap).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <iostream>
#include <stdexcept>
#include <vector>

#include "core/design/c2d.h"
#include "core/design/hinf.h"
#include "core/design/lti.h"

namespace maglev::core::design {
namespace {

// Table 3 (per magnet: a quarter of Steel Plate 1).
constexpr double kTableMass = 0.134;    // [kg]
constexpr double kGap = 5.0e-3;         // X [m]
constexpr double kForceCoef = 8.50e-4;  // k [N m²/A²]
constexpr double kX0 = 2.80e-3;         // x0 [m]
constexpr double kCurrent = 0.309;      // I [A]
constexpr double kG = 9.8;
// Eq. 20 and the seeds README: W_v = 5e3/(s + 0.01) (100× below the printed 5e5), W_w = 0.5,
// Θ = diag(1e-2, 1e-4), ρ = 1e-6, N = 1.013e-2·I3.
constexpr double kWvGain = 5.0e3, kWvPole = 1.0e-2, kWw = 0.5;
constexpr double kTheta1 = 1.0e-2, kTheta2 = 1.0e-4, kRho = 1.0e-6, kN = 1.013e-2;

// The per-magnet linearisation of eqs. 10–12 at current I. Literally from Table 3,
// Kx = 2kI²/(X+x0)³ and Ki = 2kI/(X+x0)², the magnet pulls k(I/(X+x0))² = 1.334 N on a plate of
// weight mg = 1.313 N (the 1.6 % mass-balance erratum of the seeds README). The levitated plate is
// in equilibrium, so the design model rescales k to make f = mg: Kx = 2mg/(X+x0), Ki = 2mg/I.
struct Magnet {
  double m, Kx, Ki;
};

Magnet table3_magnet(double mass, double current) {
  const double d = kGap + kX0;
  return {mass, 2 * kForceCoef * current * current / (d * d * d),
          2 * kForceCoef * current / (d * d)};
}

Magnet balanced_magnet(double mass, double current) {
  return {mass, 2 * mass * kG / (kGap + kX0), 2 * mass * kG / current};
}

// State [x, ẋ, x_v], w = [w1, w2], z = [θ1·x, θ2·ẋ, ρ·u], y = x + W_w·w1. B_v·C_v = 5e3 is
// split as (b_v, c_v): the controller does not depend on the split, (A4) does.
GeneralizedPlant dia_plant(const Magnet& g, double b_v = 1.0, double wv_gain = kWvGain) {
  const double c_v = wv_gain / b_v;
  GeneralizedPlant p;
  p.A.resize(3, 3);
  p.A << 0, 1, 0, g.Kx / g.m, 0, c_v / g.m, 0, 0, -kWvPole;
  p.B1 = Eigen::MatrixXd::Zero(3, 2);
  p.B1(2, 1) = b_v;
  p.B2 = Eigen::Vector3d(0, -g.Ki / g.m, 0);
  p.C1 = Eigen::MatrixXd::Zero(3, 3);
  p.C1(0, 0) = kTheta1;
  p.C1(1, 1) = kTheta2;
  p.D12 = Eigen::Vector3d(0, 0, kRho);
  p.D11 = Eigen::MatrixXd::Zero(3, 2);
  p.C2 = Eigen::RowVector3d(1, 0, 0);
  p.D21 = Eigen::RowVector2d(kWw, 0);
  p.D22 = Eigen::MatrixXd::Zero(1, 1);
  return p;
}

// Finite zeros of the SISO system (A, B, C, D): the generalized eigenvalues of the Rosenbrock
// pencil [[A, B], [C, D]] − s·[[I, 0], [0, 0]]; the infinite ones (β ≈ 0) are dropped.
std::vector<std::complex<double>> siso_zeros(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                             const Eigen::MatrixXd& C, const Eigen::MatrixXd& D) {
  const Eigen::Index n = A.rows();
  Eigen::MatrixXd S(n + 1, n + 1), E = Eigen::MatrixXd::Zero(n + 1, n + 1);
  S << A, B, C, D;
  E.topLeftCorner(n, n).setIdentity();
  Eigen::GeneralizedEigenSolver<Eigen::MatrixXd> ges(S, E);
  std::vector<std::complex<double>> zeros;
  for (Eigen::Index j = 0; j <= n; ++j) {
    const std::complex<double> alpha = ges.alphas()[j];
    const double beta = ges.betas()[j];
    if (std::abs(beta) > 1e-12 * std::abs(alpha)) zeros.push_back(alpha / beta);
  }
  return zeros;
}

std::vector<double> sorted_magnitudes(const std::vector<std::complex<double>>& v) {
  std::vector<double> out;
  for (const auto z : v) {
    EXPECT_LT(std::abs(z.imag()), 1e-6 * std::abs(z)) << "expected a real root, got " << z;
    out.push_back(-z.real());
  }
  std::sort(out.begin(), out.end());
  return out;
}

double rel_err(double got, double want) { return std::abs(got - want) / std::abs(want); }

// The plate under the DIA controller: plant states [x, ẋ], controller ζ, acting on e = y − r:
// u = Ck·ζ, dζ/dt = Ak·ζ + Bk·(x − r), m·ẍ = Kx·x − Ki·u + v. Inputs [r, v], output x.
StateSpace plate_loop(const Magnet& g, const HinfResult& k) {
  const Eigen::Index nk = k.Ak.rows();
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 + nk, 2 + nk);
  A(0, 1) = 1;
  A(1, 0) = g.Kx / g.m;
  A.block(1, 2, 1, nk) = -g.Ki / g.m * k.Ck;
  A.block(2, 0, nk, 1) = k.Bk;
  A.bottomRightCorner(nk, nk) = k.Ak;
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(2 + nk, 2);
  B.block(2, 0, nk, 1) = -k.Bk;
  B(1, 1) = 1.0 / g.m;
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(1, 2 + nk);
  C(0, 0) = 1;
  return StateSpace(A, B, C, Eigen::MatrixXd::Zero(1, 2));
}

struct StepMetrics {
  double final_value, peak, overshoot_pct, settling_s;
};

// Step of input `channel` of size `amplitude`, simulated by exact ZOH discretisations (a step is
// constant, so every sample is exact): 10 kHz for the first 2 s, then 1 kHz up to `horizon_s`
// for the slow tail of the near-integrator. Settling: the last time |x − x_∞| > 2 %·|x_∞|, with
// x_∞ = −C·A⁻¹·B from the model, not from the end of the run.
StepMetrics step_metrics(const StateSpace& loop, int channel, double amplitude, double horizon_s) {
  const Eigen::Index n = loop.A.rows();
  const Eigen::VectorXd b = loop.B.col(channel) * amplitude;
  const double final_value = -(loop.C * loop.A.partialPivLu().solve(b))(0, 0);
  StateSpace one(loop.A, b, loop.C, Eigen::MatrixXd::Zero(1, 1));
  StepMetrics m{final_value, 0.0, 0.0, 0.0};
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  double t = 0.0;
  double peak_dev = 0.0;
  for (const auto& [ts, until] : {std::pair{1e-4, 2.0}, std::pair{1e-3, horizon_s}}) {
    const DiscreteStateSpace d = c2d_zoh(one, ts);
    while (t < until - 0.5 * ts) {
      x = d.Ad * x + d.Bd.col(0);
      t += ts;
      const double y = (loop.C * x)(0, 0);
      if (std::abs(y) > std::abs(peak_dev)) peak_dev = y;
      if (std::abs(y - final_value) > 0.02 * std::abs(final_value)) m.settling_s = t;
    }
  }
  m.peak = peak_dev;
  m.overshoot_pct = 100.0 * (peak_dev - final_value) / final_value;
  return m;
}

TEST(HinfDia, CentralControllerReproducesPrintedKdia) {
  const GeneralizedPlant plant = dia_plant(balanced_magnet(kTableMass, kCurrent));
  HinfOptions options;
  options.dia_weight_N = kN * Eigen::MatrixXd::Identity(3, 3);
  const HinfResult k = hinf_central(plant, 1.0, options);

  // Eq. 21: K_DIA(s) = 1.96e6 (s + 7.48)(s + 49.3) / ((s + 6250)(s + 224)(s + 9.78e-3)).
  const std::vector<double> printed_poles = {9.78e-3, 224.0, 6250.0};
  const std::vector<double> printed_zeros = {7.48, 49.3};
  const double printed_gain = 1.96e6;

  const Eigen::VectorXcd pk = k.Ak.eigenvalues();
  const std::vector<double> poles =
      sorted_magnitudes(std::vector<std::complex<double>>(pk.begin(), pk.end()));
  const std::vector<double> zeros = sorted_magnitudes(siso_zeros(k.Ak, k.Bk, k.Ck, k.Dk));
  ASSERT_EQ(poles.size(), 3u);
  ASSERT_EQ(zeros.size(), 2u);
  // Relative degree 1 (two zeros, three poles): the high-frequency gain is Ck·Bk.
  const double gain = (k.Ck * k.Bk)(0, 0);
  for (int i = 0; i < 3; ++i) {
    std::cout << "K_DIA pole -" << poles[i] << " (printed -" << printed_poles[i] << ", "
              << 100 * rel_err(poles[i], printed_poles[i]) << " %)\n";
    EXPECT_LT(rel_err(poles[i], printed_poles[i]), 0.03);
  }
  for (int i = 0; i < 2; ++i) {
    std::cout << "K_DIA zero -" << zeros[i] << " (printed -" << printed_zeros[i] << ", "
              << 100 * rel_err(zeros[i], printed_zeros[i]) << " %)\n";
    EXPECT_LT(rel_err(zeros[i], printed_zeros[i]), 0.03);
  }
  std::cout << "K_DIA gain " << gain << " (printed " << printed_gain << ", "
            << 100 * rel_err(gain, printed_gain) << " %)\n";
  EXPECT_LT(rel_err(gain, printed_gain), 0.03);

  // Seeds README: (A3) ρ(PM) ≈ 3.2e-5 (here ρ(X∞Y∞) at γ = 1).
  std::cout << "rho(X Y) = " << k.spectral_radius_XY << "\n";
  EXPECT_NEAR(k.spectral_radius_XY, 3.2e-5, 0.1e-5);
  for (const HinfCondition* c : {&k.stabilisable_detectable, &k.rank_conditions, &k.a1_x_riccati,
                                 &k.a2_y_riccati, &k.a3_coupling, &k.a4_dia}) {
    std::cout << "  " << (c->passed ? "PASS " : "FAIL ") << c->message << "\n";
  }
  EXPECT_TRUE(k.a1_x_riccati.passed && k.a2_y_riccati.passed && k.a3_coupling.passed);
  for (const auto p : k.closed_loop_poles) EXPECT_LT(p.real(), 0.0) << p;
  EXPECT_EQ(k.closed_loop_poles.size(), 6);

  // For the record: the literal Table 3 linearisation (f = 1.334 N ≠ mg) moves the fast pole
  // by about 3 %; reported, not asserted, because that model is not in equilibrium.
  const HinfResult lit = hinf_central(dia_plant(table3_magnet(kTableMass, kCurrent)), 1.0);
  std::cout << "literal Table 3 model: K_DIA poles " << lit.Ak.eigenvalues().transpose()
            << ", gain " << (lit.Ck * lit.Bk)(0, 0) << "\n";
}

TEST(HinfDia, ControllerIndependentOfWvSplitButA4IsNot) {
  // B_v·C_v = 5e3 split two ways is a state scaling of x_v: the transfer function of the central
  // controller must not change, (A4) with a fixed N = ν·I may.
  HinfOptions options;
  options.dia_weight_N = kN * Eigen::MatrixXd::Identity(3, 3);
  const Magnet g = balanced_magnet(kTableMass, kCurrent);
  const HinfResult a = hinf_central(dia_plant(g, 1.0), 1.0, options);
  const HinfResult b = hinf_central(dia_plant(g, kWvGain), 1.0, options);
  for (double w : {1e-3, 1.0, 30.0, 1e3, 1e5}) {
    const auto ka = transfer_at(a.Ak, a.Bk, a.Ck, a.Dk, {0.0, w})(0, 0);
    const auto kb = transfer_at(b.Ak, b.Bk, b.Ck, b.Dk, {0.0, w})(0, 0);
    EXPECT_LT(std::abs(ka - kb), 1e-6 * std::abs(ka)) << "at " << w << " rad/s";
  }
  EXPECT_NEAR(a.spectral_radius_XY, b.spectral_radius_XY, 1e-6 * a.spectral_radius_XY);
  std::cout << "(A4) B_v = 1, C_v = 5e3: " << a.a4_dia.message << "\n"
            << "(A4) B_v = 5e3, C_v = 1: " << b.a4_dia.message << "\n";
  const HinfResult free = hinf_central(dia_plant(g, 1.0), 1.0);
  std::cout << "(A4) B_v = 1: " << free.a4_dia.message << " (paper N = " << kN << ")\n";
}

TEST(HinfDia, PlateSwapSameControllerStaysStable) {
  const HinfResult k = hinf_central(dia_plant(balanced_magnet(kTableMass, kCurrent)), 1.0);
  const double m1 = 0.537 / 4, m2 = 0.937 / 4;
  // Plate 2 is held at the same 5 mm gap, so its current is re-trimmed to carry its weight,
  // I2 = I·√(m2/m1) (force ∝ I²): Kx/m stays, Ki/m drops by √(m1/m2). The literal swap (only m
  // changes, plate 1's Kx and Ki kept) is checked as well.
  const double i2 = kCurrent * std::sqrt(m2 / m1);
  struct Case {
    const char* name;
    Magnet g;
  };
  for (const Case& c :
       {Case{"plate 1 (0.537 kg)", balanced_magnet(m1, kCurrent)},
        Case{"plate 2 (0.937 kg, re-trimmed I)", balanced_magnet(m2, i2)},
        Case{"plate 2 (0.937 kg, plate 1 Kx, Ki)",
             Magnet{m2, balanced_magnet(m1, kCurrent).Kx, balanced_magnet(m1, kCurrent).Ki}}}) {
    const StateSpace loop = plate_loop(c.g, k);
    const Eigen::VectorXcd poles = loop.A.eigenvalues();
    double slowest = -1e300;
    for (const auto p : poles) {
      EXPECT_LT(p.real(), 0.0) << c.name << ": pole " << p;
      slowest = std::max(slowest, p.real());
    }
    const StepMetrics ref = step_metrics(loop, 0, 1e-3, 600.0);  // 1 mm target step (paper 5.2.1)
    const StepMetrics dist = step_metrics(loop, 1, 0.1 * c.g.m * kG, 600.0);  // 10 % weight
    std::cout << c.name << ": slowest pole " << slowest << " rad/s; 1 mm step: overshoot "
              << ref.overshoot_pct << " %, 2 % settling " << ref.settling_s << " s, x_inf "
              << ref.final_value * 1e3 << " mm; 10 % weight force step: peak " << dist.peak * 1e6
              << " um, x_inf " << dist.final_value * 1e6 << " um, 2 % settling " << dist.settling_s
              << " s\n";
    // The paper reports a large overshoot but no sustained oscillation: the loop must settle
    // within 2 s (the slow near-integrator pole must not leave a long tail) and track the
    // reference to 1 %.
    EXPECT_LT(ref.settling_s, 2.0) << c.name;
    EXPECT_LT(dist.settling_s, 2.0) << c.name;
    EXPECT_NEAR(ref.final_value, 1e-3, 1e-5) << c.name;
  }
}

TEST(HinfDia, PrintedWvGainDoesNotReproduceAndGammaOneIsFarFromOptimal) {
  const Magnet g = balanced_magnet(kTableMass, kCurrent);
  // The printed W_v = 5e5/(s + 0.01) (eq. 20) makes γ = 1 infeasible altogether (its γ_opt is
  // about 100× that of the seeds-README weight): the 100× smaller gain is what gives eq. 21.
  const GeneralizedPlant printed = dia_plant(g, 1.0, 5.0e5);
  EXPECT_THROW(hinf_central(printed, 1.0), std::domain_error);
  const HinfBisection bp = hinf_bisect(printed, 1e-2, 1e3, 1e-3);
  std::cout << "W_v = 5e5/(s+0.01): gamma_opt ~ " << bp.gamma << "\n";
  EXPECT_GT(bp.gamma, 1.0);
  // γ = 1 is a design choice, not the optimum: the bisection finds the smallest feasible γ and
  // just below it the failing condition is named.
  const HinfBisection b = hinf_bisect(dia_plant(g), 1e-3, 10.0, 1e-3);
  std::cout << "DIA plant: gamma_opt ~ " << b.gamma << " after " << b.log.size() << " steps\n";
  EXPECT_LT(b.gamma, 1.0);
  try {
    hinf_central(dia_plant(g), 0.99 * b.gamma);
    ADD_FAILURE() << "expected no central controller below the bisection result";
  } catch (const std::domain_error& e) {
    std::cout << "  at 0.99 gamma_opt: " << e.what() << "\n";
  }
}

}  // namespace
}  // namespace maglev::core::design
