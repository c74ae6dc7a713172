#include "core/design/observer_servo.h"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "core/design/c2d.h"
#include "core/design/checks.h"
#include "core/design/place.h"
#include "core/design/sampled_loop.h"

namespace maglev::core::design {
namespace {

using Complex = std::complex<double>;
using Eigen::MatrixXd;

/// K(e^{jωTs}) of a SISO discrete law by a partial-pivot LU. design::frequency_response refuses
/// points whose pivot is small against the largest entry of zI − Ad, and the observer's gains
/// (volts per metre, amperes per metre) make that entry large, so near the integrator's z = 1 it
/// would call low frequencies poles; the loop is evaluated at ω ≥ 0.1 rad/s, away from z = 1.
Complex law_response(const DiscreteStateSpace& law, double w) {
  const Complex z = std::exp(Complex(0.0, w * law.Ts));
  Eigen::MatrixXcd shifted = -law.Ad.cast<Complex>();
  shifted.diagonal().array() += z;
  const Eigen::VectorXcd x = shifted.partialPivLu().solve(law.Bd.col(0).cast<Complex>());
  return (law.Cd.row(0).cast<Complex>() * x)(0) + law.Dd(0, 0);
}

/// Margins of the loop (negative-feedback convention L = −P·K): continuous plant, the discrete
/// law, the one-sample delay and the zero-order hold, from 0.1 rad/s to just below Nyquist.
StabilityMargins sampled_loop_margins(const StateSpace& plant, const DiscreteStateSpace& law) {
  const double ts = law.Ts;
  const LoopResponse loop = [&](double w) {
    const Complex jwt(0.0, w * ts);
    const Complex hold = (1.0 - std::exp(-jwt)) / jwt;
    return -frequency_response(plant, w)(0, 0) * law_response(law, w) * std::exp(-jwt) * hold;
  };
  MarginOptions grid;
  grid.omega_min_rad_s = 0.1;
  grid.omega_max_rad_s = 0.999 * std::numbers::pi / ts;
  return stability_margins(loop, grid);
}

}  // namespace

MatrixXd observer_gain(const MatrixXd& A, const MatrixXd& C, const std::vector<Complex>& poles) {
  return place(A.transpose(), C.transpose(), poles).K.transpose();
}

StateSpace observer_servo_law(const LinearModel& model, const ServoGain& gain, const MatrixXd& L) {
  const Eigen::Index n = model.A.rows(), m = model.B.cols(), p = model.C.rows();
  if (gain.state_gain.rows() != m || gain.state_gain.cols() != n ||
      gain.integral_gain.rows() != m || gain.integral_gain.cols() != p) {
    throw std::invalid_argument("observer_servo_law: K_x must be " + std::to_string(m) + "x" +
                                std::to_string(n) + " and K_i " + std::to_string(m) + "x" +
                                std::to_string(p) + ", got " + detail::shape(gain.state_gain) +
                                " and " + detail::shape(gain.integral_gain));
  }
  if (L.rows() != n || L.cols() != p) {
    throw std::invalid_argument("observer_servo_law: L must be " + std::to_string(n) + "x" +
                                std::to_string(p) + ", got " + detail::shape(L));
  }
  MatrixXd a = MatrixXd::Zero(n + p, n + p);
  a.topLeftCorner(n, n) = model.A + model.B * gain.state_gain - L * model.C;
  a.topRightCorner(n, p) = model.B * gain.integral_gain;
  MatrixXd b(n + p, p);
  b.topRows(n) = L;
  b.bottomRows(p) = -MatrixXd::Identity(p, p);
  MatrixXd c(m, n + p);
  c << gain.state_gain, gain.integral_gain;
  return StateSpace(a, b, c, MatrixXd::Zero(m, p));
}

ObserverServoDesign design_observer_servo(const LinearModel& model, const ServoGain& gain,
                                          const std::vector<Complex>& observer_poles,
                                          double sample_period_s, Discretisation discretisation) {
  if (model.B.cols() != 1 || model.C.rows() != 1) {
    throw std::invalid_argument(
        "design_observer_servo: needs a single-input single-output model, got " +
        std::to_string(model.B.cols()) + " inputs and " + std::to_string(model.C.rows()) +
        " outputs");
  }
  const MatrixXd L = observer_gain(model.A, model.C, observer_poles);
  const StateSpace law = observer_servo_law(model, gain, L);
  DiscreteStateSpace dlaw = discretisation == Discretisation::zoh
                                ? c2d_zoh(law, sample_period_s)
                                : c2d_tustin(law, sample_period_s);
  const StateSpace plant(model);
  const Eigen::VectorXcd z =
      sampled_loop_matrix(c2d_zoh(plant, sample_period_s), dlaw).eigenvalues();
  Eigen::VectorXcd s_equivalent(z.size());
  double largest_z = 0.0;
  for (Eigen::Index i = 0; i < z.size(); ++i) {
    s_equivalent[i] = std::log(z[i]) / sample_period_s;
    largest_z = std::max(largest_z, std::abs(z[i]));
  }
  const StabilityMargins margins = sampled_loop_margins(plant, dlaw);
  return ObserverServoDesign{
      gain,         L,         std::move(dlaw), (model.A - L * model.C).eigenvalues(),
      s_equivalent, largest_z, margins};
}

}  // namespace maglev::core::design
