#include "core/design/hinf.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include "core/design/checks.h"
#include "core/design/riccati_kernels.h"

namespace maglev::core::design {
namespace {

using namespace detail;  // shape, format, relative_sigma_min of checks.h
using Complex = std::complex<double>;
constexpr double kEps = std::numeric_limits<double>::epsilon();

std::string num(double v) {
  std::ostringstream out;
  out.precision(6);
  out << v;
  return out.str();
}

double max_real(const Eigen::MatrixXd& M) {
  return M.size() == 0 ? -std::numeric_limits<double>::infinity()
                       : M.eigenvalues().real().maxCoeff();
}

// Smallest relative σ_min of [λI − A, B] over the modes with Re λ ≥ 0 (1 if there are none), and
// the worst mode: stabilisability of (A, B) by PBH.
std::pair<double, Complex> worst_pbh(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  const Eigen::Index n = A.rows();
  const Eigen::ComplexEigenSolver<Eigen::MatrixXcd> eig(A.cast<Complex>(), false);
  double worst = 1.0;
  Complex where = 0.0;
  for (Eigen::Index j = 0; j < n; ++j) {
    const Complex lambda = eig.eigenvalues()[j];
    if (lambda.real() < 0.0) continue;
    Eigen::MatrixXcd pbh(n, n + B.cols());
    Eigen::MatrixXcd shifted = -A.cast<Complex>();
    shifted.diagonal().array() += lambda;
    pbh << shifted, B.cast<Complex>();
    const double s = relative_sigma_min(pbh);
    if (s < worst) {
      worst = s;
      where = lambda;
    }
  }
  return {worst, where};
}

// Relative smallest singular value σ_min/σ_max of a (possibly rectangular) matrix.
double relative_rank_margin(const Eigen::MatrixXd& M) {
  if (M.size() == 0) return 0.0;
  const Eigen::VectorXd s = Eigen::JacobiSVD<Eigen::MatrixXd>(M).singularValues();
  return s[0] == 0.0 ? 0.0 : s[s.size() - 1] / s[0];
}

void check_shapes(const GeneralizedPlant& p) {
  const Eigen::Index n = p.A.rows();
  const Eigen::Index nw = p.B1.cols(), nu = p.B2.cols(), nz = p.C1.rows(), ny = p.C2.rows();
  auto expect = [](const Eigen::MatrixXd& m, Eigen::Index r, Eigen::Index c, const char* name) {
    if (m.rows() != r || m.cols() != c) {
      throw std::invalid_argument(std::string("hinf: ") + name + " must be " + std::to_string(r) +
                                  "x" + std::to_string(c) + ", got " + shape(m));
    }
    if (!m.allFinite()) {
      throw std::invalid_argument(std::string("hinf: ") + name + " has a non-finite entry");
    }
  };
  if (n == 0 || p.A.cols() != n) {
    throw std::invalid_argument("hinf: A must be square and non-empty, got " + shape(p.A));
  }
  if (nw == 0 || nu == 0 || nz == 0 || ny == 0) {
    throw std::invalid_argument("hinf: w, u, z and y must each have at least one channel");
  }
  expect(p.A, n, n, "A");
  expect(p.B1, n, nw, "B1");
  expect(p.B2, n, nu, "B2");
  expect(p.C1, nz, n, "C1");
  expect(p.C2, ny, n, "C2");
  expect(p.D11, nz, nw, "D11");
  expect(p.D12, nz, nu, "D12");
  expect(p.D21, ny, nw, "D21");
  expect(p.D22, ny, nu, "D22");
}

}  // namespace

Eigen::MatrixXd solve_are_stabilising(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G,
                                      const Eigen::MatrixXd& Q, double tolerance) {
  const Eigen::Index n = A.rows();
  if (n == 0 || A.cols() != n || G.rows() != n || G.cols() != n || Q.rows() != n || Q.cols() != n) {
    throw std::invalid_argument("solve_are_stabilising: A, G, Q must be n x n, got " + shape(A) +
                                ", " + shape(G) + ", " + shape(Q));
  }
  if (!A.allFinite() || !G.allFinite() || !Q.allFinite()) {
    throw std::invalid_argument("solve_are_stabilising: A, G and Q must be finite");
  }
  if ((G - G.transpose()).norm() > 100 * kEps * G.norm() ||
      (Q - Q.transpose()).norm() > 100 * kEps * Q.norm()) {
    throw std::invalid_argument("solve_are_stabilising: G and Q must be symmetric");
  }
  // X = α·X̃ with α = √(‖Q‖/‖G‖) balances the two constant blocks of the Hamiltonian: the H∞
  // equations of physical models mix ‖G‖ ~ 1e15 with ‖Q‖ ~ 1e-4, and an imaginary-axis test
  // relative to ‖H‖ would otherwise swallow every eigenvalue of interest.
  const double g_norm = G.norm(), q_norm = Q.norm();
  const double alpha = (g_norm > 0.0 && q_norm > 0.0) ? std::sqrt(q_norm / g_norm) : 1.0;
  const Eigen::MatrixXd Gs = alpha * G;
  const Eigen::MatrixXd Qs = Q / alpha;
  const Eigen::MatrixXd X =
      detail::stable_subspace_solution(A, Gs, Qs, tolerance, 6, "solve_are_stabilising");
  const Eigen::MatrixXd F = A - Gs * X;
  const double worst = max_real(F);
  if (!(worst < 0.0)) {
    throw std::domain_error("solve_are_stabilising: A - G*X is not Hurwitz (max Re = " +
                            num(worst) + "): no stabilising solution to working precision");
  }
  return alpha * X;
}

HinfResult hinf_central(const GeneralizedPlant& plant, double gamma, const HinfOptions& options) {
  check_shapes(plant);
  if (!std::isfinite(gamma) || gamma <= 0.0) {
    throw std::invalid_argument("hinf_central: gamma must be finite and > 0, got " + num(gamma));
  }
  const GeneralizedPlant& p = plant;
  const Eigen::Index n = p.A.rows();
  if (p.D11.norm() != 0.0) {
    throw std::invalid_argument(
        "hinf_central: D11 must be 0 (the eq. 8 central controller assumes it; loop-shift a "
        "nonzero D11 away first)");
  }
  if (options.dia_weight_N) {
    const Eigen::MatrixXd& N = *options.dia_weight_N;
    if (N.rows() != n || N.cols() != n || !N.allFinite() ||
        (N - N.transpose()).norm() > 100 * kEps * N.norm() ||
        Eigen::LLT<Eigen::MatrixXd>(N).info() != Eigen::Success) {
      throw std::invalid_argument("hinf_central: N must be " + std::to_string(n) + "x" +
                                  std::to_string(n) + " symmetric positive definite");
    }
  }
  const double tol = options.tolerance;
  const double g2 = 1.0 / (gamma * gamma);
  HinfResult r;
  r.gamma = gamma;

  // Plant assumptions: a stabilising controller exists at all only if the unstable modes are
  // controllable from u and observable from y.
  {
    const auto [sc, wc] = worst_pbh(p.A, p.B2);
    const auto [so, wo] = worst_pbh(p.A.transpose(), p.C2.transpose());
    r.stabilisable_detectable.value = std::min(sc, so);
    r.stabilisable_detectable.passed = sc > tol && so > tol;
    r.stabilisable_detectable.message =
        !(sc > tol) ? "(A, B2) not stabilisable: mode " + format(wc) + " uncontrollable (rel. " +
                          "sigma_min " + num(sc) + ")"
        : !(so > tol)
            ? "(C2, A) not detectable: mode " + format(wo) + " unobservable (rel. sigma_min " +
                  num(so) + ")"
            : "(A, B2) stabilisable and (C2, A) detectable (smallest rel. PBH sigma_min " +
                  num(std::min(sc, so)) + ")";
    if (!r.stabilisable_detectable.passed) {
      throw std::domain_error("hinf_central: " + r.stabilisable_detectable.message);
    }
  }
  // D12 full column rank and D21 full row rank make the two normalisations invertible: every
  // input is penalised in z and every measurement carries noise.
  {
    const double s12 = p.D12.rows() >= p.D12.cols() ? relative_rank_margin(p.D12) : 0.0;
    const double s21 = p.D21.cols() >= p.D21.rows() ? relative_rank_margin(p.D21) : 0.0;
    r.rank_conditions.value = std::min(s12, s21);
    r.rank_conditions.passed = s12 > tol && s21 > tol;
    r.rank_conditions.message =
        !(s12 > tol) ? "D12 does not have full column rank (sigma_min/sigma_max " + num(s12) +
                           "): some input is free in z"
        : !(s21 > tol) ? "D21 does not have full row rank (sigma_min/sigma_max " + num(s21) +
                             "): some measurement is noise-free"
                       : "D12 full column rank, D21 full row rank, D11 = 0 (smaller "
                         "sigma_min/sigma_max " +
                             num(std::min(s12, s21)) + ")";
    if (!r.rank_conditions.passed)
      throw std::domain_error("hinf_central: " + r.rank_conditions.message);
  }

  const Eigen::MatrixXd R1 = p.D12.transpose() * p.D12;
  const Eigen::MatrixXd R2 = p.D21 * p.D21.transpose();
  const Eigen::LLT<Eigen::MatrixXd> R1c(R1), R2c(R2);
  const Eigen::MatrixXd Inz = Eigen::MatrixXd::Identity(p.C1.rows(), p.C1.rows());
  const Eigen::MatrixXd Inw = Eigen::MatrixXd::Identity(p.B1.cols(), p.B1.cols());

  // (A1), paper eq. 4 with γ: X·Ax + Axᵀ·X − X·(B2R1⁻¹B2ᵀ − γ⁻²B1B1ᵀ)·X + C1ᵀ(I − D12R1⁻¹D12ᵀ)C1 =
  // 0.
  const Eigen::MatrixXd Ax = p.A - p.B2 * R1c.solve(p.D12.transpose() * p.C1);
  Eigen::MatrixXd Gx = p.B2 * R1c.solve(p.B2.transpose()) - g2 * p.B1 * p.B1.transpose();
  Gx = 0.5 * (Gx + Gx.transpose());
  Eigen::MatrixXd Qx = p.C1.transpose() * (Inz - p.D12 * R1c.solve(p.D12.transpose())) * p.C1;
  Qx = 0.5 * (Qx + Qx.transpose());
  // (A2), paper eq. 6 with γ, the dual: Ay·Y + Y·Ayᵀ − Y(C2ᵀR2⁻¹C2 − γ⁻²C1ᵀC1)Y + B1(I −
  // D21ᵀR2⁻¹D21)B1ᵀ.
  const Eigen::MatrixXd Ay = p.A - p.B1 * p.D21.transpose() * R2c.solve(p.C2);
  Eigen::MatrixXd Gy = p.C2.transpose() * R2c.solve(p.C2) - g2 * p.C1.transpose() * p.C1;
  Gy = 0.5 * (Gy + Gy.transpose());
  Eigen::MatrixXd Wq = p.B1 * (Inw - p.D21.transpose() * R2c.solve(p.D21)) * p.B1.transpose();
  Wq = 0.5 * (Wq + Wq.transpose());

  auto solve_one = [&](const Eigen::MatrixXd& a, const Eigen::MatrixXd& g, const Eigen::MatrixXd& q,
                       HinfCondition& cond, const char* label) {
    Eigen::MatrixXd sol;
    try {
      sol = solve_are_stabilising(a, g, q, tol);
    } catch (const std::domain_error& e) {
      cond.value = std::numeric_limits<double>::quiet_NaN();
      cond.passed = false;
      cond.message = std::string(label) + " has no stabilising solution at gamma = " + num(gamma) +
                     ": " + e.what();
      throw std::domain_error("hinf_central: " + cond.message);
    }
    const double lmin = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(sol).eigenvalues()[0];
    const double scale = std::max(sol.norm(), std::numeric_limits<double>::min());
    cond.value = lmin;
    cond.passed = lmin >= -1e3 * tol * scale;
    cond.message = std::string(label) + " stabilising, lambda_min = " + num(lmin) +
                   (cond.passed ? " >= 0" : " < 0: gamma is below the optimum");
    if (!cond.passed) throw std::domain_error("hinf_central: " + cond.message);
    return sol;
  };
  r.X = solve_one(Ax, Gx, Qx, r.a1_x_riccati, "(A1) X_inf Riccati (eq. 4)");
  r.Y = solve_one(Ay.transpose(), Gy, Wq, r.a2_y_riccati, "(A2) Y_inf Riccati (eq. 6)");

  // (A3) ρ(X·Y) < γ²: the coupling condition; I − γ⁻²·Y·X is then invertible.
  const Eigen::MatrixXd YX = r.Y * r.X;
  r.spectral_radius_XY = YX.eigenvalues().cwiseAbs().maxCoeff();
  r.a3_coupling.value = r.spectral_radius_XY;
  r.a3_coupling.passed = r.spectral_radius_XY < gamma * gamma;
  r.a3_coupling.message = "(A3) rho(X_inf Y_inf) = " + num(r.spectral_radius_XY) +
                          (r.a3_coupling.passed ? " < " : " >= ") +
                          "gamma^2 = " + num(gamma * gamma);
  if (!r.a3_coupling.passed) throw std::domain_error("hinf_central: " + r.a3_coupling.message);

  // Central controller, paper eq. 8 with γ:
  //   u = F·L·ζ, F = −R1⁻¹(B2ᵀX + D12ᵀC1), L = (I − γ⁻²YX)⁻¹,
  //   dζ/dt = Aζ + B2u + γ⁻²YC1ᵀ(C1ζ + D12u) + H(y − C2ζ), H = (YC2ᵀ + B1D21ᵀ)R2⁻¹.
  // ζ = (I − γ⁻²YX)·x̂ turns it into the DGKF observer form; this one needs no inverse in Ak.
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  const Eigen::MatrixXd F = -R1c.solve(p.B2.transpose() * r.X + p.D12.transpose() * p.C1);
  const Eigen::MatrixXd L = (I - g2 * YX).partialPivLu().solve(I);
  const Eigen::MatrixXd Hk =
      R2c.solve((r.Y * p.C2.transpose() + p.B1 * p.D21.transpose()).transpose()).transpose();
  r.Ck = F * L;
  r.Bk = Hk;
  r.Ak = p.A + g2 * r.Y * p.C1.transpose() * p.C1 - Hk * p.C2 +
         (p.B2 + g2 * r.Y * p.C1.transpose() * p.D12) * r.Ck;
  // The synthesis saw y0 = y − D22·u; feeding that back inside the controller makes it act on the
  // real y.
  r.Ak -= r.Bk * p.D22 * r.Ck;
  r.Dk = Eigen::MatrixXd::Zero(p.B2.cols(), p.C2.rows());

  // Interconnection [x; ζ] with u = Ck·ζ (Dk = 0) and y = C2·x + D22·u.
  const Eigen::Index nk = r.Ak.rows();
  Eigen::MatrixXd Acl(n + nk, n + nk);
  Acl << p.A, p.B2 * r.Ck, r.Bk * p.C2, r.Ak + r.Bk * p.D22 * r.Ck;
  r.closed_loop_poles = Acl.eigenvalues();
  const double worst = r.closed_loop_poles.real().maxCoeff();
  if (!(worst < 0.0)) {
    throw std::domain_error(
        "hinf_central: (A1)-(A3) hold but the closed loop is not Hurwitz (max Re " + num(worst) +
        "): the Riccati solutions are too ill-conditioned");
  }

  // (A4), paper eq. 9: Q is the maximal solution of Q·Â + Âᵀ·Q − Q·B̂ᵀB̂·Q = 0 with
  // Â = Ay + Wq·Y⁻¹ and B̂ = B1ᵀ − D21ᵀR2⁻¹(C2Y + D21B1ᵀ)·L; the central controller attenuates
  // the initial state with weight N iff Q + N⁻¹ − Y⁻¹ > 0. For γ ≠ 1 this is the condition for z/γ.
  {
    HinfCondition& c4 = r.a4_dia;
    const Eigen::LLT<Eigen::MatrixXd> Yc(r.Y);
    if (Yc.info() != Eigen::Success) {
      c4.value = std::numeric_limits<double>::quiet_NaN();
      c4.passed = false;
      c4.message = "(A4) Y_inf is not positive definite, so Y_inf^-1 in (A4) does not exist";
    } else {
      const Eigen::MatrixXd Yinv = Yc.solve(I);
      const Eigen::MatrixXd Ahat = Ay + Wq * Yinv;
      const Eigen::MatrixXd Bhat =
          p.B1.transpose() -
          p.D21.transpose() * R2c.solve(p.C2 * r.Y + p.D21 * p.B1.transpose()) * L;
      Eigen::MatrixXd Ghat = Bhat.transpose() * Bhat;
      Ghat = 0.5 * (Ghat + Ghat.transpose());
      Eigen::MatrixXd Qm;
      bool ok = true;
      try {
        Qm = solve_are_stabilising(Ahat, Ghat, Eigen::MatrixXd::Zero(n, n), tol);
      } catch (const std::domain_error& e) {
        ok = false;
        c4.value = std::numeric_limits<double>::quiet_NaN();
        c4.passed = false;
        c4.message = std::string("(A4) eq. 9 has no maximal (stabilising) solution: ") + e.what();
      }
      if (ok) {
        const Eigen::MatrixXd D = Yinv - Qm;  // (A4) ⇔ N⁻¹ > Y⁻¹ − Q
        if (options.dia_weight_N) {
          Eigen::MatrixXd M4 = Qm + options.dia_weight_N->llt().solve(I) - Yinv;
          M4 = 0.5 * (M4 + M4.transpose());
          c4.value = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M4).eigenvalues()[0];
          c4.passed = c4.value > 0.0;
          c4.message = "(A4) lambda_min(Q + N^-1 - Y^-1) = " + num(c4.value) +
                       (c4.passed ? " > 0: the central controller is a DIA controller"
                                  : " <= 0: not a DIA controller for this N");
        } else {
          const double lmax =
              Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (D + D.transpose()))
                  .eigenvalues()[n - 1];
          c4.value = lmax > 0.0 ? 1.0 / lmax : std::numeric_limits<double>::infinity();
          c4.passed = true;
          c4.message = "(A4) no N given: DIA for every N = nu*I with nu < " + num(c4.value);
        }
      }
    }
  }
  return r;
}

HinfBisection hinf_bisect(const GeneralizedPlant& plant, double gamma_low, double gamma_high,
                          double rel_tol, const HinfOptions& options) {
  if (!(gamma_low > 0.0) || !(gamma_high > gamma_low) || !std::isfinite(gamma_high)) {
    throw std::invalid_argument("hinf_bisect: need 0 < gamma_low < gamma_high < inf, got " +
                                num(gamma_low) + ", " + num(gamma_high));
  }
  if (!(rel_tol > 0.0) || !(rel_tol < 1.0)) {
    throw std::invalid_argument("hinf_bisect: rel_tol must be in (0, 1), got " + num(rel_tol));
  }
  HinfBisection out;
  auto attempt = [&](double g) -> bool {
    try {
      HinfResult res = hinf_central(plant, g, options);
      out.log.push_back({g, true, "feasible"});
      out.gamma = g;
      out.result = std::move(res);
      return true;
    } catch (const std::domain_error& e) {
      out.log.push_back({g, false, e.what()});
      return false;
    }
  };
  if (!attempt(gamma_high)) {
    throw std::domain_error("hinf_bisect: gamma_high = " + num(gamma_high) +
                            " is infeasible: " + out.log.back().message);
  }
  if (attempt(gamma_low)) return out;
  double lo = gamma_low, hi = gamma_high;
  while (hi - lo > rel_tol * hi) {
    const double mid = std::sqrt(lo * hi);
    if (attempt(mid)) {
      hi = mid;
    } else {
      lo = mid;
    }
  }
  return out;
}

}  // namespace maglev::core::design
