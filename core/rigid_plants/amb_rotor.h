#pragma once

#include <Eigen/Dense>
#include <array>
#include <span>
#include <string_view>

#include "core/coil_drive.h"
#include "core/linear_model.h"
#include "core/plant_model.h"
#include "core/signals.h"

namespace maglev::core {

/// How the coil current of an AmbRotorPlant follows its command. kCoil: each coil obeys
/// L·di/dt + R·i = e with e from CoilDriveParameters::terminal_voltage_v (voltage amplifier or
/// transconductance stage with bandwidth, current limit and supply). kIdealCurrent: the current
/// equals G·command at once (clamped to the current limit), paper 002 §1's "current-output power
/// amplifier" taken literally; it needs a kCurrentAmplifier drive.
enum class AmbCurrentModel { kCoil, kIdealCurrent };

/// Physical parameters of paper 002's active magnetic bearing (§3, Figs. 1 and 2). The paper gives
/// no numbers, so the defaults are a documented, plausible small test rig: equivalent mass 1 kg at
/// the bearing, negative stiffness ks = 4e4 N/m (open-loop unstable pole √(ks/m) = 200 rad/s),
/// current gain ki = 40 N/A, a 10 mH / 2 Ω control coil (L/R = 5 ms), 0.5 mm nominal air gap and
/// a touchdown bearing that allows ±0.25 mm. The bias flux comes from a permanent magnet (Fig. 1),
/// so the coil carries only the control current: i = 0 holds the rotor at the nominal position
/// when no external force acts (the weight is part of the operating point). Unbalance: ε = 10 µm,
/// phase γ = 0, gyroscopic ratio Ip/It = 0.3 (a disc-like rotor) when enabled.
struct AmbRotorParameters {
  int dof = 1;                       ///< 1: one axis x (Fig. 1); 2: radial x and y (Fig. 2)
  double mass_kg = 1.0;              ///< m, equivalent mass at the bearing [kg]
  double ks_n_per_m = 4.0e4;         ///< ks > 0, negative magnetic stiffness [N/m]
  double ki_n_per_a = 40.0;          ///< ki > 0, force per ampere of control current [N/A]
  double coil_resistance_ohm = 2.0;  ///< R of each control coil [Ω]
  double inductance_h = 0.01;        ///< L of each control coil [H]
  double nominal_gap_m = 5.0e-4;     ///< air gap at zero displacement [m]
  double clearance_m = 2.5e-4;       ///< touchdown-bearing clearance: |x| ≤ c (radial for 2-DOF)
  double polar_inertia_kg_m2 = 0.0;  ///< Ip; 0 disables the gyroscopic coupling
  double transverse_inertia_kg_m2 = 0.0;  ///< It (> 0 when Ip > 0)
  double eccentricity_m = 1.0e-5;         ///< ε, mass-centre offset of the unbalance [m]
  double unbalance_phase_rad = 0.0;       ///< γ of eqs. (9)–(10) [rad]
  double rotor_speed_rad_s = 0.0;         ///< ω at reset [rad/s]
  AmbCurrentModel current_model = AmbCurrentModel::kCoil;
  int rk4_substeps = 2;  ///< RK4 sub-steps per advance()

  /// Throws std::invalid_argument naming the offending field.
  void validate() const;
  /// Ip/It, the factor of the gyroscopic term (0 when disabled) [-].
  double gyroscopic_ratio() const;
  /// √(ks/m) [rad/s], the open-loop unstable pole of each axis.
  double open_loop_unstable_pole_rad_s() const;
  /// a0 = ks/m, b0 = ki/m, d0 = 1/m of eq. (5).
  double a0() const { return ks_n_per_m / mass_kg; }
  double b0() const { return ki_n_per_a / mass_kg; }
  double d0() const { return 1.0 / mass_kg; }
};

/// Explicit state of the rotor at its bearing, in the paper's coordinates: x (and y) is the
/// displacement from the operating point TOWARDS the axis's magnet, so the gap is nominal − x.
struct AmbRotorState {
  std::array<double, 2> position_m{};    ///< x, y [m] (y unused for dof = 1)
  std::array<double, 2> velocity_m_s{};  ///< ẋ, ẏ [m/s]
  std::array<double, 2> current_a{};     ///< control currents i_x, i_y [A]
};

/// Paper 002's linearised active magnetic bearing as a 1- or 2-channel plant. Each axis obeys
/// eq. (7)–(8) with the gyroscopic extension m·ẍ_c − j·(Ip/It)·m·ω·ẋ_c = ks·x_c + ki·i_c + w_c in
/// the complex variables of eqs. (11)–(14) (the forward nutation at +(Ip/It)·ω of a spinning
/// rotor; the paper's eq. (18) that states it is lost in the text). The external force w_c is the
/// rotating unbalance m·ε·ω²·e^{j(θ + γ)} of eqs. (9)–(10)/(13) with θ the rotor angle, integrated
/// as dθ/dt = ω so its phase is continuous when set_rotor_speed_rad_s() changes ω, plus the force
/// set with set_disturbance_force_n() (for dof = 1 only the real part, the x component, acts).
/// Channels: channel c reports gap_c = nominal_gap − x_c, i.e. PlantSignals' "positive away from
/// the magnet", and the disturbance force of channel c is positive away from the magnet (w = −F).
/// Coil currents follow AmbCurrentModel. Touchdown bearing: |x| ≤ c (dof 1) or |x_c| ≤ c (dof 2,
/// a circular clearance); contact is inelastic (the radial velocity into the stop is removed).
/// Rest is on the stop at x = −c (gap nominal + c), currents 0. RK4 with fixed sub-steps; no
/// allocation in advance() or measure().
class AmbRotorPlant final : public PlantModel {
 public:
  AmbRotorPlant(const AmbRotorParameters& parameters = {}, const CoilDriveParameters& drive = {});

  std::string_view kind() const override { return "amb_rotor"; }
  int channel_count() const override { return parameters_.dof; }
  void reset_to_rest() override;
  void advance(std::span<const double> voltage_v, double dt_s) override;
  void set_disturbance_force_n(std::span<const double> force_n) override;
  void measure(PlantSignals& signals) const override;
  /// True while the rotor touches its touchdown bearing.
  bool is_landed() const override;
  double time_s() const override { return time_s_; }

  /// Levitated and still at x = 0 with zero current; time to 0, rotor angle to 0.
  void reset_to_equilibrium();
  void set_state(const AmbRotorState& state) { state_ = state; }
  const AmbRotorState& state() const { return state_; }
  const AmbRotorParameters& parameters() const { return parameters_; }
  const CoilDriveParameters& drive() const { return drive_; }

  /// Changes ω from now on; the rotor angle θ (and so the unbalance phase) stays continuous.
  void set_rotor_speed_rad_s(double speed_rad_s) { speed_rad_s_ = speed_rad_s; }
  double rotor_speed_rad_s() const { return speed_rad_s_; }
  /// θ, the rotor angle since reset [rad].
  double rotor_angle_rad() const { return angle_rad_; }
  /// The unbalance force at the current instant, paper coordinates [N]: (w_x, w_y).
  std::array<double, 2> unbalance_force_n() const;
  /// m·ε·ω² [N], the magnitude of the unbalance force at the current speed.
  double unbalance_force_amplitude_n() const;

  /// Current-input model (the paper's §3): state [x, ẋ] (dof 1) or [x, y, ẋ, ẏ] (dof 2) in paper
  /// coordinates, input the control currents, output the displacements x (gap deviation is −x).
  /// Includes the gyroscopic coupling at the present rotor speed. x_op = 0, u_op = 0.
  LinearModel linearize_current_input() const;
  /// Command-input model with the plant's drive: for kCoil, state [positions, velocities,
  /// currents], input the per-channel commands (terminal voltage, or amplifier input whose
  /// unsaturated loop gives di/dt = ω_a·(G·u − i)); for kIdealCurrent the current-input model with
  /// B scaled by G. Output the displacements x. x_op = 0, u_op = 0.
  LinearModel linearize_command_input() const;

 private:
  using Vector6 = Eigen::Matrix<double, 6, 1>;
  Vector6 derivative(const Vector6& state, const std::array<double, 2>& command_v,
                     double angle_rad) const;
  void enforce_stops();
  void currents_from_command(std::span<const double> command_v);

  AmbRotorParameters parameters_;
  CoilDriveParameters drive_;
  double gyro_ratio_;
  AmbRotorState state_;
  std::array<double, 2> disturbance_force_n_{};  // paper coordinates (towards the magnet)
  double speed_rad_s_ = 0.0;
  double angle_rad_ = 0.0;
  double time_s_ = 0.0;
};

}  // namespace maglev::core
