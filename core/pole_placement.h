#pragma once

#include <Eigen/Dense>
#include <complex>
#include <vector>

namespace maglev::core {

/// Single-input pole placement by Ackermann's formula: returns K (1×n) such that the eigenvalues
/// of A − B·K are `poles`. Poles must be real or come in complex-conjugate pairs (so K is real);
/// (A, B) must be controllable. Ackermann inverts the controllability matrix, which is fine for
/// the low-order (n ≤ ~6) models it is used on here; larger or multi-input problems need a
/// Schur-based method. Throws std::invalid_argument with the reason on bad input.
Eigen::RowVectorXd place_siso(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                              const std::vector<std::complex<double>>& poles);

/// Monic characteristic polynomial coefficients [1, c1, …, cn] of Π(s − p_i); throws if the poles
/// are not closed under conjugation.
Eigen::VectorXd characteristic_polynomial(const std::vector<std::complex<double>>& poles);

}  // namespace maglev::core
