#include "core/design/lti.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "core/design/checks.h"

namespace maglev::core::design {
namespace {

using detail::shape;

void check_realisation(const char* who, const char* names[4], const Eigen::MatrixXd& a,
                       const Eigen::MatrixXd& b, const Eigen::MatrixXd& c,
                       const Eigen::MatrixXd& d) {
  const std::string prefix = std::string(who) + ": ";
  if (a.rows() != a.cols()) {
    throw std::invalid_argument(prefix + names[0] + " must be square, got " + shape(a));
  }
  const Eigen::Index n = a.rows();
  if (b.rows() != n) {
    throw std::invalid_argument(prefix + names[1] + " must have " + std::to_string(n) +
                                " rows (the state count), got " + shape(b));
  }
  if (c.cols() != n) {
    throw std::invalid_argument(prefix + names[2] + " must have " + std::to_string(n) +
                                " columns (the state count), got " + shape(c));
  }
  if (d.rows() != c.rows() || d.cols() != b.cols()) {
    throw std::invalid_argument(prefix + names[3] + " must be " + std::to_string(c.rows()) + "x" +
                                std::to_string(b.cols()) + " (outputs x inputs), got " + shape(d));
  }
  const Eigen::MatrixXd* all[4] = {&a, &b, &c, &d};
  for (int k = 0; k < 4; ++k) {
    if (!all[k]->allFinite()) {
      throw std::invalid_argument(prefix + names[k] + " has a non-finite entry");
    }
  }
}

}  // namespace

StateSpace::StateSpace(Eigen::MatrixXd a, Eigen::MatrixXd b, Eigen::MatrixXd c, Eigen::MatrixXd d)
    : A(std::move(a)), B(std::move(b)), C(std::move(c)), D(std::move(d)) {
  const char* names[4] = {"A", "B", "C", "D"};
  check_realisation("StateSpace", names, A, B, C, D);
}

StateSpace::StateSpace(const core::LinearModel& model)
    : StateSpace(model.A, model.B, model.C, model.D) {}

DiscreteStateSpace::DiscreteStateSpace(Eigen::MatrixXd ad, Eigen::MatrixXd bd, Eigen::MatrixXd cd,
                                       Eigen::MatrixXd dd, double ts)
    : Ad(std::move(ad)), Bd(std::move(bd)), Cd(std::move(cd)), Dd(std::move(dd)), Ts(ts) {
  const char* names[4] = {"Ad", "Bd", "Cd", "Dd"};
  check_realisation("DiscreteStateSpace", names, Ad, Bd, Cd, Dd);
  if (!std::isfinite(Ts) || Ts <= 0.0) {
    throw std::invalid_argument("DiscreteStateSpace: Ts must be finite and > 0, got " +
                                std::to_string(Ts));
  }
}

Eigen::MatrixXcd transfer_at(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                             const Eigen::MatrixXd& C, const Eigen::MatrixXd& D,
                             std::complex<double> s) {
  const Eigen::Index n = A.rows();
  if (n == 0) return D.cast<std::complex<double>>();
  Eigen::MatrixXcd shifted = -A.cast<std::complex<double>>();
  shifted.diagonal().array() += s;
  // Full pivoting so that singularity (s at a pole) is detectable from the pivots; the
  // matrices here are small and this runs at design time.
  const Eigen::FullPivLU<Eigen::MatrixXcd> lu(shifted);
  const double scale = std::max(1.0, shifted.cwiseAbs().maxCoeff());
  if (lu.maxPivot() == 0.0 ||
      std::abs(lu.matrixLU()(n - 1, n - 1)) <= 1e3 * Eigen::NumTraits<double>::epsilon() * scale) {
    throw std::domain_error("frequency_response: s = " + std::to_string(s.real()) + " + j" +
                            std::to_string(s.imag()) + " is a pole of the system");
  }
  return C.cast<std::complex<double>>() * lu.solve(B.cast<std::complex<double>>()) +
         D.cast<std::complex<double>>();
}

Eigen::MatrixXcd frequency_response(const StateSpace& sys, double omega_rad_s) {
  return transfer_at(sys.A, sys.B, sys.C, sys.D, std::complex<double>(0.0, omega_rad_s));
}

Eigen::MatrixXcd frequency_response(const DiscreteStateSpace& sys, double omega_rad_s) {
  return transfer_at(sys.Ad, sys.Bd, sys.Cd, sys.Dd, std::polar(1.0, omega_rad_s * sys.Ts));
}

}  // namespace maglev::core::design
