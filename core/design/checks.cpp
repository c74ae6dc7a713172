#include "core/design/checks.h"

#include <algorithm>
#include <sstream>

namespace maglev::core::design::detail {

std::string shape(const Eigen::MatrixXd& m) {
  return std::to_string(m.rows()) + "x" + std::to_string(m.cols());
}

std::string format(std::complex<double> z) {
  std::ostringstream out;
  out.precision(6);
  out << z.real() << (z.imag() < 0 ? " - " : " + ") << std::abs(z.imag()) << "j";
  return out.str();
}

double relative_sigma_min(Eigen::MatrixXcd M) {
  for (int sweep = 0; sweep < 8; ++sweep) {
    for (Eigen::Index i = 0; i < M.rows(); ++i) {
      const double norm = M.row(i).norm();
      if (norm > 0.0) M.row(i) /= norm;
    }
    for (Eigen::Index j = 0; j < M.cols(); ++j) {
      const double norm = M.col(j).norm();
      if (norm > 0.0) M.col(j) /= norm;
    }
  }
  const double norm = M.norm();
  if (norm == 0.0) return 0.0;
  // JacobiSVD sorts decreasingly: the last of the min(rows, cols) values is σ_min.
  const Eigen::Index k = std::min(M.rows(), M.cols());
  return Eigen::JacobiSVD<Eigen::MatrixXcd>(M).singularValues()[k - 1] / norm;
}

}  // namespace maglev::core::design::detail
