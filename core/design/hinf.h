#pragma once

#include <Eigen/Dense>
#include <optional>
#include <string>
#include <vector>

namespace maglev::core::design {

/// The generalized plant of H∞ synthesis, in deviation variables:
///   dx/dt = A·x + B1·w + B2·u,   z = C1·x + D11·w + D12·u,   y = C2·x + D21·w + D22·u,
/// with w the exogenous inputs (disturbances, noise), u the control input, z the performance
/// outputs and y the measurements. Plain matrices so that tools can fill it from JSON; shapes are
/// checked by the functions that take it (std::invalid_argument names the offending matrix).
struct GeneralizedPlant {
  Eigen::MatrixXd A, B1, B2, C1, C2, D11, D12, D21, D22;
};

/// One checked condition of the synthesis: what was measured, whether it passed and why, so that
/// a failed design says which assumption broke and by how much instead of only "infeasible".
struct HinfCondition {
  double value = 0.0;   ///< the measured number; its meaning is in `message`
  bool passed = false;  ///< the condition holds
  std::string message;  ///< human-readable: what was tested, the value, the verdict
};

/// Options of hinf_central. dia_weight_N is the paper's initial-state weight N (n×n, symmetric
/// positive definite) for condition (A4); without it (A4) reports the largest scalar N = ν·I for
/// which the central controller is a DIA controller.
struct HinfOptions {
  std::optional<Eigen::MatrixXd> dia_weight_N;
  /// Eigenvalues with |Re λ| ≤ tol·‖H‖ count as on the imaginary axis (Hamiltonians) and
  /// σ_min ≤ tol·σ_max counts as rank deficient (D12, D21, PBH tests).
  double tolerance = 1e-10;
};

/// The central H∞ controller at one γ and everything checked on the way. The controller acts in
/// positive feedback, u = +K·y (the paper's eq. 2 convention):
///   dζ/dt = Ak·ζ + Bk·y,   u = Ck·ζ + Dk·y.
/// X (the paper's M) and Y (the paper's P) are the stabilising solutions of the two H∞ Riccati
/// equations (paper eqs. 4 and 6 with B1·B1ᵀ and C1ᵀ·C1 scaled by γ⁻²). The conditions are the
/// standing plant assumptions and the paper's (A1)–(A4):
///   stabilisable_detectable  (A, B2) stabilisable and (C2, A) detectable (PBH, value = the
///                            smallest relative σ_min over the unstable modes),
///   rank_conditions          D12 full column rank and D21 full row rank (value = the smaller
///                            relative σ_min), D11 = 0,
///   a1_x_riccati             (A1) X∞ exists, stabilises, X∞ ≥ 0 (value = λ_min(X∞)),
///   a2_y_riccati             (A2) Y∞ likewise (value = λ_min(Y∞)),
///   a3_coupling              (A3) ρ(X∞·Y∞) < γ² (value = ρ(X∞·Y∞)),
///   a4_dia                   (A4) Q + N⁻¹ − Y∞⁻¹ > 0 with Q the maximal solution of eq. 9
///                            (value = λ_min of that matrix, or the largest admissible ν).
/// closed_loop_poles are the eigenvalues of the plant–controller interconnection (n + n_k).
struct HinfResult {
  double gamma = 0.0;
  Eigen::MatrixXd Ak, Bk, Ck, Dk;
  Eigen::MatrixXd X, Y;
  Eigen::VectorXcd closed_loop_poles;
  double spectral_radius_XY = 0.0;  ///< ρ(X∞·Y∞), the (A3) value
  HinfCondition stabilisable_detectable, rank_conditions, a1_x_riccati, a2_y_riccati, a3_coupling,
      a4_dia;
};

/// Central (DGKF / Glover–Doyle) H∞ controller for ‖T_zw‖∞ < γ, in the form of the paper's
/// eq. 8 (general D12, D21, normalised through (D12ᵀD12)⁻¹ and (D21·D21ᵀ)⁻¹; D11 must be 0; a
/// nonzero D22 is removed by the loop shift u = K·(y − D22·u)). Throws std::invalid_argument for
/// bad shapes, non-finite entries, γ ≤ 0, D11 ≠ 0 or a non-SPD N; std::domain_error when no
/// γ-suboptimal central controller exists — the message names the failed condition (plant
/// assumptions, (A1), (A2) or (A3)) and its value. (A4) only qualifies the controller as DIA and
/// never throws.
HinfResult hinf_central(const GeneralizedPlant& plant, double gamma,
                        const HinfOptions& options = {});

/// One step of the γ bisection: the γ tried, whether a central controller exists there and, if
/// not, the reason (the domain_error message).
struct HinfIteration {
  double gamma = 0.0;
  bool feasible = false;
  std::string message;
};

/// The smallest feasible γ found by bisection, its controller, and every step.
struct HinfBisection {
  double gamma = 0.0;
  HinfResult result;
  std::vector<HinfIteration> log;
};

/// Bisection on γ in [gamma_low, gamma_high] (geometric midpoints, so wide brackets converge in
/// few steps) until (high − low) ≤ rel_tol·high; returns the lowest feasible γ tried. Throws
/// std::invalid_argument for a bad bracket or rel_tol, std::domain_error if gamma_high itself is
/// infeasible (its message is passed on).
HinfBisection hinf_bisect(const GeneralizedPlant& plant, double gamma_low, double gamma_high,
                          double rel_tol = 1e-3, const HinfOptions& options = {});

/// Stabilising solution of a general algebraic Riccati equation Aᵀ·X + X·A − X·G·X + Q = 0 with
/// G and Q symmetric but not necessarily semidefinite (the H∞ equations have G = B2·R⁻¹·B2ᵀ −
/// γ⁻²·B1·B1ᵀ), which solve_care (G = B·R⁻¹·Bᵀ ≥ 0) cannot take: the stable invariant subspace
/// of H = [[A, −G], [−Q, −Aᵀ]] from an ordered complex Schur form, then Newton refinement.
/// Throws std::invalid_argument on bad shapes or asymmetric G/Q, std::domain_error (with the
/// reason) if H has imaginary-axis eigenvalues, U11 is singular or A − G·X is not Hurwitz.
Eigen::MatrixXd solve_are_stabilising(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G,
                                      const Eigen::MatrixXd& Q, double tolerance = 1e-10);

}  // namespace maglev::core::design
