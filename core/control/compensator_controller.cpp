#include "core/control/compensator_controller.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/design/c2d.h"
#include "core/design/care.h"

namespace maglev::core::control {

void CompensatorControllerConfig::validate() const {
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("CompensatorControllerConfig." + what);
  };
  if (!(sample_period_s > 0.0) || !std::isfinite(sample_period_s)) {
    fail("sample_period_s must be finite and > 0");
  }
  if (drive.kind == DriveKind::kCurrentAmplifier &&
      !(drive.transconductance_a_per_v > 0.0 && drive.current_limit_a > 0.0)) {
    fail("drive: transconductance_a_per_v and current_limit_a must be > 0");
  }
  if (!(coil_resistance_ohm >= 0.0) || !(current_loop_gain_v_per_a >= 0.0) ||
      !(coil_resistance_ohm + current_loop_gain_v_per_a > 0.0)) {
    fail("coil_resistance_ohm and current_loop_gain_v_per_a must be >= 0, not both 0");
  }
  if (!(tracking_rate_rad_s > 0.0) || !(tracking_rate_rad_s * sample_period_s < 1.0)) {
    fail("tracking_rate_rad_s must be > 0 and < 1/sample_period_s");
  }
  if (!(takeover_time_constant_s >= sample_period_s)) {
    fail("takeover_time_constant_s must be >= sample_period_s");
  }
  if (!(voltage_limits.min_v < voltage_limits.max_v)) fail("voltage_limits: min_v must be < max_v");
}

CompensatorController::CompensatorController(const CompensatorDesign& design, int axes,
                                             const CompensatorControllerConfig& config)
    : design_(design),
      axes_(axes),
      config_((config.validate(), config)),
      current_loop_(config.coil_resistance_ohm, config.current_loop_gain_v_per_a) {
  const design::StateSpace continuous = realize(design, axes);  // checks axes
  const design::DiscreteStateSpace discrete =
      design::c2d_tustin(continuous, config_.sample_period_s, design.disturbance_frequency_rad_s);
  const int n = continuous.state_count();
  if (n > kMaxOrder) {
    throw std::invalid_argument("CompensatorController: order " + std::to_string(n) + " exceeds " +
                                std::to_string(kMaxOrder));
  }
  ad_ = discrete.Ad;
  bd_ = discrete.Bd;
  cd_ = discrete.Cd;
  dd_ = discrete.Dd;
  // Tracking gain: dual LQR on the shifted pair with a vanishing state weight mirrors every mode
  // of A + σI in the right half plane, so A − L·C keeps the modes faster than σ and moves the
  // slow and unstable ones (integrator, e^{jωt} model, the zero-power pole) to about −2σ.
  const double sigma = config_.tracking_rate_rad_s;
  const Eigen::MatrixXd shifted =
      (continuous.A + sigma * Eigen::MatrixXd::Identity(n, n)).transpose();
  const design::CareSolution care =
      design::solve_care(shifted, continuous.C.transpose(), 1e-6 * Eigen::MatrixXd::Identity(n, n),
                         Eigen::MatrixXd::Identity(axes, axes));
  ld_ = config_.sample_period_s * care.K.transpose();
  const Eigen::MatrixXd tracking = discrete.Ad - Eigen::MatrixXd(ld_) * discrete.Cd;
  const Eigen::VectorXcd eig = Eigen::EigenSolver<Eigen::MatrixXd>(tracking, false).eigenvalues();
  tracking_radius_ = n == 0 ? 0.0 : eig.cwiseAbs().maxCoeff();
  if (!(tracking_radius_ < 1.0)) {
    throw std::domain_error("CompensatorController: tracking dynamics not stable (radius " +
                            std::to_string(tracking_radius_) + "); lower tracking_rate_rad_s");
  }
  state_ = Vector::Zero(n);
  input_ = Vector::Zero(axes);
  output_ = Vector::Zero(axes);
  offset_a_ = Vector::Zero(axes);
  dynamic_a_ = Vector::Zero(axes);
  offset_decay_ = std::exp(-config_.sample_period_s / config_.takeover_time_constant_s);
}

void CompensatorController::reset() {
  state_.setZero();
  offset_a_.setZero();
  dynamic_a_.setZero();
  last_output_a_.setZero();
  primed_ = false;
}

double CompensatorController::command_for(double current_a, double coil_current_a) const {
  if (config_.drive.kind == DriveKind::kCurrentAmplifier) {
    return current_a / config_.drive.transconductance_a_per_v;
  }
  return current_loop_.voltage_v(current_a, coil_current_a);
}

double CompensatorController::current_for(double command_v, double coil_current_a) const {
  if (config_.drive.kind == DriveKind::kCurrentAmplifier) {
    // The stage clamps its reference: tracking what it really commands is the anti-windup.
    return std::clamp(config_.drive.transconductance_a_per_v * command_v,
                      -config_.drive.current_limit_a, config_.drive.current_limit_a);
  }
  return current_loop_.current_command_a(command_v, coil_current_a);
}

void CompensatorController::step(const PlantSignals& s, std::span<double> voltage_v) {
  for (int c = 0; c < axes_; ++c) input_[c] = s.reference_m[c] - s.gap_m[c];
  dynamic_a_.noalias() = cd_ * state_;
  dynamic_a_.noalias() += dd_ * input_;
  output_ = dynamic_a_ + offset_a_;
  offset_a_ *= offset_decay_;
  Vector next;
  next.noalias() = ad_ * state_;
  next.noalias() += bd_ * input_;
  state_ = next;
  for (int c = 0; c < axes_; ++c) {
    last_output_a_[c] = output_[c];
    last_coil_current_a_[c] = s.coil_current_a[c];
    const double command_v =
        config_.voltage_limits.clamp(command_for(output_[c], s.coil_current_a[c]));
    if (static_cast<std::size_t>(c) < voltage_v.size()) voltage_v[c] = command_v;
  }
  primed_ = true;
}

void CompensatorController::track(const PlantSignals& s) {
  if (!primed_) return;  // no earlier output to compare the applied command with
  Vector delta(axes_);
  for (int c = 0; c < axes_; ++c) {
    // The applied command answered the previous sample, taken with the previous coil current;
    // δ is measured against the dynamic part only, so the offset never feeds on itself.
    delta[c] = current_for(s.applied_voltage_v[c], last_coil_current_a_[c]) - dynamic_a_[c];
  }
  state_.noalias() += ld_ * delta;
  offset_a_ = offset_decay_ * delta;
}

}  // namespace maglev::core::control
