#pragma once

#include <Eigen/Dense>

namespace maglev::core::design {

/// The stabilising solution of a continuous algebraic Riccati equation and what it implies.
/// residual is relative: ‖A'X + XA − XGX + Q‖_F / (‖A'X‖_F + ‖XA‖_F + ‖XGX‖_F + ‖Q‖_F) with
/// G = B·R⁻¹·B', i.e. the size of what is left over compared with the terms that had to cancel
/// (0 when all of them vanish). It is invariant to scaling the equation, so it is comparable
/// between badly scaled physical models; about 1e-15 for a well-conditioned problem.
struct CareSolution {
  Eigen::MatrixXd X;                   ///< symmetric, stabilising: A − B·K is Hurwitz
  Eigen::MatrixXd K;                   ///< LQR gain R⁻¹·B'·X, u = −K·x
  Eigen::VectorXcd closed_loop_poles;  ///< eigenvalues of A − B·K
  double residual = 0.0;               ///< relative residual, defined above
};

/// Tolerances of solve_care; the defaults suit double precision on models up to n ≈ 50.
struct CareOptions {
  /// A Hamiltonian eigenvalue λ with |Re λ| ≤ tol·‖H‖_F counts as on the imaginary axis.
  double imaginary_axis_tolerance = 1e-10;
  /// PBH rank tests: σ_min([λI − A, B]) ≤ tol·‖[λI − A, B]‖_F counts as rank deficient.
  double rank_tolerance = 1e-10;
  /// At most this many Newton steps refine the Schur solution (0 disables the refinement).
  int refinement_steps = 4;
};

/// Solves A'X + XA − X·B·R⁻¹·B'·X + Q = 0 for the stabilising X (Laub's method): the n
/// eigenvalues of the Hamiltonian H = [[A, −G], [−Q, −A']] in the open left half plane span an
/// invariant subspace [U11; U21] and X = U21·U11⁻¹, symmetrised. The subspace is read from a
/// complex Schur form H = U·T·U* that is reordered, by swapping adjacent diagonal entries with
/// complex Givens rotations, so that the stable eigenvalues come first (Eigen's Schur forms are
/// unordered); complex arithmetic avoids the 2×2-block swaps of the real form, and X is real up
/// to rounding because the stable set is closed under conjugation. Before that, (A, B) is checked
/// stabilisable and the imaginary-axis modes of A observable through Q (PBH tests), so the usual
/// failures are reported by their cause. Throws std::invalid_argument for bad shapes, non-finite
/// entries, Q not symmetric or R not symmetric positive definite; std::domain_error when there
/// is no stabilising solution: (A, B) not stabilisable, H has eigenvalues on the imaginary axis,
/// U11 singular, or the resulting closed loop not Hurwitz — the message names which. The Schur
/// solution is then refined by Newton steps (CareOptions::refinement_steps), each a Lyapunov
/// equation solved by Bartels–Stewart on a complex Schur form, while they reduce the residual.
CareSolution solve_care(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                        const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                        const CareOptions& options = {});

}  // namespace maglev::core::design
