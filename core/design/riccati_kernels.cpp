#include "core/design/riccati_kernels.h"

#include <cmath>
#include <complex>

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

}  // namespace maglev::core::design::detail
