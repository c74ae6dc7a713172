#include "core/design/expm.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

namespace maglev::core::design {
namespace {

// Padé coefficients b_0..b_m of r_m(x) = p_m(x)/p_m(−x) (Higham 2005, Table 2.3 / eq. 2.4).
constexpr std::array<double, 4> kB3 = {120.0, 60.0, 12.0, 1.0};
constexpr std::array<double, 6> kB5 = {30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0};
constexpr std::array<double, 8> kB7 = {17297280.0, 8648640.0, 1995840.0, 277200.0,
                                       25200.0,    1512.0,    56.0,      1.0};
constexpr std::array<double, 10> kB9 = {17643225600.0, 8821612800.0, 2075673600.0, 302702400.0,
                                        30270240.0,    2162160.0,    110880.0,     3960.0,
                                        90.0,          1.0};
constexpr std::array<double, 14> kB13 = {64764752532480000.0,
                                         32382376266240000.0,
                                         7771770303897600.0,
                                         1187353796428800.0,
                                         129060195264000.0,
                                         10559470521600.0,
                                         670442572800.0,
                                         33522128640.0,
                                         1323241920.0,
                                         40840800.0,
                                         960960.0,
                                         16380.0,
                                         182.0,
                                         1.0};
// θ_m: largest ‖M‖₁ for which r_m needs no scaling (Higham 2005, Table 2.3).
constexpr double kTheta3 = 1.495585217958292e-2;
constexpr double kTheta5 = 2.539398330063230e-1;
constexpr double kTheta7 = 9.504178996162932e-1;
constexpr double kTheta9 = 2.097847961257068e0;
constexpr double kTheta13 = 5.371920351148152e0;

// U (odd part) and V (even part) of p_m(M) for m ≤ 9, from powers M², M⁴, … .
template <std::size_t N>
Eigen::MatrixXd pade_low(const Eigen::MatrixXd& M, const std::array<double, N>& b) {
  const Eigen::Index n = M.rows();
  const Eigen::MatrixXd identity = Eigen::MatrixXd::Identity(n, n);
  const Eigen::MatrixXd M2 = M * M;
  Eigen::MatrixXd power = identity;  // M^{2k}
  Eigen::MatrixXd odd = Eigen::MatrixXd::Zero(n, n);
  Eigen::MatrixXd even = Eigen::MatrixXd::Zero(n, n);
  for (std::size_t k = 0; 2 * k < N; ++k) {
    even += b[2 * k] * power;
    if (2 * k + 1 < N) odd += b[2 * k + 1] * power;
    power = power * M2;
  }
  const Eigen::MatrixXd U = M * odd;
  return (even - U).partialPivLu().solve(even + U);
}

// Degree 13 with Higham's evaluation scheme (6 products instead of 12).
Eigen::MatrixXd pade13(const Eigen::MatrixXd& M) {
  const auto& b = kB13;
  const Eigen::Index n = M.rows();
  const Eigen::MatrixXd identity = Eigen::MatrixXd::Identity(n, n);
  const Eigen::MatrixXd M2 = M * M;
  const Eigen::MatrixXd M4 = M2 * M2;
  const Eigen::MatrixXd M6 = M4 * M2;
  const Eigen::MatrixXd U = M * (M6 * (b[13] * M6 + b[11] * M4 + b[9] * M2) + b[7] * M6 +
                                 b[5] * M4 + b[3] * M2 + b[1] * identity);
  const Eigen::MatrixXd V = M6 * (b[12] * M6 + b[10] * M4 + b[8] * M2) + b[6] * M6 + b[4] * M4 +
                            b[2] * M2 + b[0] * identity;
  return (V - U).partialPivLu().solve(V + U);
}

}  // namespace

Eigen::MatrixXd expm(const Eigen::MatrixXd& M) {
  if (M.rows() != M.cols()) {
    throw std::invalid_argument("expm: matrix must be square, got " + std::to_string(M.rows()) +
                                "x" + std::to_string(M.cols()));
  }
  if (!M.allFinite()) throw std::invalid_argument("expm: matrix has a non-finite entry");
  if (M.size() == 0) return M;
  const double norm1 = M.cwiseAbs().colwise().sum().maxCoeff();
  if (norm1 <= kTheta3) return pade_low(M, kB3);
  if (norm1 <= kTheta5) return pade_low(M, kB5);
  if (norm1 <= kTheta7) return pade_low(M, kB7);
  if (norm1 <= kTheta9) return pade_low(M, kB9);
  // Scale by 2^-s so that ‖M/2^s‖₁ ≤ θ13, then undo it by s squarings.
  const int s = std::max(0, static_cast<int>(std::ceil(std::log2(norm1 / kTheta13))));
  Eigen::MatrixXd result = pade13(M * std::ldexp(1.0, -s));
  for (int k = 0; k < s; ++k) result = result * result;
  return result;
}

}  // namespace maglev::core::design
