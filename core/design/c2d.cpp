#include "core/design/c2d.h"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "core/design/expm.h"

namespace maglev::core::design {
namespace {

void check_sample_time(const char* who, double Ts) {
  if (!std::isfinite(Ts) || Ts <= 0.0) {
    throw std::invalid_argument(std::string(who) + ": Ts must be finite and > 0, got " +
                                std::to_string(Ts));
  }
}

}  // namespace

DiscreteStateSpace c2d_zoh(const StateSpace& sys, double Ts) {
  check_sample_time("c2d_zoh", Ts);
  const Eigen::Index n = sys.A.rows();
  const Eigen::Index m = sys.B.cols();
  Eigen::MatrixXd block = Eigen::MatrixXd::Zero(n + m, n + m);
  block.topLeftCorner(n, n) = sys.A * Ts;
  block.topRightCorner(n, m) = sys.B * Ts;
  const Eigen::MatrixXd exponential = expm(block);
  return DiscreteStateSpace(exponential.topLeftCorner(n, n), exponential.topRightCorner(n, m),
                            sys.C, sys.D, Ts);
}

DiscreteStateSpace c2d_tustin(const StateSpace& sys, double Ts, double prewarp_rad_s) {
  check_sample_time("c2d_tustin", Ts);
  if (!std::isfinite(prewarp_rad_s) || prewarp_rad_s < 0.0 ||
      prewarp_rad_s * Ts >= std::numbers::pi) {
    throw std::invalid_argument(
        "c2d_tustin: prewarp frequency must be in [0, pi/Ts) (below Nyquist), got " +
        std::to_string(prewarp_rad_s) + " rad/s");
  }
  const double T =
      prewarp_rad_s > 0.0 ? 2.0 * std::tan(prewarp_rad_s * Ts / 2.0) / prewarp_rad_s : Ts;
  const Eigen::Index n = sys.A.rows();
  const Eigen::MatrixXd identity = Eigen::MatrixXd::Identity(n, n);
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(identity - sys.A * (T / 2.0));
  if (n > 0 && !(lu.rcond() > 1e3 * Eigen::NumTraits<double>::epsilon())) {
    throw std::domain_error("c2d_tustin: A has an eigenvalue at 2/T = " + std::to_string(2.0 / T) +
                            " rad/s, where the bilinear map is singular");
  }
  const Eigen::MatrixXd MB = lu.solve(sys.B);
  // C·M = (Mᵀ·Cᵀ)ᵀ, by the transposed solve.
  const Eigen::MatrixXd CM = (identity - sys.A.transpose() * (T / 2.0))
                                 .partialPivLu()
                                 .solve(sys.C.transpose())
                                 .transpose();
  return DiscreteStateSpace(lu.solve(identity + sys.A * (T / 2.0)), T * MB, CM,
                            sys.D + (T / 2.0) * sys.C * MB, Ts);
}

}  // namespace maglev::core::design
