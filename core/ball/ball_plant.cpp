#include "core/ball/ball_plant.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace maglev::core {
namespace {

constexpr double kVacuumPermeability_h_per_m = 4e-7 * std::numbers::pi;

void require_positive(double value, const char* name) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string("BallParameters.") + name +
                                " must be finite and > 0, got " + std::to_string(value));
  }
}

void require_drive_positive(double value, const char* name) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string("CoilDriveParameters.") + name +
                                " must be finite and > 0, got " + std::to_string(value));
  }
}

}  // namespace

void BallParameters::validate() const {
  require_positive(mass_kg, "mass_kg");
  require_positive(coil_turns, "coil_turns");
  require_positive(core_area_m2, "core_area_m2");
  require_positive(magnetic_path_m, "magnetic_path_m");
  require_positive(relative_permeability, "relative_permeability");
  require_positive(coil_resistance_ohm, "coil_resistance_ohm");
  require_positive(gravity_m_s2, "gravity_m_s2");
  require_positive(operating_gap_m, "operating_gap_m");
  require_positive(support_gap_m, "support_gap_m");
  if (inductance_override_h) require_positive(*inductance_override_h, "inductance_override_h");
  if (!std::isfinite(magnet_face_gap_m) || magnet_face_gap_m < 0.0) {
    throw std::invalid_argument("BallParameters.magnet_face_gap_m must be finite and >= 0");
  }
  if (!(magnet_face_gap_m < operating_gap_m && operating_gap_m < support_gap_m)) {
    throw std::invalid_argument(
        "BallParameters: need magnet_face_gap_m < operating_gap_m < support_gap_m, got " +
        std::to_string(magnet_face_gap_m) + ", " + std::to_string(operating_gap_m) + ", " +
        std::to_string(support_gap_m));
  }
  if (rk4_substeps < 1) throw std::invalid_argument("BallParameters.rk4_substeps must be >= 1");
}

double BallParameters::force_constant_n_m2_per_a2() const {
  return coil_turns * coil_turns * kVacuumPermeability_h_per_m * core_area_m2 / 4.0;
}

double BallParameters::gap_offset_m() const {
  return magnetic_path_m / (2.0 * relative_permeability);
}

double BallParameters::inductance_h() const {
  if (inductance_override_h) return *inductance_override_h;
  return coil_turns * coil_turns * kVacuumPermeability_h_per_m * core_area_m2 /
         (magnetic_path_m / relative_permeability + 2.0 * operating_gap_m);
}

double BallParameters::equilibrium_current_a(double gap_m) const {
  return (gap_m + gap_offset_m()) *
         std::sqrt(mass_kg * gravity_m_s2 / force_constant_n_m2_per_a2());
}

double BallParameters::equilibrium_voltage_v(double gap_m) const {
  return coil_resistance_ohm * equilibrium_current_a(gap_m);
}

double BallParameters::position_stiffness_n_per_m(double gap_m) const {
  const double current_a = equilibrium_current_a(gap_m);
  const double x1_m = gap_m + gap_offset_m();
  return 2.0 * force_constant_n_m2_per_a2() * current_a * current_a / (x1_m * x1_m * x1_m);
}

double BallParameters::current_gain_n_per_a(double gap_m) const {
  const double x1_m = gap_m + gap_offset_m();
  return 2.0 * force_constant_n_m2_per_a2() * equilibrium_current_a(gap_m) / (x1_m * x1_m);
}

double BallParameters::open_loop_unstable_pole_rad_s(double gap_m) const {
  return std::sqrt(position_stiffness_n_per_m(gap_m) / mass_kg);
}

BallPlant::BallPlant(const BallParameters& parameters, const CoilDriveParameters& drive)
    : parameters_(parameters), drive_(drive) {
  parameters_.validate();
  if (drive_.kind == DriveKind::kCurrentAmplifier) {
    require_drive_positive(drive_.transconductance_a_per_v, "transconductance_a_per_v");
    require_drive_positive(drive_.bandwidth_rad_s, "bandwidth_rad_s");
    require_drive_positive(drive_.current_limit_a, "current_limit_a");
    require_drive_positive(drive_.supply_voltage_v, "supply_voltage_v");
  }
  k_over_m_ = parameters_.force_constant_n_m2_per_a2() / parameters_.mass_kg;
  gap_offset_m_ = parameters_.gap_offset_m();
  inductance_h_ = parameters_.inductance_h();
  reset_to_rest();
}

void BallPlant::reset_to_rest() {
  state_ = BallState{parameters_.support_gap_m, 0.0, 0.0};
  disturbance_force_n_ = 0.0;
  time_s_ = 0.0;
}

void BallPlant::reset_to_equilibrium(double gap_m) {
  state_ = BallState{gap_m, 0.0, parameters_.equilibrium_current_a(gap_m)};
  time_s_ = 0.0;
}

Eigen::Vector3d BallPlant::derivative(const Eigen::Vector3d& state, double command_v) const {
  // The force law only holds between the stops; clamping keeps RK4 stages that overshoot the
  // magnet face away from the 1/(x + x0)² singularity.
  const double force_gap_m =
      std::clamp(state[0], parameters_.magnet_face_gap_m, parameters_.support_gap_m);
  const double current_per_gap = state[2] / (force_gap_m + gap_offset_m_);
  return {state[1],
          parameters_.gravity_m_s2 + disturbance_force_n_ / parameters_.mass_kg -
              k_over_m_ * current_per_gap * current_per_gap,
          (drive_.terminal_voltage_v(command_v, state[2], inductance_h_,
                                     parameters_.coil_resistance_ohm) -
           parameters_.coil_resistance_ohm * state[2]) /
              inductance_h_};
}

void BallPlant::advance(std::span<const double> voltage_v, double dt_s) {
  // The command is held over the tick; the drive maps it to a terminal voltage at every RK4 stage,
  // because a current amplifier's output depends on the coil current.
  const double e_v = voltage_v.empty() ? 0.0 : voltage_v[0];
  const double h = dt_s / parameters_.rk4_substeps;
  for (int n = 0; n < parameters_.rk4_substeps; ++n) {
    const Eigen::Vector3d x(state_.gap_m, state_.velocity_m_s, state_.coil_current_a);
    const Eigen::Vector3d k1 = derivative(x, e_v);
    const Eigen::Vector3d k2 = derivative(x + 0.5 * h * k1, e_v);
    const Eigen::Vector3d k3 = derivative(x + 0.5 * h * k2, e_v);
    const Eigen::Vector3d k4 = derivative(x + h * k3, e_v);
    const Eigen::Vector3d next = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    state_ = BallState{next[0], next[1], next[2]};
    enforce_stops();
  }
  time_s_ += dt_s;
}

void BallPlant::enforce_stops() {
  // Inelastic contact: at a stop the ball keeps only velocity pointing back into the free
  // region, so resting on the support under gravity is a fixed point (x stays, v = 0).
  if (state_.gap_m >= parameters_.support_gap_m) {
    state_.gap_m = parameters_.support_gap_m;
    state_.velocity_m_s = std::min(state_.velocity_m_s, 0.0);
  } else if (state_.gap_m <= parameters_.magnet_face_gap_m) {
    state_.gap_m = parameters_.magnet_face_gap_m;
    state_.velocity_m_s = std::max(state_.velocity_m_s, 0.0);
  }
}

void BallPlant::measure(PlantSignals& signals) const {
  signals.channel_count = 1;
  signals.t_s = time_s_;
  signals.gap_m[0] = state_.gap_m;
  signals.coil_current_a[0] = state_.coil_current_a;
}

bool BallPlant::is_landed() const { return state_.gap_m >= parameters_.support_gap_m; }

bool BallPlant::is_at_magnet_face() const { return state_.gap_m <= parameters_.magnet_face_gap_m; }

double BallPlant::equilibrium_current_a(double gap_m) const {
  return parameters_.equilibrium_current_a(gap_m);
}

double BallPlant::equilibrium_voltage_v(double gap_m) const {
  return parameters_.equilibrium_voltage_v(gap_m);
}

double BallPlant::open_loop_unstable_pole_rad_s(double gap_m) const {
  return parameters_.open_loop_unstable_pole_rad_s(gap_m);
}

LinearModel BallPlant::linearize(double gap_m) const {
  const double m = parameters_.mass_kg;
  const double kx = parameters_.position_stiffness_n_per_m(gap_m);
  const double ki = parameters_.current_gain_n_per_a(gap_m);
  const double current_a = parameters_.equilibrium_current_a(gap_m);
  LinearModel model;
  model.A.resize(3, 3);
  model.A << 0.0, 1.0, 0.0, kx / m, 0.0, -ki / m, 0.0, 0.0,
      -parameters_.coil_resistance_ohm / inductance_h_;
  model.B.resize(3, 1);
  model.B << 0.0, 0.0, 1.0 / inductance_h_;
  model.C.resize(1, 3);
  model.C << 1.0, 0.0, 0.0;
  model.D = Eigen::MatrixXd::Zero(1, 1);
  model.x_op.resize(3);
  model.x_op << gap_m, 0.0, current_a;
  model.u_op.resize(1);
  model.u_op << parameters_.coil_resistance_ohm * current_a;
  return model;
}

LinearModel BallPlant::linearize_current_input(double gap_m) const {
  const double m = parameters_.mass_kg;
  LinearModel model;
  model.A.resize(2, 2);
  model.A << 0.0, 1.0, parameters_.position_stiffness_n_per_m(gap_m) / m, 0.0;
  model.B.resize(2, 1);
  model.B << 0.0, -parameters_.current_gain_n_per_a(gap_m) / m;
  model.C.resize(1, 2);
  model.C << 1.0, 0.0;
  model.D = Eigen::MatrixXd::Zero(1, 1);
  model.x_op.resize(2);
  model.x_op << gap_m, 0.0;
  model.u_op.resize(1);
  model.u_op << parameters_.equilibrium_current_a(gap_m);
  return model;
}

LinearModel BallPlant::linearize_command(double gap_m) const {
  const std::array<int, 1> current_state{2};
  return command_linearization(linearize(gap_m), current_state, drive_);
}

}  // namespace maglev::core
