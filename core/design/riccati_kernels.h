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

/// The stabilising solution X of Aᵀ·X + X·A − X·G·X + Q = 0 (G, Q symmetric, G of any sign) from
/// the stable invariant subspace of the Hamiltonian [A, −G; −Q, −Aᵀ], by its complex Schur form
/// reordered stable-first, then up to `refinement_steps` Newton steps, each kept only while it
/// lowers the residual and A − G·X stays Hurwitz. Throws std::domain_error, prefixed with
/// `caller`, for an eigenvalue within `axis_tolerance`·‖H‖ of the imaginary axis, a wrong count
/// of stable eigenvalues or a singular U11: cases without a stabilising solution.
Eigen::MatrixXd stable_subspace_solution(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G,
                                         const Eigen::MatrixXd& Q, double axis_tolerance,
                                         int refinement_steps, const char* caller);

}  // namespace maglev::core::design::detail
