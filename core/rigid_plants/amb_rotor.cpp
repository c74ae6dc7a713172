#include "core/rigid_plants/amb_rotor.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace maglev::core {
namespace {

void require_positive(double value, const char* name) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string("AmbRotorParameters.") + name +
                                " must be finite and > 0, got " + std::to_string(value));
  }
}

void require_non_negative(double value, const char* name) {
  if (!(value >= 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string("AmbRotorParameters.") + name +
                                " must be finite and >= 0, got " + std::to_string(value));
  }
}

}  // namespace

void AmbRotorParameters::validate() const {
  if (dof != 1 && dof != 2) {
    throw std::invalid_argument("AmbRotorParameters.dof must be 1 or 2, got " +
                                std::to_string(dof));
  }
  require_positive(mass_kg, "mass_kg");
  require_positive(ks_n_per_m, "ks_n_per_m");
  require_positive(ki_n_per_a, "ki_n_per_a");
  require_positive(coil_resistance_ohm, "coil_resistance_ohm");
  require_positive(inductance_h, "inductance_h");
  require_positive(nominal_gap_m, "nominal_gap_m");
  require_positive(clearance_m, "clearance_m");
  if (!(clearance_m < nominal_gap_m)) {
    // The touchdown bearing must stop the rotor before it reaches the magnet pole face.
    throw std::invalid_argument("AmbRotorParameters.clearance_m must be < nominal_gap_m");
  }
  require_non_negative(polar_inertia_kg_m2, "polar_inertia_kg_m2");
  require_non_negative(transverse_inertia_kg_m2, "transverse_inertia_kg_m2");
  if (polar_inertia_kg_m2 > 0.0 && !(transverse_inertia_kg_m2 > 0.0)) {
    throw std::invalid_argument(
        "AmbRotorParameters.transverse_inertia_kg_m2 must be > 0 when polar_inertia_kg_m2 > 0");
  }
  if (polar_inertia_kg_m2 > 0.0 && dof != 2) {
    throw std::invalid_argument(
        "AmbRotorParameters.polar_inertia_kg_m2: gyroscopic coupling needs dof = 2");
  }
  require_non_negative(eccentricity_m, "eccentricity_m");
  if (!std::isfinite(unbalance_phase_rad) || !std::isfinite(rotor_speed_rad_s)) {
    throw std::invalid_argument(
        "AmbRotorParameters.unbalance_phase_rad and rotor_speed_rad_s must be finite");
  }
  if (rk4_substeps < 1) throw std::invalid_argument("AmbRotorParameters.rk4_substeps must be >= 1");
}

double AmbRotorParameters::gyroscopic_ratio() const {
  return polar_inertia_kg_m2 > 0.0 ? polar_inertia_kg_m2 / transverse_inertia_kg_m2 : 0.0;
}

double AmbRotorParameters::open_loop_unstable_pole_rad_s() const {
  return std::sqrt(ks_n_per_m / mass_kg);
}

AmbRotorPlant::AmbRotorPlant(const AmbRotorParameters& parameters, const CoilDriveParameters& drive)
    : parameters_(parameters), drive_(drive) {
  parameters_.validate();
  if (parameters_.current_model == AmbCurrentModel::kIdealCurrent &&
      drive_.kind != DriveKind::kCurrentAmplifier) {
    throw std::invalid_argument(
        "AmbRotorPlant: an ideal current drive needs a current_amplifier actuator");
  }
  if (drive_.kind == DriveKind::kCurrentAmplifier &&
      !(drive_.transconductance_a_per_v > 0.0 && drive_.bandwidth_rad_s > 0.0 &&
        drive_.current_limit_a > 0.0 && drive_.supply_voltage_v > 0.0)) {
    throw std::invalid_argument("AmbRotorPlant: current amplifier parameters must all be > 0");
  }
  gyro_ratio_ = parameters_.gyroscopic_ratio();
  reset_to_rest();
}

void AmbRotorPlant::reset_to_rest() {
  state_ = AmbRotorState{};
  state_.position_m[0] = -parameters_.clearance_m;
  disturbance_force_n_ = {};
  speed_rad_s_ = parameters_.rotor_speed_rad_s;
  angle_rad_ = 0.0;
  time_s_ = 0.0;
}

void AmbRotorPlant::reset_to_equilibrium() {
  state_ = AmbRotorState{};
  angle_rad_ = 0.0;
  time_s_ = 0.0;
}

void AmbRotorPlant::set_disturbance_force_n(std::span<const double> force_n) {
  // The interface counts force away from the magnet as positive; the paper's w points towards it.
  for (int c = 0; c < 2; ++c) {
    const bool given = c < parameters_.dof && static_cast<std::size_t>(c) < force_n.size();
    disturbance_force_n_[c] = given ? -force_n[c] : 0.0;
  }
}

std::array<double, 2> AmbRotorPlant::unbalance_force_n() const {
  const double amplitude_n = unbalance_force_amplitude_n();
  const double phase = angle_rad_ + parameters_.unbalance_phase_rad;
  return {amplitude_n * std::cos(phase),
          parameters_.dof == 2 ? amplitude_n * std::sin(phase) : 0.0};
}

double AmbRotorPlant::unbalance_force_amplitude_n() const {
  return parameters_.mass_kg * parameters_.eccentricity_m * speed_rad_s_ * speed_rad_s_;
}

AmbRotorPlant::Vector6 AmbRotorPlant::derivative(const Vector6& x,
                                                 const std::array<double, 2>& command_v,
                                                 double angle_rad) const {
  const double m = parameters_.mass_kg;
  const double unbalance_n = m * parameters_.eccentricity_m * speed_rad_s_ * speed_rad_s_;
  const double phase = angle_rad + parameters_.unbalance_phase_rad;
  const double gyro_rad_s = gyro_ratio_ * speed_rad_s_;
  Vector6 d = Vector6::Zero();
  d[0] = x[2];
  d[2] = (parameters_.ks_n_per_m * x[0] + parameters_.ki_n_per_a * x[4] +
          unbalance_n * std::cos(phase) + disturbance_force_n_[0]) /
             m -
         gyro_rad_s * x[3];
  if (parameters_.dof == 2) {
    d[1] = x[3];
    d[3] = (parameters_.ks_n_per_m * x[1] + parameters_.ki_n_per_a * x[5] +
            unbalance_n * std::sin(phase) + disturbance_force_n_[1]) /
               m +
           gyro_rad_s * x[2];
  }
  if (parameters_.current_model == AmbCurrentModel::kCoil) {
    for (int c = 0; c < parameters_.dof; ++c) {
      const double e_v = drive_.terminal_voltage_v(command_v[c], x[4 + c], parameters_.inductance_h,
                                                   parameters_.coil_resistance_ohm);
      d[4 + c] = (e_v - parameters_.coil_resistance_ohm * x[4 + c]) / parameters_.inductance_h;
    }
  }
  return d;
}

void AmbRotorPlant::currents_from_command(std::span<const double> command_v) {
  for (int c = 0; c < parameters_.dof; ++c) {
    const double u = static_cast<std::size_t>(c) < command_v.size() ? command_v[c] : 0.0;
    state_.current_a[c] = std::clamp(drive_.transconductance_a_per_v * u, -drive_.current_limit_a,
                                     drive_.current_limit_a);
  }
}

void AmbRotorPlant::advance(std::span<const double> voltage_v, double dt_s) {
  std::array<double, 2> command_v{};
  for (int c = 0; c < parameters_.dof; ++c) {
    command_v[c] = static_cast<std::size_t>(c) < voltage_v.size() ? voltage_v[c] : 0.0;
  }
  if (parameters_.current_model == AmbCurrentModel::kIdealCurrent) {
    currents_from_command(voltage_v);
  }
  const double h = dt_s / parameters_.rk4_substeps;
  for (int n = 0; n < parameters_.rk4_substeps; ++n) {
    Vector6 x;
    x << state_.position_m[0], state_.position_m[1], state_.velocity_m_s[0], state_.velocity_m_s[1],
        state_.current_a[0], state_.current_a[1];
    const double a0 = angle_rad_;
    const Vector6 k1 = derivative(x, command_v, a0);
    const Vector6 k2 = derivative(x + 0.5 * h * k1, command_v, a0 + 0.5 * h * speed_rad_s_);
    const Vector6 k3 = derivative(x + 0.5 * h * k2, command_v, a0 + 0.5 * h * speed_rad_s_);
    const Vector6 k4 = derivative(x + h * k3, command_v, a0 + h * speed_rad_s_);
    const Vector6 next = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    state_.position_m = {next[0], next[1]};
    state_.velocity_m_s = {next[2], next[3]};
    state_.current_a = {next[4], next[5]};
    angle_rad_ += h * speed_rad_s_;
    enforce_stops();
  }
  // Keep θ bounded so that cos/sin stay accurate over hours of simulated spin.
  angle_rad_ = std::remainder(angle_rad_, 2.0 * std::numbers::pi);
  time_s_ += dt_s;
}

void AmbRotorPlant::enforce_stops() {
  const double c = parameters_.clearance_m;
  if (parameters_.dof == 1) {
    // Inelastic contact, as for the ball: only velocity back into the clearance survives.
    if (state_.position_m[0] >= c) {
      state_.position_m[0] = c;
      state_.velocity_m_s[0] = std::min(state_.velocity_m_s[0], 0.0);
    } else if (state_.position_m[0] <= -c) {
      state_.position_m[0] = -c;
      state_.velocity_m_s[0] = std::max(state_.velocity_m_s[0], 0.0);
    }
    return;
  }
  const double r = std::hypot(state_.position_m[0], state_.position_m[1]);
  if (r < c) return;
  // Circular touchdown bearing: project onto the circle and drop the outward radial velocity;
  // the tangential velocity (a rolling/sliding rotor) is kept.
  const double nx = state_.position_m[0] / r;
  const double ny = state_.position_m[1] / r;
  state_.position_m = {c * nx, c * ny};
  const double radial = state_.velocity_m_s[0] * nx + state_.velocity_m_s[1] * ny;
  if (radial > 0.0) {
    state_.velocity_m_s[0] -= radial * nx;
    state_.velocity_m_s[1] -= radial * ny;
  }
}

void AmbRotorPlant::measure(PlantSignals& signals) const {
  signals.channel_count = parameters_.dof;
  signals.t_s = time_s_;
  for (int c = 0; c < parameters_.dof; ++c) {
    signals.gap_m[c] = parameters_.nominal_gap_m - state_.position_m[c];
    signals.coil_current_a[c] = state_.current_a[c];
  }
}

bool AmbRotorPlant::is_landed() const {
  const double r = parameters_.dof == 1 ? std::abs(state_.position_m[0])
                                        : std::hypot(state_.position_m[0], state_.position_m[1]);
  // A relative tolerance: the stop projection leaves r = c up to rounding.
  return r >= parameters_.clearance_m * (1.0 - 1e-9);
}

LinearModel AmbRotorPlant::linearize_current_input() const {
  const int n = parameters_.dof;
  const double a0 = parameters_.a0();
  const double b0 = parameters_.b0();
  const double gyro_rad_s = gyro_ratio_ * speed_rad_s_;
  LinearModel model;
  model.A = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  model.B = Eigen::MatrixXd::Zero(2 * n, n);
  model.C = Eigen::MatrixXd::Zero(n, 2 * n);
  model.D = Eigen::MatrixXd::Zero(n, n);
  for (int c = 0; c < n; ++c) {
    model.A(c, n + c) = 1.0;
    model.A(n + c, c) = a0;
    model.B(n + c, c) = b0;
    model.C(c, c) = 1.0;
  }
  if (n == 2) {
    model.A(2, 3) = -gyro_rad_s;
    model.A(3, 2) = gyro_rad_s;
  }
  model.x_op = Eigen::VectorXd::Zero(2 * n);
  model.u_op = Eigen::VectorXd::Zero(n);
  return model;
}

LinearModel AmbRotorPlant::linearize_command_input() const {
  const LinearModel mech = linearize_current_input();
  const int n = parameters_.dof;
  if (parameters_.current_model == AmbCurrentModel::kIdealCurrent) {
    LinearModel model = mech;
    model.B *= drive_.transconductance_a_per_v;
    return model;
  }
  LinearModel model;
  model.A = Eigen::MatrixXd::Zero(3 * n, 3 * n);
  model.A.topLeftCorner(2 * n, 2 * n) = mech.A;
  model.A.block(0, 2 * n, 2 * n, n) = mech.B;
  model.B = Eigen::MatrixXd::Zero(3 * n, n);
  const double L = parameters_.inductance_h;
  const double R = parameters_.coil_resistance_ohm;
  for (int c = 0; c < n; ++c) {
    if (drive_.kind == DriveKind::kVoltage) {
      model.A(2 * n + c, 2 * n + c) = -R / L;
      model.B(2 * n + c, c) = 1.0 / L;
    } else {
      // e = L·ω_a·(G·u − i) + R·i, so L·di/dt = e − R·i = L·ω_a·(G·u − i).
      model.A(2 * n + c, 2 * n + c) = -drive_.bandwidth_rad_s;
      model.B(2 * n + c, c) = drive_.bandwidth_rad_s * drive_.transconductance_a_per_v;
    }
  }
  model.C = Eigen::MatrixXd::Zero(n, 3 * n);
  model.C.leftCols(2 * n) = mech.C;
  model.D = Eigen::MatrixXd::Zero(n, n);
  model.x_op = Eigen::VectorXd::Zero(3 * n);
  model.u_op = Eigen::VectorXd::Zero(n);
  return model;
}

}  // namespace maglev::core
