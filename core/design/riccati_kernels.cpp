#include "core/design/riccati_kernels.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <complex>
#include <stdexcept>
#include <string>

#include "core/design/checks.h"

namespace maglev::core::design::detail {

using Complex = std::complex<double>;

// Swaps the adjacent diagonal entries k, k+1 of the upper-triangular T (T = U*·H·U): the unit
// eigenvector v of the 2×2 block for T(k+1,k+1) becomes the first column of a unitary rotation G,
// so (G*·T·G)(k,k) = T(k+1,k+1) and (G*·T·G)(k+1,k) = 0.
void swap_schur_adjacent(Eigen::MatrixXcd& T, Eigen::MatrixXcd& U, Eigen::Index k) {
  const Complex a = T(k, k);
  const Complex b = T(k + 1, k + 1);
  const Complex t = T(k, k + 1);
  const double r = std::hypot(std::abs(t), std::abs(b - a));
  if (r == 0.0) return;  // equal eigenvalues and no coupling: nothing to do
  const Complex c1 = t / r;
  const Complex c2 = (b - a) / r;
  Eigen::Matrix2cd G;
  G << c1, -std::conj(c2), c2, std::conj(c1);
  T.middleRows(k, 2) = G.adjoint() * T.middleRows(k, 2);
  T.middleCols(k, 2) = T.middleCols(k, 2) * G;
  U.middleCols(k, 2) = U.middleCols(k, 2) * G;
  T(k + 1, k) = 0.0;
  T(k, k) = b;
  T(k + 1, k + 1) = a;
}

// Solves the Lyapunov equation Fᵀ·Y + Y·F = W (F Hurwitz, so the solution is unique) by
// Bartels–Stewart on the complex Schur form F = V·S·V*: with Z = V*·Y·V, S*·Z + Z·S = V*·W·V is
// solved column by column, each a lower-triangular system (S* + S(j,j)·I)·z_j = … .
Eigen::MatrixXd solve_lyapunov(const Eigen::MatrixXd& F, const Eigen::MatrixXd& W) {
  const Eigen::Index n = F.rows();
  const Eigen::ComplexSchur<Eigen::MatrixXcd> schur(F.cast<Complex>());
  const Eigen::MatrixXcd& S = schur.matrixT();
  const Eigen::MatrixXcd& V = schur.matrixU();
  const Eigen::MatrixXcd rhs = V.adjoint() * W.cast<Complex>() * V;
  const Eigen::MatrixXcd Sh = S.adjoint();
  Eigen::MatrixXcd Z(n, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    Eigen::VectorXcd f = rhs.col(j);
    for (Eigen::Index k = 0; k < j; ++k) f -= S(k, j) * Z.col(k);
    Eigen::MatrixXcd lower = Sh;
    lower.diagonal().array() += S(j, j);
    Z.col(j) = lower.triangularView<Eigen::Lower>().solve(f);
  }
  const Eigen::MatrixXd Y = (V * Z * V.adjoint()).real();
  return 0.5 * (Y + Y.transpose());
}

Eigen::MatrixXd riccati_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G,
                                 const Eigen::MatrixXd& Q, const Eigen::MatrixXd& X) {
  const Eigen::MatrixXd XA = X * A;
  return XA.transpose() + XA - X * G * X + Q;
}

Eigen::MatrixXd stable_subspace_solution(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G,
                                         const Eigen::MatrixXd& Q, double axis_tolerance,
                                         int refinement_steps, const char* caller) {
  const std::string who(caller);
  const Eigen::Index n = A.rows();
  Eigen::MatrixXd H(2 * n, 2 * n);
  H << A, -G, -Q, -A.transpose();
  const Eigen::ComplexSchur<Eigen::MatrixXcd> schur(H.cast<Complex>());
  if (schur.info() != Eigen::Success) {
    throw std::domain_error(who + ": the Schur decomposition of the Hamiltonian failed");
  }
  Eigen::MatrixXcd T = schur.matrixT();
  Eigen::MatrixXcd U = schur.matrixU();
  const double axis = axis_tolerance * H.norm();
  Eigen::Index stable = 0;
  for (Eigen::Index j = 0; j < 2 * n; ++j) {
    if (std::abs(T(j, j).real()) <= axis) {
      throw std::domain_error(who + ": the Hamiltonian has an eigenvalue on the imaginary axis (" +
                              format(T(j, j)) + "), so no stabilising solution exists");
    }
    if (T(j, j).real() < 0.0) {
      // Bubble the stable eigenvalue up to the end of the stable block.
      for (Eigen::Index k = j - 1; k >= stable; --k) swap_schur_adjacent(T, U, k);
      ++stable;
    }
  }
  if (stable != n) {
    throw std::domain_error(who + ": the Hamiltonian has " + std::to_string(stable) +
                            " stable eigenvalues instead of " + std::to_string(n));
  }
  const Eigen::MatrixXcd U11 = U.topLeftCorner(n, n);
  const Eigen::MatrixXcd U21 = U.bottomLeftCorner(n, n);
  const Eigen::PartialPivLU<Eigen::MatrixXcd> u11_lu(U11.transpose());
  const double rcond = u11_lu.rcond();
  if (!(rcond > static_cast<double>(n) * Eigen::NumTraits<double>::epsilon())) {
    throw std::domain_error(who + ": U11 of the stable invariant subspace is singular (rcond " +
                            std::to_string(rcond) + "): no stabilising solution exists");
  }
  // X·U11 = U21  ⇔  U11ᵀ·Xᵀ = U21ᵀ.
  const Eigen::MatrixXd X_raw = u11_lu.solve(U21.transpose()).transpose().real();
  Eigen::MatrixXd X = 0.5 * (X_raw + X_raw.transpose());
  // The Schur vectors are backward stable, but X = U21·U11⁻¹ loses what U11's conditioning costs
  // (random n = 20 problems reach residuals of 1e-7). Newton's method on the Riccati equation,
  // (A − G·X)'·Δ + Δ·(A − G·X) = −Res(X), converges quadratically from there; the Lyapunov
  // equation is uniquely solvable only while A − G·X is Hurwitz.
  double residual_norm = riccati_residual(A, G, Q, X).norm();
  for (int step = 0; step < refinement_steps && residual_norm > 0.0; ++step) {
    const Eigen::MatrixXd closed_loop = A - G * X;
    if (!(closed_loop.eigenvalues().real().maxCoeff() < 0.0)) break;
    const Eigen::MatrixXd candidate =
        X + solve_lyapunov(closed_loop, -riccati_residual(A, G, Q, X));
    const double candidate_norm = riccati_residual(A, G, Q, candidate).norm();
    if (!(candidate_norm < residual_norm)) break;
    X = candidate;
    residual_norm = candidate_norm;
  }
  return X;
}

}  // namespace maglev::core::design::detail
