#pragma once

#include <Eigen/Dense>
#include <complex>
#include <vector>

namespace maglev::core::design {

/// Tuning of place(): how long the eigenvector conditioning is improved and what counts as equal
/// or rank deficient.
struct PlaceOptions {
  int max_sweeps = 50;  ///< KNV sweeps over all eigenvectors (0 keeps the initial choice)
  /// Sweeps stop when no eigenvector moves by more than this (2-norm of the change).
  double sweep_tolerance = 1e-12;
  /// Relative tolerance for rank (σ_min ≤ tol·σ_max) and for two poles being the same.
  double tolerance = 1e-10;
};

/// The result of a multi-input pole placement: K with eig(A − B·K) = poles, the eigenvalues of
/// A − B·K as computed afterwards (to check the achieved accuracy), and the 2-norm condition
/// number of the closed-loop eigenvector matrix — the robustness measure KNV minimises: the
/// eigenvalues move by at most about cond·‖ΔA‖ under a perturbation ΔA (Bauer–Fike).
struct PlaceResult {
  Eigen::MatrixXd K;
  Eigen::VectorXcd closed_loop_poles;
  double eigenvector_condition = 0.0;
  int sweeps = 0;
};

/// Robust multi-input pole placement (Kautsky, Nichols & Van Dooren 1985, method 0, in complex
/// arithmetic so that complex-conjugate pairs need no 2×2 real blocks): with B = [U0 U1]·[Z; 0],
/// each closed-loop eigenvector x_j is chosen in S_j = ker U1ᴴ(A − λ_j·I) and rotated, one at a
/// time, towards the direction orthogonal to all the others, which drives the eigenvector matrix
/// X towards orthogonality; then A − B·K = X·Λ·X⁻¹ gives K = −Z⁺·U0ᵀ·(X·Λ·X⁻¹ − A). The vector of
/// a conjugate pole is the conjugate of its partner's, so K is real. A pole may be repeated up
/// to rank(B) times (the multiplicity of an eigenvalue with independent eigenvectors is at most
/// dim S_j = rank B). With one input the eigenvectors are unique and K equals Ackermann's.
/// Throws std::invalid_argument (message names the cause) for bad shapes or non-finite input,
/// the wrong number of poles, poles not closed under conjugation, a pole repeated more often
/// than rank(B), or (A, B) not controllable (PBH test on the eigenvalues of A).
PlaceResult place(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                  const std::vector<std::complex<double>>& poles, const PlaceOptions& options = {});

}  // namespace maglev::core::design
