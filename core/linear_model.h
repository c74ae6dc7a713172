#pragma once

#include <Eigen/Dense>

namespace maglev::core {

/// A continuous-time linearisation dx/dt = A·(x − x_op) + B·(u − u_op), y − y_op = C·(x − x_op) +
/// D·(u − u_op) of a plant about an operating point. Dynamic-size matrices because models of
/// different order (ball, plate, rotor) flow through the same design code; design happens once,
/// off the real-time path, so the allocation does not matter. Units are those of the model that
/// produced it (SI for everything in core/); the producer documents the state order.
struct LinearModel {
  Eigen::MatrixXd A;
  Eigen::MatrixXd B;
  Eigen::MatrixXd C;
  Eigen::MatrixXd D;
  Eigen::VectorXd x_op;  ///< state at the operating point
  Eigen::VectorXd u_op;  ///< input at the operating point

  int state_count() const { return static_cast<int>(A.rows()); }
  int input_count() const { return static_cast<int>(B.cols()); }
  int output_count() const { return static_cast<int>(C.rows()); }
};

}  // namespace maglev::core
