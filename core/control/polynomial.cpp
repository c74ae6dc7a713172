#include "core/control/polynomial.h"

#include <Eigen/Eigenvalues>
#include <stdexcept>

namespace maglev::core::control {

Polynomial polynomial_from_roots(std::span<const std::complex<double>> roots) {
  Polynomial p = Polynomial::Ones(1);
  for (const std::complex<double>& r : roots) {
    Polynomial factor(2);
    factor << -r, 1.0;
    p = polynomial_multiply(p, factor);
  }
  return p;
}

Polynomial polynomial_multiply(const Polynomial& a, const Polynomial& b) {
  if (a.size() == 0 || b.size() == 0) return Polynomial();
  Polynomial c = Polynomial::Zero(a.size() + b.size() - 1);
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    for (Eigen::Index j = 0; j < b.size(); ++j) c[i + j] += a[i] * b[j];
  }
  return c;
}

std::complex<double> polynomial_value(const Polynomial& p, std::complex<double> s) {
  std::complex<double> value = 0.0;
  for (Eigen::Index k = p.size() - 1; k >= 0; --k) value = value * s + p[k];
  return value;
}

Eigen::VectorXcd polynomial_roots(const Polynomial& p) {
  Eigen::Index degree = p.size() - 1;
  while (degree >= 0 && p[degree] == std::complex<double>(0.0)) --degree;
  if (degree < 0) throw std::invalid_argument("polynomial_roots: the zero polynomial");
  if (degree == 0) return Eigen::VectorXcd();
  Eigen::MatrixXcd companion = Eigen::MatrixXcd::Zero(degree, degree);
  for (Eigen::Index k = 0; k < degree; ++k) companion(0, k) = -p[degree - 1 - k] / p[degree];
  for (Eigen::Index k = 1; k < degree; ++k) companion(k, k - 1) = 1.0;
  return Eigen::ComplexEigenSolver<Eigen::MatrixXcd>(companion, false).eigenvalues();
}

}  // namespace maglev::core::control
