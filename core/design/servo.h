// The servo (reference-tracking) convention of maglev, written once: the integrator
// augmentation and the sign of the gain. core's servo controller (core/servo_state_feedback.h)
// and maglev-design's observer-based servo (core/design/observer_servo.h) both design with it.
//
//   state        x_w = [x − x_op; w], one integrator per output
//   integrator   w' = r − y, i.e. w = ∫(r − y) dt (the runtime laws advance w_{k+1} = w_k +
//                Ts·(r_k − y_k)), so A_w = [A 0; −C 0], B_w = [B; 0], x_w' = A_w·x_w +
//                B_w·(u − u_op) + [0; I]·r (paper 000 eq. 25–26)
//   control law  u − u_op = +K_w·x_w = K_x·(x − x_op) + K_i·w, the gain that is applied, so the
//                closed loop is A_w + B_w·K_w (paper 000 eq. 27)
//
// design::place and solve_care return K for u = −K·x; the functions below negate it once, here.
#pragma once

#include <Eigen/Dense>
#include <complex>
#include <vector>

#include "core/linear_model.h"

namespace maglev::core::design {

/// The integrator-augmented model of the convention above: A_w, B_w, output [C 0], D = 0,
/// x_op = [x_op; 0], u_op kept. Any number of inputs m and outputs p (p integrators). Throws
/// std::invalid_argument when A, B, C do not fit together or the model has no output.
LinearModel servo_augmented_model(const LinearModel& model);

/// A servo state-feedback gain in the convention above, K_w = [K_x K_i], with what it implies.
struct ServoGain {
  Eigen::MatrixXd state_gain;          ///< K_x, m × n [input per state unit]
  Eigen::MatrixXd integral_gain;       ///< K_i, m × p [input per (output unit·s)]
  Eigen::VectorXcd closed_loop_poles;  ///< eigenvalues of A_w + B_w·K_w
  double care_residual = 0.0;          ///< LQR only: solve_care's relative residual

  Eigen::MatrixXd K_w() const;  ///< [K_x K_i], m × (n + p)
};

/// Places the n + p poles of A_w + B_w·K_w (design::place: KNV, Ackermann's gain for one input).
/// Throws std::invalid_argument for a bad model, the wrong pole count, poles not closed under
/// conjugation, or an augmented pair that is not controllable (e.g. a plant zero at s = 0).
ServoGain place_servo(const LinearModel& model, const std::vector<std::complex<double>>& poles);

/// The LQR servo gain: minimises ∫ x_wᵀ·Q·x_w + (u − u_op)ᵀ·R·(u − u_op) dt, Q (n + p)×(n + p)
/// over [plant states; integrators ∫(r − y)], R m×m. Throws what solve_care throws.
ServoGain lqr_servo(const LinearModel& model, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R);

}  // namespace maglev::core::design
