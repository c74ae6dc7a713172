#include "core/design/care.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <stdexcept>
#include <string>

#include "core/design/checks.h"
#include "core/design/riccati_kernels.h"

namespace maglev::core::design {
namespace {

using namespace detail;  // shape, format, relative_sigma_min of checks.h
using Complex = std::complex<double>;
constexpr double kEps = Eigen::NumTraits<double>::epsilon();

void validate(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
              const Eigen::MatrixXd& R) {
  const Eigen::Index n = A.rows();
  if (n == 0 || A.cols() != n) {
    throw std::invalid_argument("solve_care: A must be square and non-empty, got " + shape(A));
  }
  if (B.rows() != n || B.cols() == 0) {
    throw std::invalid_argument("solve_care: B must be " + std::to_string(n) + "xm, m >= 1, got " +
                                shape(B));
  }
  if (Q.rows() != n || Q.cols() != n) {
    throw std::invalid_argument("solve_care: Q must be " + std::to_string(n) + "x" +
                                std::to_string(n) + ", got " + shape(Q));
  }
  if (R.rows() != B.cols() || R.cols() != B.cols()) {
    throw std::invalid_argument("solve_care: R must be " + std::to_string(B.cols()) + "x" +
                                std::to_string(B.cols()) + ", got " + shape(R));
  }
  if (!A.allFinite() || !B.allFinite() || !Q.allFinite() || !R.allFinite()) {
    throw std::invalid_argument("solve_care: A, B, Q and R must be finite");
  }
  if ((Q - Q.transpose()).norm() > 100 * kEps * Q.norm()) {
    throw std::invalid_argument("solve_care: Q must be symmetric");
  }
  if ((R - R.transpose()).norm() > 100 * kEps * R.norm()) {
    throw std::invalid_argument("solve_care: R must be symmetric");
  }
}

// PBH tests on the eigenvalues of A: every mode with Re λ ≥ 0 must be controllable (else no
// feedback can stabilise it), and every mode on the imaginary axis must be observable through Q
// (an unobservable one, A·v = λ·v with Q·v = 0, is also an eigenvalue of H: H·[v; 0] = λ·[v; 0]).
void check_modes(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                 const CareOptions& options) {
  const Eigen::Index n = A.rows();
  const Eigen::ComplexEigenSolver<Eigen::MatrixXcd> eig(A.cast<Complex>(), false);
  const double axis = options.imaginary_axis_tolerance * std::max(1.0, A.norm());
  for (Eigen::Index j = 0; j < n; ++j) {
    const Complex lambda = eig.eigenvalues()[j];
    if (lambda.real() < -axis) continue;
    Eigen::MatrixXcd shifted = -A.cast<Complex>();
    shifted.diagonal().array() += lambda;
    Eigen::MatrixXcd pbh_c(n, n + B.cols());
    pbh_c << shifted, B.cast<Complex>();
    if (relative_sigma_min(pbh_c) <= options.rank_tolerance) {
      throw std::domain_error("solve_care: (A, B) is not stabilisable: the mode at " +
                              format(lambda) +
                              " is not in the left half plane and is "
                              "uncontrollable from B, so no stabilising solution exists");
    }
    if (lambda.real() > axis) continue;
    Eigen::MatrixXcd pbh_o(2 * n, n);
    pbh_o << shifted, Q.cast<Complex>();
    if (relative_sigma_min(pbh_o) <= options.rank_tolerance) {
      throw std::domain_error(
          "solve_care: the Hamiltonian has an eigenvalue on the imaginary "
          "axis: the mode of A at " +
          format(lambda) + " is unobservable through Q, so no stabilising solution exists");
    }
  }
}

}  // namespace

CareSolution solve_care(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                        const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                        const CareOptions& options) {
  validate(A, B, Q, R);
  const Eigen::LLT<Eigen::MatrixXd> r_chol(R);
  if (r_chol.info() != Eigen::Success || r_chol.matrixL().toDenseMatrix().diagonal().minCoeff() <=
                                             std::sqrt(kEps) * std::sqrt(R.norm())) {
    throw std::invalid_argument("solve_care: R must be symmetric positive definite");
  }
  check_modes(A, B, Q, options);

  // G = B·R⁻¹·B' = (L⁻¹B')'·(L⁻¹B'), symmetric by construction.
  const Eigen::MatrixXd LinvBt = r_chol.matrixL().solve(B.transpose());
  const Eigen::MatrixXd G = LinvBt.transpose() * LinvBt;
  CareSolution solution;
  solution.X = detail::stable_subspace_solution(A, G, Q, options.imaginary_axis_tolerance,
                                                options.refinement_steps, "solve_care");
  solution.K = r_chol.solve(B.transpose() * solution.X);
  solution.closed_loop_poles = (A - B * solution.K).eigenvalues();
  for (const Complex p : solution.closed_loop_poles) {
    if (!(p.real() < 0.0)) {
      throw std::domain_error("solve_care: the solution does not stabilise: closed-loop pole at " +
                              format(p));
    }
  }
  // ‖A'X‖_F = ‖XA‖_F since X is symmetric: the scale is the size of the terms that cancel.
  const double scale =
      2.0 * (solution.X * A).norm() + (solution.X * G * solution.X).norm() + Q.norm();
  solution.residual =
      scale == 0.0 ? 0.0 : detail::riccati_residual(A, G, Q, solution.X).norm() / scale;
  return solution;
}

}  // namespace maglev::core::design
