// Kernels shared by the Riccati solvers (care.cpp, hinf.cpp): reordering a complex Schur form,
// the Lyapunov solve of a Newton step, and the ARE residual. Internal to core/design.
#pragma once

#include <Eigen/Dense>

namespace maglev::core::design::detail {

/// Swaps the adjacent diagonal entries k, k+1 of the upper-triangular T (T = U*·H·U) by one
/// complex Givens rotation, updating U, so a stable eigenvalue can be moved to the front.
void swap_schur_adjacent(Eigen::MatrixXcd& T, Eigen::MatrixXcd& U, Eigen::Index k);

/// Solves Fᵀ·Y + Y·F = W for Hurwitz F (the solution is unique) by Bartels–Stewart on the
/// complex Schur form of F; returns the symmetrised Y.
Eigen::MatrixXd solve_lyapunov(const Eigen::MatrixXd& F, const Eigen::MatrixXd& W);

/// Aᵀ·X + X·A − X·G·X + Q.
Eigen::MatrixXd riccati_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G,
                                 const Eigen::MatrixXd& Q, const Eigen::MatrixXd& X);

}  // namespace maglev::core::design::detail
