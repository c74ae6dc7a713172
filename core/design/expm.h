#pragma once

#include <Eigen/Dense>

namespace maglev::core::design {

/// Matrix exponential e^M by scaling and squaring with a diagonal Padé approximant of degree
/// 3, 5, 7, 9 or 13 chosen from ‖M‖₁ (Higham, "The scaling and squaring method for the matrix
/// exponential revisited", SIAM J. Matrix Anal. Appl. 26(4), 2005, Algorithm 2.3): the degree
/// and the number of squarings s are the smallest that keep the backward error at unit
/// roundoff. Written here rather than taken from Eigen's unsupported module so that core/ has no
/// unsupported dependency and the algorithm is in view. Throws std::invalid_argument if M is not
/// square or not finite.
Eigen::MatrixXd expm(const Eigen::MatrixXd& M);

}  // namespace maglev::core::design
