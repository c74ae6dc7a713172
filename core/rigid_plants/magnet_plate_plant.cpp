#include "core/rigid_plants/magnet_plate_plant.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

namespace maglev::core {
namespace {

constexpr int kMagnets = MagnetPlatePlant::kMagnets;
constexpr int kBounds = 2 * kMagnets;  // support bound of each corner, then face bound of each
// Contact bookkeeping tolerances: a corner within kContact_m of a stop touches it; constraint
// checks allow kFeasible of rounding (metres for positions, m/s for velocities).
constexpr double kContact_m = 1e-12;
constexpr double kFeasible = 1e-13;

void require_positive(double value, const std::string& name) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(name + " must be finite and > 0, got " + std::to_string(value));
  }
}

Eigen::Vector3d gap_jacobian(const std::array<double, 2>& position_m) {
  return {1.0, position_m[0], position_m[1]};
}

// Minimum-Σf² forces on the magnets that balance the weight of the level plate: the static
// problem has four unknowns and three equations (heave, pitch, roll).
Eigen::Vector4d weight_share_n(const MagnetPlateParameters& p) {
  Eigen::Matrix<double, 3, 4> g;
  for (int c = 0; c < kMagnets; ++c) g.col(c) = gap_jacobian(p.magnet_positions_m[c]);
  const Eigen::Vector3d weight(p.mass_kg * p.gravity_m_s2, 0.0, 0.0);
  const Eigen::Matrix3d ggt = g * g.transpose();
  return g.transpose() * ggt.partialPivLu().solve(weight);
}

}  // namespace

MagnetPlateParameters MagnetPlateParameters::plate1() { return MagnetPlateParameters{}; }

MagnetPlateParameters MagnetPlateParameters::plate2() {
  MagnetPlateParameters p;
  p.mass_kg = 0.937;
  p.thickness_m = 0.5e-3;
  return p;
}

void MagnetPlateParameters::validate() const {
  const std::string prefix = "MagnetPlateParameters.";
  require_positive(mass_kg, prefix + "mass_kg");
  require_positive(side_m, prefix + "side_m");
  require_positive(thickness_m, prefix + "thickness_m");
  require_positive(force_constant_n_m2_per_a2, prefix + "force_constant_n_m2_per_a2");
  require_positive(gap_offset_m, prefix + "gap_offset_m");
  require_positive(coil_resistance_ohm, prefix + "coil_resistance_ohm");
  require_positive(inductance_h, prefix + "inductance_h");
  require_positive(gravity_m_s2, prefix + "gravity_m_s2");
  require_positive(operating_gap_m, prefix + "operating_gap_m");
  require_positive(support_gap_m, prefix + "support_gap_m");
  if (!std::isfinite(magnet_face_gap_m) || magnet_face_gap_m < 0.0) {
    throw std::invalid_argument(prefix + "magnet_face_gap_m must be finite and >= 0");
  }
  if (!(magnet_face_gap_m < operating_gap_m && operating_gap_m < support_gap_m)) {
    throw std::invalid_argument(
        prefix + " need magnet_face_gap_m < operating_gap_m < support_gap_m, got " +
        std::to_string(magnet_face_gap_m) + ", " + std::to_string(operating_gap_m) + ", " +
        std::to_string(support_gap_m));
  }
  if (rk4_substeps < 1) throw std::invalid_argument(prefix + "rk4_substeps must be >= 1");
  for (int c = 0; c < kMagnets; ++c) {
    for (const double coordinate_m : magnet_positions_m[c]) {
      if (!std::isfinite(coordinate_m) || std::abs(coordinate_m) > 0.5 * side_m) {
        throw std::invalid_argument(prefix + "magnet_positions_m[" + std::to_string(c) +
                                    "] must lie on the plate (|x|, |y| <= side_m/2)");
      }
    }
  }
  // Any three magnets must span a triangle, or contacts and the static share are degenerate.
  const double min_area_m2 = 1e-6 * side_m * side_m;
  for (int skip = 0; skip < kMagnets; ++skip) {
    Eigen::Matrix3d rows;
    int r = 0;
    for (int c = 0; c < kMagnets; ++c) {
      if (c != skip) rows.row(r++) = gap_jacobian(magnet_positions_m[c]).transpose();
    }
    if (std::abs(rows.determinant()) < 2.0 * min_area_m2) {
      throw std::invalid_argument(prefix + "magnet_positions_m: three magnets are collinear");
    }
  }
  const Eigen::Vector4d share_n = weight_share_n(*this);
  if (share_n.minCoeff() <= 0.0) {
    throw std::invalid_argument(prefix +
                                "magnet_positions_m: a magnet would have to push to hold the "
                                "plate (the centroid must lie inside the magnets)");
  }
}

double MagnetPlateParameters::tilt_inertia_kg_m2() const {
  return mass_kg * (side_m * side_m + thickness_m * thickness_m) / 12.0;
}

double MagnetPlateParameters::per_magnet_equilibrium_current_a(double gap_m) const {
  return (gap_m + gap_offset_m) *
         std::sqrt(per_magnet_mass_kg() * gravity_m_s2 / force_constant_n_m2_per_a2);
}

double MagnetPlateParameters::position_stiffness_n_per_m(double gap_m) const {
  const double current_a = per_magnet_equilibrium_current_a(gap_m);
  const double x1_m = gap_m + gap_offset_m;
  return 2.0 * force_constant_n_m2_per_a2 * current_a * current_a / (x1_m * x1_m * x1_m);
}

double MagnetPlateParameters::current_gain_n_per_a(double gap_m) const {
  const double x1_m = gap_m + gap_offset_m;
  return 2.0 * force_constant_n_m2_per_a2 * per_magnet_equilibrium_current_a(gap_m) / (x1_m * x1_m);
}

double MagnetPlateParameters::open_loop_unstable_pole_rad_s(double gap_m) const {
  return std::sqrt(position_stiffness_n_per_m(gap_m) / per_magnet_mass_kg());
}

MagnetPlatePlant::MagnetPlatePlant(const MagnetPlateParameters& parameters,
                                   const CoilDriveParameters& drive)
    : parameters_(parameters), drive_(drive) {
  parameters_.validate();
  if (drive_.kind == DriveKind::kCurrentAmplifier) {
    require_positive(drive_.transconductance_a_per_v,
                     "CoilDriveParameters.transconductance_a_per_v");
    require_positive(drive_.bandwidth_rad_s, "CoilDriveParameters.bandwidth_rad_s");
    require_positive(drive_.current_limit_a, "CoilDriveParameters.current_limit_a");
    require_positive(drive_.supply_voltage_v, "CoilDriveParameters.supply_voltage_v");
  }
  for (int c = 0; c < kMagnets; ++c) jacobian_[c] = gap_jacobian(parameters_.magnet_positions_m[c]);
  const double tilt_inertia = parameters_.tilt_inertia_kg_m2();
  inverse_mass_ = {1.0 / parameters_.mass_kg, 1.0 / tilt_inertia, 1.0 / tilt_inertia};
  reset_to_rest();
}

void MagnetPlatePlant::reset_to_rest() {
  state_.setZero();
  state_[0] = parameters_.support_gap_m;
  disturbance_force_n_.setZero();
  time_s_ = 0.0;
}

void MagnetPlatePlant::reset_to_equilibrium(double gap_m) {
  state_.setZero();
  state_[0] = gap_m;
  state_.tail<kMagnets>() = equilibrium_currents_a(gap_m);
  time_s_ = 0.0;
}

void MagnetPlatePlant::set_disturbance_force_n(std::span<const double> force_n) {
  for (int c = 0; c < kMagnets; ++c) {
    disturbance_force_n_[c] = c < static_cast<int>(force_n.size()) ? force_n[c] : 0.0;
  }
}

MagnetPlatePlant::MagnetVector MagnetPlatePlant::magnet_gaps_m(const StateVector& state) const {
  const Coordinates q = state.head<3>();
  MagnetVector gaps;
  for (int c = 0; c < kMagnets; ++c) gaps[c] = jacobian_[c].dot(q);
  return gaps;
}

MagnetPlatePlant::StateVector MagnetPlatePlant::derivative(const StateVector& state,
                                                           const MagnetVector& command_v) const {
  const MagnetPlateParameters& p = parameters_;
  const Coordinates q = state.head<3>();
  // Generalised forces on [z, α, β]: weight at the centroid, magnet pull and disturbances at the
  // magnets, each mapped through gap_c = J_c·q (virtual work), all positive gap-increasing.
  Coordinates generalised_force(p.mass_kg * p.gravity_m_s2, 0.0, 0.0);
  StateVector d;
  for (int c = 0; c < kMagnets; ++c) {
    // The force law holds between the stops; clamping keeps RK4 stages that overshoot finite.
    const double gap_m = std::clamp(jacobian_[c].dot(q), p.magnet_face_gap_m, p.support_gap_m);
    const double current_a = state[6 + c];
    const double ratio = current_a / (gap_m + p.gap_offset_m);
    const double pull_n = p.force_constant_n_m2_per_a2 * ratio * ratio;
    generalised_force += (disturbance_force_n_[c] - pull_n) * jacobian_[c];
    const double e_v =
        drive_.terminal_voltage_v(command_v[c], current_a, p.inductance_h, p.coil_resistance_ohm);
    d[6 + c] = (e_v - p.coil_resistance_ohm * current_a) / p.inductance_h;
  }
  d.head<3>() = state.segment<3>(3);
  d.segment<3>(3) = inverse_mass_.cwiseProduct(generalised_force);
  return d;
}

void MagnetPlatePlant::advance(std::span<const double> voltage_v, double dt_s) {
  MagnetVector u = MagnetVector::Zero();
  for (int c = 0; c < kMagnets && c < static_cast<int>(voltage_v.size()); ++c) u[c] = voltage_v[c];
  const double h = dt_s / parameters_.rk4_substeps;
  for (int n = 0; n < parameters_.rk4_substeps; ++n) {
    const StateVector k1 = derivative(state_, u);
    const StateVector k2 = derivative(state_ + 0.5 * h * k1, u);
    const StateVector k3 = derivative(state_ + 0.5 * h * k2, u);
    const StateVector k4 = derivative(state_ + h * k3, u);
    state_ += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    enforce_stops();
  }
  time_s_ += dt_s;
}

MagnetPlatePlant::Coordinates MagnetPlatePlant::project(
    const Coordinates& x, const std::array<Coordinates, 2 * kMagnets>& rows,
    const std::array<double, 2 * kMagnets>& bounds,
    const std::array<bool, 2 * kMagnets>& enabled) const {
  auto worst_violation = [&](const Coordinates& y) {
    double worst = 0.0;
    for (int j = 0; j < kBounds; ++j) {
      if (enabled[j]) worst = std::max(worst, rows[j].dot(y) - bounds[j]);
    }
    return worst;
  };
  if (worst_violation(x) <= kFeasible) return x;  // free flight: the common case
  // min ½(y − x)ᵀM(y − x) s.t. a_j·y ≤ b_j. The QP is strictly convex, so the active set whose
  // equality-constrained solution is feasible with multipliers μ ≥ 0 gives the unique optimum.
  // At most three bounds of distinct corners are independent (any three magnets span a
  // triangle); the two bounds of one corner are never active together (face < support).
  Coordinates best = x;
  double best_score = worst_violation(x);
  std::array<int, 3> set{};
  auto try_set = [&](int size) {
    Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
    Eigen::Matrix3d schur = Eigen::Matrix3d::Identity();  // padded to 3×3: no allocation
    Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
    for (int r = 0; r < size; ++r) {
      a.row(r) = rows[set[r]].transpose();
      rhs[r] = rows[set[r]].dot(x) - bounds[set[r]];
    }
    for (int r = 0; r < size; ++r) {
      for (int s = 0; s < size; ++s) {
        schur(r, s) = (a.row(r).transpose().cwiseProduct(inverse_mass_)).dot(a.row(s).transpose());
      }
    }
    const Eigen::Vector3d mu = schur.partialPivLu().solve(rhs);
    const Coordinates y = x - inverse_mass_.cwiseProduct(a.transpose() * mu);
    const double mu_scale = mu.head(size).cwiseAbs().maxCoeff();
    const double score =
        std::max(worst_violation(y), std::max(0.0, -mu.head(size).minCoeff() - 1e-9 * mu_scale));
    if (score < best_score) {
      best_score = score;
      best = y;
    }
    return score <= kFeasible;
  };
  auto usable = [&](int j, int count) {
    if (!enabled[j]) return false;
    for (int r = 0; r < count; ++r) {
      if (set[r] % kMagnets == j % kMagnets) return false;
    }
    return true;
  };
  for (int j0 = 0; j0 < kBounds; ++j0) {
    if (!usable(j0, 0)) continue;
    set[0] = j0;
    if (try_set(1)) return best;
  }
  for (int j0 = 0; j0 < kBounds; ++j0) {
    if (!usable(j0, 0)) continue;
    set[0] = j0;
    for (int j1 = j0 + 1; j1 < kBounds; ++j1) {
      if (!usable(j1, 1)) continue;
      set[1] = j1;
      if (try_set(2)) return best;
    }
  }
  for (int j0 = 0; j0 < kBounds; ++j0) {
    if (!usable(j0, 0)) continue;
    set[0] = j0;
    for (int j1 = j0 + 1; j1 < kBounds; ++j1) {
      if (!usable(j1, 1)) continue;
      set[1] = j1;
      for (int j2 = j1 + 1; j2 < kBounds; ++j2) {
        if (!usable(j2, 2)) continue;
        set[2] = j2;
        if (try_set(3)) return best;
      }
    }
  }
  return best;  // rounding only: the least-violating candidate
}

void MagnetPlatePlant::enforce_stops() {
  const MagnetPlateParameters& p = parameters_;
  std::array<Coordinates, kBounds> rows;
  std::array<double, kBounds> bounds;
  std::array<bool, kBounds> enabled;
  for (int c = 0; c < kMagnets; ++c) {
    rows[c] = jacobian_[c];  // gap_c ≤ support
    bounds[c] = p.support_gap_m;
    rows[kMagnets + c] = -jacobian_[c];  // gap_c ≥ face
    bounds[kMagnets + c] = -p.magnet_face_gap_m;
  }
  enabled.fill(true);
  const Coordinates q = project(state_.head<3>(), rows, bounds, enabled);
  state_.head<3>() = q;
  // Inelastic contact: a touching corner keeps only velocity back into the free region; the
  // plastic impulse is the mass-metric projection onto that cone (zero bounds on rates).
  bool touching = false;
  for (int c = 0; c < kMagnets; ++c) {
    const double gap_m = jacobian_[c].dot(q);
    enabled[c] = gap_m >= p.support_gap_m - kContact_m;
    enabled[kMagnets + c] = gap_m <= p.magnet_face_gap_m + kContact_m;
    touching = touching || enabled[c] || enabled[kMagnets + c];
  }
  if (!touching) return;
  bounds.fill(0.0);
  state_.segment<3>(3) = project(state_.segment<3>(3), rows, bounds, enabled);
}

void MagnetPlatePlant::measure(PlantSignals& signals) const {
  signals.channel_count = kMagnets;
  signals.t_s = time_s_;
  const MagnetVector gaps = magnet_gaps_m(state_);
  for (int c = 0; c < kMagnets; ++c) {
    signals.gap_m[c] = gaps[c];
    signals.coil_current_a[c] = state_[6 + c];
  }
}

bool MagnetPlatePlant::is_landed() const {
  return magnet_gaps_m(state_).maxCoeff() >= parameters_.support_gap_m - kContact_m;
}

bool MagnetPlatePlant::is_at_magnet_face() const {
  return magnet_gaps_m(state_).minCoeff() <= parameters_.magnet_face_gap_m + kContact_m;
}

MagnetPlatePlant::MagnetVector MagnetPlatePlant::equilibrium_forces_n() const {
  return weight_share_n(parameters_);
}

MagnetPlatePlant::MagnetVector MagnetPlatePlant::equilibrium_currents_a(double gap_m) const {
  const MagnetVector force_n = equilibrium_forces_n();
  MagnetVector current_a;
  for (int c = 0; c < kMagnets; ++c) {
    current_a[c] = (gap_m + parameters_.gap_offset_m) *
                   std::sqrt(force_n[c] / parameters_.force_constant_n_m2_per_a2);
  }
  return current_a;
}

LinearModel MagnetPlatePlant::per_magnet_linearization(double gap_m) const {
  const MagnetPlateParameters& p = parameters_;
  const double m = p.per_magnet_mass_kg();
  LinearModel model;
  model.A.resize(2, 2);
  model.A << 0.0, 1.0, p.position_stiffness_n_per_m(gap_m) / m, 0.0;
  model.B.resize(2, 1);
  model.B << 0.0, -p.current_gain_n_per_a(gap_m) / m;
  model.C.resize(1, 2);
  model.C << 1.0, 0.0;
  model.D = Eigen::MatrixXd::Zero(1, 1);
  model.x_op.resize(2);
  model.x_op << gap_m, 0.0;
  model.u_op.resize(1);
  model.u_op << p.per_magnet_equilibrium_current_a(gap_m);
  return model;
}

LinearModel MagnetPlatePlant::linearize_current_input(double gap_m) const {
  // About the level plate at gap_m with the equilibrium currents I_c: per magnet
  // δf_c = −Kx_c·δgap_c + Ki_c·δi_c with Kx_c = 2kI_c²/(X + x0)³, Ki_c = 2kI_c/(X + x0)², and
  // M·δq̈ = Σ J_cᵀ·(−δf_c).
  const MagnetPlateParameters& p = parameters_;
  const MagnetVector current_a = equilibrium_currents_a(gap_m);
  const double x1_m = gap_m + p.gap_offset_m;
  const double k = p.force_constant_n_m2_per_a2;
  LinearModel model;
  model.A = Eigen::MatrixXd::Zero(6, 6);
  model.B = Eigen::MatrixXd::Zero(6, kMagnets);
  model.C = Eigen::MatrixXd::Zero(kMagnets, 6);
  model.D = Eigen::MatrixXd::Zero(kMagnets, kMagnets);
  model.A.block<3, 3>(0, 3).setIdentity();
  for (int c = 0; c < kMagnets; ++c) {
    const double kx = 2.0 * k * current_a[c] * current_a[c] / (x1_m * x1_m * x1_m);
    const double ki = 2.0 * k * current_a[c] / (x1_m * x1_m);
    const Coordinates minv_jt = inverse_mass_.cwiseProduct(jacobian_[c]);
    model.A.block<3, 3>(3, 0) += kx * minv_jt * jacobian_[c].transpose();
    model.B.block<3, 1>(3, c) = -ki * minv_jt;
    model.C.block<1, 3>(c, 0) = jacobian_[c].transpose();
  }
  model.x_op = Eigen::VectorXd::Zero(6);
  model.x_op[0] = gap_m;
  model.u_op = current_a;
  return model;
}

LinearModel MagnetPlatePlant::linearize(double gap_m) const {
  const LinearModel mechanical = linearize_current_input(gap_m);
  const double r_ohm = parameters_.coil_resistance_ohm;
  const double l_h = parameters_.inductance_h;
  LinearModel model;
  model.A = Eigen::MatrixXd::Zero(10, 10);
  model.A.topLeftCorner<6, 6>() = mechanical.A;
  model.A.block<6, kMagnets>(0, 6) = mechanical.B;  // the currents are now states
  model.B = Eigen::MatrixXd::Zero(10, kMagnets);
  for (int c = 0; c < kMagnets; ++c) {
    model.A(6 + c, 6 + c) = -r_ohm / l_h;
    model.B(6 + c, c) = 1.0 / l_h;
  }
  model.C = Eigen::MatrixXd::Zero(kMagnets, 10);
  model.C.leftCols<6>() = mechanical.C;
  model.D = Eigen::MatrixXd::Zero(kMagnets, kMagnets);
  model.x_op = Eigen::VectorXd::Zero(10);
  model.x_op.head<6>() = mechanical.x_op;
  model.x_op.tail<kMagnets>() = mechanical.u_op;
  model.u_op = r_ohm * mechanical.u_op;
  return model;
}

LinearModel MagnetPlatePlant::linearize_command(double gap_m) const {
  const std::array<int, kMagnets> current_state{6, 7, 8, 9};  // [q (3), q̇ (3), i (4)]
  return command_linearization(linearize(gap_m), current_state, drive_);
}

}  // namespace maglev::core
