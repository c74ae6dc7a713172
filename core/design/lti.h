#pragma once

#include <Eigen/Dense>
#include <complex>

#include "core/linear_model.h"

namespace maglev::core::design {

/// A continuous-time LTI system dx/dt = A·x + B·u, y = C·x + D·u, in deviation variables (the
/// operating point of a core::LinearModel is dropped: design works on deviations). Dynamic-size
/// matrices because models of any order flow through the design code. The constructor checks
/// that the shapes agree (A n×n, B n×m, C p×n, D p×m) and that every entry is finite, and throws
/// std::invalid_argument naming the matrix otherwise, so a malformed model fails at the boundary
/// instead of as an Eigen assertion deep inside a solver. n = 0 (a static gain D) is allowed.
struct StateSpace {
  Eigen::MatrixXd A;
  Eigen::MatrixXd B;
  Eigen::MatrixXd C;
  Eigen::MatrixXd D;

  StateSpace(Eigen::MatrixXd a, Eigen::MatrixXd b, Eigen::MatrixXd c, Eigen::MatrixXd d);
  /// The deviation model of a linearisation.
  explicit StateSpace(const core::LinearModel& model);

  int state_count() const { return static_cast<int>(A.rows()); }
  int input_count() const { return static_cast<int>(B.cols()); }
  int output_count() const { return static_cast<int>(C.rows()); }
};

/// A discrete-time LTI system x[k+1] = Ad·x[k] + Bd·u[k], y[k] = Cd·x[k] + Dd·u[k] with sample
/// time Ts [s]. Same shape checks as StateSpace, plus Ts finite and > 0.
struct DiscreteStateSpace {
  Eigen::MatrixXd Ad;
  Eigen::MatrixXd Bd;
  Eigen::MatrixXd Cd;
  Eigen::MatrixXd Dd;
  double Ts;

  DiscreteStateSpace(Eigen::MatrixXd ad, Eigen::MatrixXd bd, Eigen::MatrixXd cd, Eigen::MatrixXd dd,
                     double ts);

  int state_count() const { return static_cast<int>(Ad.rows()); }
  int input_count() const { return static_cast<int>(Bd.cols()); }
  int output_count() const { return static_cast<int>(Cd.rows()); }
};

/// G(jω) = C·(jωI − A)⁻¹·B + D (p×m), by an LU solve of (jωI − A)·X = B rather than an explicit
/// inverse (cheaper and better conditioned near poles). Throws std::domain_error if jω is a pole
/// (the shifted matrix is singular to working precision).
Eigen::MatrixXcd frequency_response(const StateSpace& sys, double omega_rad_s);

/// G(z) at z = e^{jωTs}: Cd·(zI − Ad)⁻¹·Bd + Dd. ω is in rad/s, so continuous and discrete
/// responses compare at the same physical frequency; it is periodic with period 2π/Ts.
Eigen::MatrixXcd frequency_response(const DiscreteStateSpace& sys, double omega_rad_s);

/// Evaluates C·(sI − A)⁻¹·B + D at an arbitrary complex s (used by both of the above).
Eigen::MatrixXcd transfer_at(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                             const Eigen::MatrixXd& C, const Eigen::MatrixXd& D,
                             std::complex<double> s);

}  // namespace maglev::core::design
