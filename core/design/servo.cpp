#include "core/design/servo.h"

#include <stdexcept>
#include <string>

#include "core/design/care.h"
#include "core/design/place.h"

namespace maglev::core::design {
namespace {

ServoGain split(const LinearModel& model, const LinearModel& augmented, const Eigen::MatrixXd& k_w,
                double care_residual) {
  const Eigen::Index n = model.A.rows();
  ServoGain gain;
  gain.state_gain = k_w.leftCols(n);
  gain.integral_gain = k_w.rightCols(k_w.cols() - n);
  gain.closed_loop_poles = (augmented.A + augmented.B * k_w).eigenvalues();
  gain.care_residual = care_residual;
  return gain;
}

}  // namespace

LinearModel servo_augmented_model(const LinearModel& model) {
  const Eigen::Index n = model.A.rows(), m = model.B.cols(), p = model.C.rows();
  if (model.A.cols() != n || model.B.rows() != n || model.C.cols() != n) {
    throw std::invalid_argument("servo_augmented_model: inconsistent A, B, C dimensions");
  }
  if (m == 0 || p == 0) {
    throw std::invalid_argument("servo_augmented_model: need at least one input and one output");
  }
  LinearModel augmented;
  augmented.A = Eigen::MatrixXd::Zero(n + p, n + p);
  augmented.A.topLeftCorner(n, n) = model.A;
  augmented.A.bottomLeftCorner(p, n) = -model.C;
  augmented.B = Eigen::MatrixXd::Zero(n + p, m);
  augmented.B.topRows(n) = model.B;
  augmented.C = Eigen::MatrixXd::Zero(p, n + p);
  augmented.C.leftCols(n) = model.C;
  augmented.D = Eigen::MatrixXd::Zero(p, m);
  augmented.x_op = Eigen::VectorXd::Zero(n + p);
  if (model.x_op.size() == n) augmented.x_op.head(n) = model.x_op;
  augmented.u_op = model.u_op;
  return augmented;
}

Eigen::MatrixXd ServoGain::K_w() const {
  Eigen::MatrixXd k_w(state_gain.rows(), state_gain.cols() + integral_gain.cols());
  k_w << state_gain, integral_gain;
  return k_w;
}

ServoGain place_servo(const LinearModel& model, const std::vector<std::complex<double>>& poles) {
  const LinearModel augmented = servo_augmented_model(model);
  return split(model, augmented, -place(augmented.A, augmented.B, poles).K, 0.0);
}

ServoGain lqr_servo(const LinearModel& model, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R) {
  const LinearModel augmented = servo_augmented_model(model);
  const CareSolution care = solve_care(augmented.A, augmented.B, Q, R);
  return split(model, augmented, -care.K, care.residual);
}

}  // namespace maglev::core::design
