#include "core/flexible_plate/flexible_plate_plant.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "core/flexible_plate/plate_modes.h"
#include "core/flexible_plate/plate_statics.h"

namespace maglev::core::flexible_plate {
namespace {

constexpr double kMu0_h_per_m = 4e-7 * std::numbers::pi;
// A unit stays in contact while its closing speed is below this [m/s]: the constrained
// acceleration is zero only to rounding, and a flickering active set would be a real error.
constexpr double kContactSpeedTolerance_m_s = 1e-9;

}  // namespace

double ElectromagnetUnitParameters::force_constant_n_m2_per_a2() const {
  return kMu0_h_per_m * turns_per_coil * turns_per_coil * pole_area_m2;
}

double ElectromagnetUnitParameters::inductance_h() const {
  return 2.0 * force_constant_n_m2_per_a2() / (operating_gap_m + gap_offset_m);
}

void FlexiblePlatePlantParameters::validate() const {
  plate.validate();
  permanent_magnet_law.validate();
  const auto positive = [](double v, const char* name) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      throw std::invalid_argument(std::string("FlexiblePlatePlantParameters.") + name +
                                  " must be finite and > 0");
    }
  };
  positive(unit.turns_per_coil, "unit.turns_per_coil");
  positive(unit.pole_area_m2, "unit.pole_area_m2");
  positive(unit.gap_offset_m, "unit.gap_offset_m");
  positive(unit.coil_resistance_ohm, "unit.coil_resistance_ohm");
  positive(unit.operating_gap_m, "unit.operating_gap_m");
  positive(landing_gap_m, "landing_gap_m");
  positive(permanent_magnet_gap_m, "permanent_magnet_gap_m");
  if (!(magnet_face_gap_m >= 0.0 && magnet_face_gap_m < landing_gap_m)) {
    throw std::invalid_argument(
        "FlexiblePlatePlantParameters: need 0 <= magnet_face_gap_m < landing_gap_m");
  }
  if (mode_count < 1) throw std::invalid_argument("FlexiblePlatePlantParameters.mode_count < 1");
  if (!(modal_damping_ratio >= 0.0 && modal_damping_ratio < 1.0)) {
    throw std::invalid_argument("FlexiblePlatePlantParameters.modal_damping_ratio not in [0, 1)");
  }
  if (rk4_substeps < 1) throw std::invalid_argument("FlexiblePlatePlantParameters.rk4_substeps");
}

FlexiblePlatePlant::FlexiblePlatePlant(const FlexiblePlatePlantParameters& parameters,
                                       const CoilDriveParameters& drive)
    : parameters_(parameters), drive_(drive), grid_((parameters.validate(), parameters.plate)) {
  const PlateStatics statics(grid_, parameters_.unit_positions);
  const Eigen::SparseMatrix<double>& k = statics.stiffness();
  const Eigen::VectorXd mass = grid_.parameters().areal_mass_kg_m2() * grid_.nodal_area_m2();
  const Eigen::VectorXd load =
      grid_.self_weight_load_n() + permanent_magnet_load_n(grid_, parameters_.permanent_magnet_law,
                                                           parameters_.permanent_magnets,
                                                           parameters_.permanent_magnet_gap_m);

  // Constraint modes: unit displacement at one unit, the others held, the plate in static balance.
  const std::vector<int>& free = statics.free_nodes();
  const int nf = static_cast<int>(free.size());
  Eigen::MatrixXd rhs(nf, kUnits);
  for (int c = 0; c < kUnits; ++c) {
    const Eigen::VectorXd col =
        k * Eigen::VectorXd::Unit(grid_.node_count(), statics.support_nodes()[c]);
    for (int r = 0; r < nf; ++r) rhs(r, c) = -col[free[r]];
  }
  const Eigen::MatrixXd psi_free = statics.solve_reduced(rhs);
  const PlateModes modes = supported_plate_modes(statics, parameters_.mode_count);
  Eigen::VectorXd correction;
  if (parameters_.static_correction) {
    const Eigen::VectorXd w = statics.solve(load).deflection_m;
    correction = w - modes.shape * (modes.shape.transpose() * mass.cwiseProduct(w));
    const double norm = std::sqrt(correction.dot(mass.cwiseProduct(correction)));
    if (norm > 1e-9 * std::sqrt(w.dot(mass.cwiseProduct(w)))) {
      correction /= norm;
    } else {
      correction.resize(0);  // the modes already contain it
    }
  }
  const int nr = kUnits + parameters_.mode_count + (correction.size() > 0 ? 1 : 0);
  basis_ = Eigen::MatrixXd::Zero(grid_.node_count(), nr);
  for (int c = 0; c < kUnits; ++c) {
    basis_(statics.support_nodes()[c], c) = 1.0;
    for (int r = 0; r < nf; ++r) basis_(free[r], c) = psi_free(r, c);
  }
  basis_.middleCols(kUnits, parameters_.mode_count) = modes.shape;
  if (correction.size() > 0) basis_.col(nr - 1) = correction;

  const Eigen::MatrixXd kt = k * basis_;
  Eigen::MatrixXd kr = basis_.transpose() * kt;
  Eigen::MatrixXd mr = basis_.transpose() * mass.asDiagonal() * basis_;
  kr = 0.5 * (kr + kr.transpose()).eval();
  mr = 0.5 * (mr + mr.transpose()).eval();
  const Eigen::VectorXd fr = basis_.transpose() * load;

  // Modal damping on the reduced free plate; the three rigid modes (ω ≈ 0) get none.
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> eig(kr, mr);
  const Eigen::VectorXd omega = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  frequencies_hz_ = omega / (2.0 * std::numbers::pi);
  omega_max_rad_s_ = omega.maxCoeff();
  const Eigen::MatrixXd mv = mr * eig.eigenvectors();
  const Eigen::MatrixXd cr =
      mv * (2.0 * parameters_.modal_damping_ratio * omega).asDiagonal() * mv.transpose();
  minv_ = mr.llt().solve(Eigen::MatrixXd::Identity(nr, nr));
  minv_k_ = minv_ * kr;
  minv_c_ = minv_ * cr;
  minv_f_ = minv_ * fr;

  kr_ = kr;
  fr_ = fr;
  rest_position_ = held_position(parameters_.landing_gap_m);

  force_constant_ = parameters_.unit.force_constant_n_m2_per_a2();
  inductance_h_ = parameters_.unit.inductance_h();
  xs_.resize(nr);
  vs_.resize(nr);
  for (int s = 0; s < 4; ++s) {
    kx_[s].resize(nr);
    kv_[s].resize(nr);
  }
  reset_to_rest();
}

Eigen::VectorXd FlexiblePlatePlant::held_position(double gap_m) const {
  const int nr = static_cast<int>(fr_.size());
  const int nq = nr - kUnits;
  Eigen::VectorXd x = Eigen::VectorXd::Constant(nr, gap_m);
  const Eigen::VectorXd bq = fr_.tail(nq) - kr_.bottomLeftCorner(nq, kUnits) * x.head(kUnits);
  x.tail(nq) = kr_.bottomRightCorner(nq, nq).ldlt().solve(bq);
  return x;
}

FlexiblePlatePlant::UnitArray FlexiblePlatePlant::equilibrium_current_a(double gap_m) const {
  if (!(gap_m > parameters_.magnet_face_gap_m && gap_m < parameters_.landing_gap_m)) {
    throw std::invalid_argument("FlexiblePlatePlant: equilibrium gap must lie between the stops");
  }
  // The unit forces are what the five held coordinates need beyond the plate's own balance.
  const Eigen::VectorXd x = held_position(gap_m);
  const Eigen::VectorXd residual = fr_ - kr_ * x;
  UnitArray current{};
  for (int c = 0; c < kUnits; ++c) {
    if (!(residual[c] > 0.0)) {
      throw std::invalid_argument("FlexiblePlatePlant: unit " + std::to_string(c) +
                                  " would have to push to hold the plate");
    }
    current[c] = std::sqrt(residual[c] / force_constant_) * (gap_m + parameters_.unit.gap_offset_m);
  }
  return current;
}

void FlexiblePlatePlant::reset_to_equilibrium(double gap_m) {
  const UnitArray current = equilibrium_current_a(gap_m);
  position_ = held_position(gap_m);
  velocity_ = Eigen::VectorXd::Zero(position_.size());
  current_a_ = current;
  time_s_ = 0.0;
  enforce_stops();
}

LinearModel FlexiblePlatePlant::linearize(double gap_m) const {
  const UnitArray current = equilibrium_current_a(gap_m);
  const int nr = reduced_order();
  const int n = 2 * nr + kUnits;
  const double l = inductance_h_;
  LinearModel model;
  model.A = Eigen::MatrixXd::Zero(n, n);
  model.A.block(0, nr, nr, nr).setIdentity();
  model.A.block(nr, 0, nr, nr) = -minv_k_;
  model.A.block(nr, nr, nr, nr) = -minv_c_;
  model.B = Eigen::MatrixXd::Zero(n, kUnits);
  model.C = Eigen::MatrixXd::Zero(kUnits, n);
  model.D = Eigen::MatrixXd::Zero(kUnits, kUnits);
  model.x_op = Eigen::VectorXd::Zero(n);
  model.x_op.head(nr) = held_position(gap_m);
  model.u_op.resize(kUnits);
  for (int c = 0; c < kUnits; ++c) {
    const double x1 = gap_m + parameters_.unit.gap_offset_m;
    const double force = force_constant_ * std::pow(current[c] / x1, 2);
    // Downward-positive: the pull (−F) weakens as the gap grows, and grows with the current.
    model.A.block(nr, c, nr, 1) += (2.0 * force / x1) * minv_.col(c);
    model.A.block(nr, 2 * nr + c, nr, 1) = (-2.0 * force / current[c]) * minv_.col(c);
    model.A(2 * nr + c, 2 * nr + c) = -parameters_.unit.coil_resistance_ohm / l;
    model.B(2 * nr + c, c) = 1.0 / l;
    model.C(c, c) = 1.0;
    model.x_op[2 * nr + c] = current[c];
    model.u_op[c] = parameters_.unit.coil_resistance_ohm * current[c];
  }
  return model;
}

LinearModel FlexiblePlatePlant::linearize_command(double gap_m) const {
  const int first_current = 2 * reduced_order();
  std::array<int, kUnits> current_state{};
  for (int c = 0; c < kUnits; ++c) current_state[c] = first_current + c;
  return command_linearization(linearize(gap_m), current_state, drive_);
}

void FlexiblePlatePlant::reset_to_rest() {
  position_ = rest_position_;
  velocity_ = Eigen::VectorXd::Zero(position_.size());
  current_a_.fill(0.0);
  contact_.fill(1);
  disturbance_force_n_.fill(0.0);
  time_s_ = 0.0;
  UnitArray di;
  const UnitArray zero{};
  derivative(position_, velocity_, current_a_, zero, kv_[0], di);  // fills stop_force_n_
}

void FlexiblePlatePlant::set_state(const Eigen::VectorXd& position, const Eigen::VectorXd& velocity,
                                   const UnitArray& current_a) {
  if (position.size() != position_.size() || velocity.size() != velocity_.size()) {
    throw std::invalid_argument("FlexiblePlatePlant::set_state: size != reduced_order()");
  }
  position_ = position;
  velocity_ = velocity;
  current_a_ = current_a;
  enforce_stops();
}

FlexiblePlatePlant::UnitArray FlexiblePlatePlant::unit_force_n() const {
  UnitArray f{};
  for (int c = 0; c < kUnits; ++c) {
    const double gap =
        std::clamp(position_[c], parameters_.magnet_face_gap_m, parameters_.landing_gap_m);
    const double r = current_a_[c] / (gap + parameters_.unit.gap_offset_m);
    f[c] = force_constant_ * r * r;
  }
  return f;
}

void FlexiblePlatePlant::derivative(const Eigen::VectorXd& x, const Eigen::VectorXd& v,
                                    const UnitArray& i, const UnitArray& e, Eigen::VectorXd& acc,
                                    UnitArray& di) {
  acc = minv_f_;
  acc.noalias() -= minv_k_ * x;
  acc.noalias() -= minv_c_ * v;
  for (int c = 0; c < kUnits; ++c) {
    // The force law holds between the stops; clamping keeps overshooting stages finite.
    const double gap = std::clamp(x[c], parameters_.magnet_face_gap_m, parameters_.landing_gap_m);
    const double r = i[c] / (gap + parameters_.unit.gap_offset_m);
    // Attraction pulls toward the faces (−); the disturbance is positive downward.
    acc += (disturbance_force_n_[c] - force_constant_ * r * r) * minv_.col(c);
    const double r_ohm = parameters_.unit.coil_resistance_ohm;
    di[c] = (drive_.terminal_voltage_v(e[c], i[c], inductance_h_, r_ohm) - r_ohm * i[c]) /
            inductance_h_;
  }
  // Contact: find downward-positive stop forces λ on the active units with ü_S = 0, dropping any
  // unit whose stop would have to pull (at most kUnits passes).
  std::array<int, kUnits> active = contact_;
  Eigen::Matrix<double, kUnits, 1> lambda = Eigen::Matrix<double, kUnits, 1>::Zero();
  for (int pass = 0; pass < kUnits; ++pass) {
    Eigen::Matrix<double, kUnits, kUnits> g = Eigen::Matrix<double, kUnits, kUnits>::Identity();
    Eigen::Matrix<double, kUnits, 1> rhs = Eigen::Matrix<double, kUnits, 1>::Zero();
    bool any = false;
    for (int a = 0; a < kUnits; ++a) {
      if (active[a] == 0) continue;
      any = true;
      rhs[a] = -acc[a];
      for (int b = 0; b < kUnits; ++b) {
        if (active[b] != 0) g(a, b) = minv_(a, b);
      }
    }
    if (!any) {
      lambda.setZero();
      break;
    }
    lambda = g.ldlt().solve(rhs);
    int worst = -1;
    double worst_value = 0.0;
    for (int a = 0; a < kUnits; ++a) {
      // Landing stop pushes up (λ ≤ 0); magnet face pushes down (λ ≥ 0).
      const double wrong = active[a] * lambda[a];
      if (wrong > worst_value) {
        worst_value = wrong;
        worst = a;
      }
    }
    if (worst < 0) break;
    active[worst] = 0;
    lambda.setZero();
  }
  for (int a = 0; a < kUnits; ++a) {
    if (active[a] != 0) acc += lambda[a] * minv_.col(a);
    stop_force_n_[a] = active[a] > 0 ? -lambda[a] : 0.0;
  }
}

void FlexiblePlatePlant::set_disturbance_force_n(std::span<const double> force_n) {
  for (int c = 0; c < kUnits; ++c)
    disturbance_force_n_[c] = c < static_cast<int>(force_n.size()) ? force_n[c] : 0.0;
}

void FlexiblePlatePlant::advance(std::span<const double> voltage_v, double dt_s) {
  UnitArray e{};
  for (int c = 0; c < kUnits && c < static_cast<int>(voltage_v.size()); ++c) e[c] = voltage_v[c];
  // RK4 is stable for h·ω ≤ 2.8 on undamped modes; keep a margin.
  const int substeps = std::max(parameters_.rk4_substeps,
                                static_cast<int>(std::ceil(dt_s * omega_max_rad_s_ / 2.0)));
  const double h = dt_s / substeps;
  for (int n = 0; n < substeps; ++n) {
    derivative(position_, velocity_, current_a_, e, kv_[0], ki_[0]);
    kx_[0] = velocity_;
    const double step[3] = {0.5 * h, 0.5 * h, h};
    for (int s = 1; s < 4; ++s) {
      xs_ = position_ + step[s - 1] * kx_[s - 1];
      vs_ = velocity_ + step[s - 1] * kv_[s - 1];
      for (int c = 0; c < kUnits; ++c) is_[c] = current_a_[c] + step[s - 1] * ki_[s - 1][c];
      kx_[s] = vs_;
      derivative(xs_, vs_, is_, e, kv_[s], ki_[s]);
    }
    position_ += (h / 6.0) * (kx_[0] + 2.0 * kx_[1] + 2.0 * kx_[2] + kx_[3]);
    velocity_ += (h / 6.0) * (kv_[0] + 2.0 * kv_[1] + 2.0 * kv_[2] + kv_[3]);
    for (int c = 0; c < kUnits; ++c) {
      current_a_[c] += (h / 6.0) * (ki_[0][c] + 2.0 * ki_[1][c] + 2.0 * ki_[2][c] + ki_[3][c]);
    }
    enforce_stops();
  }
  time_s_ += dt_s;
}

void FlexiblePlatePlant::enforce_stops() {
  for (int c = 0; c < kUnits; ++c) {
    if (position_[c] >= parameters_.landing_gap_m) {
      position_[c] = parameters_.landing_gap_m;
      velocity_[c] = std::min(velocity_[c], 0.0);
    } else if (position_[c] <= parameters_.magnet_face_gap_m) {
      position_[c] = parameters_.magnet_face_gap_m;
      velocity_[c] = std::max(velocity_[c], 0.0);
    }
    const bool on_landing =
        position_[c] >= parameters_.landing_gap_m && velocity_[c] > -kContactSpeedTolerance_m_s;
    const bool on_face =
        position_[c] <= parameters_.magnet_face_gap_m && velocity_[c] < kContactSpeedTolerance_m_s;
    contact_[c] = on_landing ? 1 : (on_face ? -1 : 0);
    if (contact_[c] != 0) velocity_[c] = 0.0;
  }
}

void FlexiblePlatePlant::measure(PlantSignals& signals) const {
  signals.channel_count = kUnits;
  signals.t_s = time_s_;
  for (int c = 0; c < kUnits; ++c) {
    signals.gap_m[c] = position_[c];
    signals.coil_current_a[c] = current_a_[c];
  }
}

bool FlexiblePlatePlant::is_landed() const {
  for (int c = 0; c < kUnits; ++c) {
    if (position_[c] >= parameters_.landing_gap_m) return true;
  }
  return false;
}

}  // namespace maglev::core::flexible_plate
