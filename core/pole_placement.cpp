#include "core/pole_placement.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace maglev::core {

Eigen::VectorXd characteristic_polynomial(const std::vector<std::complex<double>>& poles) {
  const auto n = static_cast<Eigen::Index>(poles.size());
  Eigen::VectorXcd coefficients = Eigen::VectorXcd::Zero(n + 1);
  coefficients[0] = 1.0;
  double scale = 1.0;
  for (Eigen::Index j = 0; j < n; ++j) {
    const std::complex<double> p = poles[static_cast<std::size_t>(j)];
    if (!std::isfinite(p.real()) || !std::isfinite(p.imag())) {
      throw std::invalid_argument("place_siso: pole " + std::to_string(j) + " is not finite");
    }
    scale = std::max(scale, std::abs(p));
    // Multiply by (s − p), highest power first.
    for (Eigen::Index m = j + 1; m >= 1; --m) coefficients[m] -= p * coefficients[m - 1];
  }
  Eigen::VectorXd real_coefficients(n + 1);
  for (Eigen::Index m = 0; m <= n; ++m) {
    const double magnitude = std::pow(scale, static_cast<double>(m));
    if (std::abs(coefficients[m].imag()) > 1e-9 * magnitude) {
      throw std::invalid_argument(
          "place_siso: poles must be real or come in complex-conjugate pairs");
    }
    real_coefficients[m] = coefficients[m].real();
  }
  return real_coefficients;
}

Eigen::RowVectorXd place_siso(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                              const std::vector<std::complex<double>>& poles) {
  const Eigen::Index n = A.rows();
  if (n == 0 || A.cols() != n) {
    throw std::invalid_argument("place_siso: A must be square and non-empty, got " +
                                std::to_string(A.rows()) + "x" + std::to_string(A.cols()));
  }
  if (B.rows() != n || B.cols() != 1) {
    throw std::invalid_argument("place_siso: B must be " + std::to_string(n) + "x1, got " +
                                std::to_string(B.rows()) + "x" + std::to_string(B.cols()));
  }
  if (static_cast<Eigen::Index>(poles.size()) != n) {
    throw std::invalid_argument("place_siso: need " + std::to_string(n) + " poles, got " +
                                std::to_string(poles.size()));
  }
  const Eigen::VectorXd polynomial = characteristic_polynomial(poles);

  Eigen::MatrixXd controllability(n, n);
  controllability.col(0) = B;
  for (Eigen::Index j = 1; j < n; ++j) controllability.col(j) = A * controllability.col(j - 1);
  // Rank by singular values after normalising each column, so that physically scaled models
  // (columns growing like |A|^j) are not declared uncontrollable for their units alone.
  Eigen::MatrixXd normalised = controllability;
  for (Eigen::Index j = 0; j < n; ++j) {
    const double norm = normalised.col(j).norm();
    if (norm > 0.0) normalised.col(j) /= norm;
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(normalised);
  const Eigen::VectorXd sigma = svd.singularValues();
  const double tolerance = 1e-10 * sigma[0];
  if (!(sigma[0] > 0.0) || sigma[n - 1] <= tolerance) {
    Eigen::Index rank = 0;
    for (Eigen::Index j = 0; j < n; ++j) rank += sigma[j] > tolerance ? 1 : 0;
    throw std::invalid_argument(
        "place_siso: (A, B) is not controllable: controllability matrix has rank " +
        std::to_string(rank) + " < " + std::to_string(n) +
        "; some modes cannot be moved by this input");
  }

  // φ(A) = A^n + c1·A^(n−1) + … + cn·I by Horner.
  Eigen::MatrixXd phi = Eigen::MatrixXd::Identity(n, n);
  for (Eigen::Index m = 1; m <= n; ++m) {
    phi = phi * A + polynomial[m] * Eigen::MatrixXd::Identity(n, n);
  }
  // K = e_nᵀ·W⁻¹·φ(A); solve Wᵀ·q = e_n instead of inverting W.
  Eigen::VectorXd last_unit = Eigen::VectorXd::Zero(n);
  last_unit[n - 1] = 1.0;
  const Eigen::VectorXd q = controllability.transpose().fullPivLu().solve(last_unit);
  return q.transpose() * phi;
}

}  // namespace maglev::core
