#pragma once

#include <Eigen/Dense>
#include <complex>
#include <span>

namespace maglev::core::control {

/// A polynomial with complex coefficients in ascending order: p[k] multiplies s^k. Complex because
/// paper 002 §5 designs the unbalance compensators as complex-coefficient transfer functions in
/// x_c = x + j·y; real designs are the special case with zero imaginary parts. Design-time only.
using Polynomial = Eigen::VectorXcd;

/// ∏ (s − r) for the given roots (monic; the empty product is 1).
Polynomial polynomial_from_roots(std::span<const std::complex<double>> roots);
/// a·b.
Polynomial polynomial_multiply(const Polynomial& a, const Polynomial& b);
/// p(s) by Horner's rule.
std::complex<double> polynomial_value(const Polynomial& p, std::complex<double> s);
/// Roots as eigenvalues of the companion matrix (leading zero coefficients are dropped first);
/// throws std::invalid_argument for the zero polynomial.
Eigen::VectorXcd polynomial_roots(const Polynomial& p);

}  // namespace maglev::core::control
