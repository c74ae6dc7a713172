#pragma once

#include <Eigen/Dense>
#include <complex>
#include <vector>

#include "core/design/lti.h"
#include "core/design/margins.h"
#include "core/design/servo.h"
#include "core/linear_model.h"

namespace maglev::core::design {

/// How the continuous law is brought to the controller's sample period.
enum class Discretisation { zoh, tustin };

/// Observer gain L (n × p) with eig(A − L·C) = poles, by duality: eig(Aᵀ − Cᵀ·Lᵀ) placed with
/// design::place. Throws what place throws ((C, A) not observable, wrong pole count, ...).
Eigen::MatrixXd observer_gain(const Eigen::MatrixXd& A, const Eigen::MatrixXd& C,
                              const std::vector<std::complex<double>>& poles);

/// The continuous observer-based servo law with input e = y − r and output u − u_op, states
/// [x̂; w] in the convention of core/design/servo.h (w' = r − y = −e, u − u_op = K_x·x̂ + K_i·w):
/// x̂' = (A + B·K_x − L·C)·x̂ + B·K_i·w + L·e. Throws std::invalid_argument on shapes that do not
/// fit the model.
StateSpace observer_servo_law(const LinearModel& model, const ServoGain& gain,
                              const Eigen::MatrixXd& L);

/// An observer-based servo for a single-input single-output plant, discretised, and what the rig
/// will show with it: the poles of the *sampled* loop (ZOH plant, one sample of computational
/// delay, the discrete law) and the margins of that loop. It is what maglev-design writes.
struct ObserverServoDesign {
  ServoGain gain;          ///< state feedback, convention of core/design/servo.h
  Eigen::MatrixXd L;       ///< observer gain, eig(A − L·C) = observer poles
  DiscreteStateSpace law;  ///< the law at Ts: input y − r [output unit], output u − u_op
  Eigen::VectorXcd observer_poles;      ///< eigenvalues of A − L·C
  Eigen::VectorXcd sampled_loop_poles;  ///< eigenvalues z of the sampled loop, as s = ln(z)/Ts
  double sampled_loop_spectral_radius = 0.0;  ///< max |z|: the loop is stable iff < 1
  StabilityMargins margins;  ///< of L = −P·K·delay·hold (negative feedback), 0.1 rad/s to Nyquist
};

/// Builds the observer (poles `observer_poles`, one per plant state), the law, discretises it at
/// `sample_period_s` and analyses the sampled loop. Does not judge it: the caller decides what an
/// unstable sampled loop means. Throws std::invalid_argument if the model is not single-input
/// single-output or the gain does not fit it, and what observer_gain and c2d throw.
ObserverServoDesign design_observer_servo(const LinearModel& model, const ServoGain& gain,
                                          const std::vector<std::complex<double>>& observer_poles,
                                          double sample_period_s, Discretisation discretisation);

}  // namespace maglev::core::design
