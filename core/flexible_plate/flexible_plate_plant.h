#pragma once

#include <Eigen/Dense>
#include <array>
#include <span>
#include <string_view>
#include <vector>

#include "core/coil_drive.h"
#include "core/flexible_plate/permanent_magnet.h"
#include "core/flexible_plate/plate_grid.h"
#include "core/linear_model.h"
#include "core/plant_model.h"

namespace maglev::core::flexible_plate {

/// One electromagnet unit of paper 003 (§4.1): a U-core with two series coils of 1005 turns each
/// (0.5 mm wire) acting on the plate across two pole gaps. With MMF 2N·i over two gaps 2x, B =
/// μ0Ni/x and F = k·(i/(x + x0))² with k = μ0N²S, and L = 2k/(X + x0) at the operating gap X
/// (constant, as for the ball). The pole area S, the iron offset x0 and R are ASSUMED (the paper
/// gives none): S = 1 cm² per pole gives k = 1.27e-4 N·m²/A², i.e. about 0.6 A for a fifth of the
/// plate weight at 5 mm; R = 14 Ω is 2 × 80 m of 0.5 mm copper; L = 0.050 H, L/R = 3.6 ms.
struct ElectromagnetUnitParameters {
  double turns_per_coil = 1005.0;
  double pole_area_m2 = 1e-4;
  double gap_offset_m = 1e-4;  ///< x0: iron reluctance as an equivalent air gap
  double coil_resistance_ohm = 14.0;
  double operating_gap_m = 5e-3;  ///< X, the paper's controlled gap

  double force_constant_n_m2_per_a2() const;
  double inductance_h() const;
};

/// Everything FlexiblePlatePlant needs. Gaps are measured from the (coplanar) magnet faces down to
/// the plate; below each unit a landing stop at landing_gap_m carries the plate when it is not
/// levitated. Permanent magnets act with the constant force of their nominal gap.
struct FlexiblePlatePlantParameters {
  PlateParameters plate;
  ElectromagnetUnitParameters unit;
  std::array<PlanePoint, 5> unit_positions = kPaper003UnitPositions;
  double landing_gap_m = 8e-3;
  double magnet_face_gap_m = 0.0;
  std::vector<PlanePoint> permanent_magnets;
  double permanent_magnet_gap_m = 0.05;
  PermanentMagnetLaw permanent_magnet_law;
  int mode_count = 12;                ///< fixed-interface elastic modes kept
  double modal_damping_ratio = 0.02;  ///< ζ of every flexible mode of the reduced model
  bool static_correction = true;      ///< add the static shape of the distributed load
  int rk4_substeps = 1;               ///< minimum; raised automatically for RK4 stability

  /// Throws std::invalid_argument naming the offending field.
  void validate() const;
};

/// Paper 003's flexible plate as a 5-channel plant. The FDM plate (PlateStatics' grid and K,
/// lumped mass ρh·A_n) is reduced by Craig–Bampton: w = Ψ·u + Φ·q (+ r·c), with u the plate
/// positions at the five units (= the five gaps), Ψ the static constraint modes (K_ff⁻¹ solves with
/// the factor, so Ψ·1 = rigid translation and Ψ spans the rigid modes), Φ the first mode_count
/// modes of the plate supported at the units (supported_plate_modes) and, optionally, r the static
/// deflection of the supported plate under gravity and the permanent magnets, which makes the
/// reduced statics exact instead of truncated. The reduced pencil (K_r, M_r) is diagonalised once
/// to attach modal damping ζ to every flexible mode (rigid modes undamped): C_r = M_r·V·2ζΩ·Vᵀ·M_r.
/// advance() integrates M_r·ẍ + C_r·ẋ + K_r·x = f_r + Σ unit forces, and L·di/dt + R·i = e per
/// unit, with fixed-step RK4 (sub-steps raised so that h·ω_max ≤ 2); unilateral landing and
/// magnet-face stops at the units are exact constraints on u (contact forces solved per stage from
/// the active set; an impact removes the unit's closing velocity, a local, not mass-consistent,
/// projection). All buffers are sized in the constructor: advance() and measure() do not allocate.
class FlexiblePlatePlant final : public PlantModel {
 public:
  static constexpr int kUnits = 5;
  using UnitArray = std::array<double, kUnits>;

  explicit FlexiblePlatePlant(const FlexiblePlatePlantParameters& parameters = {},
                              const CoilDriveParameters& drive = {});

  std::string_view kind() const override { return "flexible_plate"; }
  int channel_count() const override { return kUnits; }
  /// Static rest on the five landing stops (gravity and magnets), currents zero, time 0.
  void reset_to_rest() override;
  void advance(std::span<const double> voltage_v, double dt_s) override;
  void set_disturbance_force_n(std::span<const double> force_n) override;
  void measure(PlantSignals& signals) const override;
  /// True while any unit rests on its landing stop.
  bool is_landed() const override;
  double time_s() const override { return time_s_; }

  const FlexiblePlatePlantParameters& parameters() const { return parameters_; }
  const PlateGrid& grid() const { return grid_; }
  int reduced_order() const { return static_cast<int>(position_.size()); }
  /// Natural frequencies of the reduced free plate [Hz], ascending (three ≈ 0: rigid modes).
  const Eigen::VectorXd& frequencies_hz() const { return frequencies_hz_; }
  /// Reduced coordinates [u (5 gaps); q; c] and their rates; the currents per unit.
  const Eigen::VectorXd& reduced_position() const { return position_; }
  void set_state(const Eigen::VectorXd& position, const Eigen::VectorXd& velocity,
                 const UnitArray& current_a);
  /// Plate position below the magnet-face plane at every node [m] (allocates: not for the loop).
  Eigen::VectorXd position_field_m() const { return basis_ * position_; }
  /// Upward force of each landing stop on the plate at the last evaluation [N].
  const UnitArray& stop_force_n() const { return stop_force_n_; }
  /// Attractive force of each unit at the current state [N].
  UnitArray unit_force_n() const;

  /// Currents that hold the plate still with all five units at gap_m (the plate in static
  /// balance between the units) [A]; throws std::invalid_argument if a unit would have to push.
  UnitArray equilibrium_current_a(double gap_m) const;
  /// Levitated and still at gap_m with the equilibrium currents; time to 0.
  void reset_to_equilibrium(double gap_m);
  /// Voltage-driven linearisation at gap_m: state [x (reduced_order); ẋ; i (5)], input the five
  /// coil voltages, output the five gaps. Each unit adds its negative spring 2F/(X + x0) and
  /// current gain 2F/I on its own gap coordinate; the plate couples them (M_r, K_r, C_r).
  LinearModel linearize(double gap_m) const;
  /// linearize() with the power stage's command as input (core::command_linearization).
  LinearModel linearize_command(double gap_m) const;
  const CoilDriveParameters& drive() const { return drive_; }

 private:
  void derivative(const Eigen::VectorXd& x, const Eigen::VectorXd& v, const UnitArray& i,
                  const UnitArray& e, Eigen::VectorXd& acc, UnitArray& di);
  void enforce_stops();
  // Reduced coordinates with the five units held at gap_m and the rest in static balance.
  Eigen::VectorXd held_position(double gap_m) const;

  FlexiblePlatePlantParameters parameters_;
  CoilDriveParameters drive_;
  PlateGrid grid_;
  Eigen::MatrixXd basis_;  // T: nodes × reduced order
  Eigen::VectorXd frequencies_hz_;
  Eigen::MatrixXd minv_k_, minv_c_, minv_;
  Eigen::VectorXd minv_f_;
  Eigen::VectorXd rest_position_;
  Eigen::MatrixXd kr_;
  Eigen::VectorXd fr_;
  double force_constant_, inductance_h_, omega_max_rad_s_;
  // State.
  Eigen::VectorXd position_, velocity_;
  UnitArray current_a_{};
  std::array<int, kUnits> contact_{};  // +1 landing stop, −1 magnet face, 0 free
  UnitArray stop_force_n_{};
  UnitArray disturbance_force_n_{};  // downward external force at each unit [N]
  double time_s_ = 0.0;
  // RK4 stage buffers.
  Eigen::VectorXd xs_, vs_, kx_[4], kv_[4];
  UnitArray is_{}, ki_[4];
};

}  // namespace maglev::core::flexible_plate
