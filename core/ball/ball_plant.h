#pragma once

#include <Eigen/Dense>
#include <optional>
#include <span>
#include <string_view>

#include "core/coil_drive.h"
#include "core/linear_model.h"
#include "core/plant_model.h"
#include "core/signals.h"

namespace maglev::core {

/// Physical parameters of paper 000's rig (Table 1): a steel ball of mass m under one
/// electromagnet, gap x positive downward from the magnet face. Derived quantities follow the
/// checked errata (seeds README): k = N²μ0S/4, x0 = l/(2μs), L = N²μ0S/(l/μs + 2X). The coil
/// inductance is a constant (paper assumption 5: L is constant near the operating point); it is
/// evaluated at operating_gap_m unless inductance_override_h replaces it (Table 1 prints 0.0291 H).
/// A gap-dependent L would also add a back-EMF term (dL/dx)·ẋ·i that the paper's model omits, so a
/// constant L keeps the simulator and the paper's linearisation the same model.
struct BallParameters {
  double mass_kg = 0.8;
  double coil_turns = 500.0;
  double core_area_m2 = 3e-4;
  double magnetic_path_m = 0.1;
  double relative_permeability = 3000.0;
  double coil_resistance_ohm = 10.0;
  double gravity_m_s2 = 9.8;
  double operating_gap_m = 1.6e-3;              ///< design operating point X
  double support_gap_m = 3.0e-3;                ///< where the ball rests when not levitated
  double magnet_face_gap_m = 0.0;               ///< mechanical stop at the magnet face
  std::optional<double> inductance_override_h;  ///< replaces the derived L when set
  int rk4_substeps = 4;                         ///< RK4 sub-steps per advance()

  /// Throws std::invalid_argument naming the offending field.
  void validate() const;

  /// k = N²μ0S/4 [N·m²/A²]: force = k·(i/(x + x0))².
  double force_constant_n_m2_per_a2() const;
  /// x0 = l/(2μs) [m]: iron path reluctance expressed as an equivalent air gap.
  double gap_offset_m() const;
  /// Constant coil inductance used by the model [H].
  double inductance_h() const;
  /// Current that holds the ball still at gap_m: (gap + x0)·sqrt(m·g/k) [A].
  double equilibrium_current_a(double gap_m) const;
  /// R·I_eq(gap) [V].
  double equilibrium_voltage_v(double gap_m) const;
  /// Kx = 2kI²/(X+x0)³ [N/m], the negative magnetic spring at gap_m (I = I_eq).
  double position_stiffness_n_per_m(double gap_m) const;
  /// Ki = 2kI/(X+x0)² [N/A], force change per ampere at gap_m (I = I_eq).
  double current_gain_n_per_a(double gap_m) const;
  /// sqrt(Kx/m) [rad/s], the open-loop unstable pole at gap_m.
  double open_loop_unstable_pole_rad_s(double gap_m) const;
};

/// Explicit physical state of the ball rig.
struct BallState {
  double gap_m = 0.0;         ///< positive downward, away from the magnet face
  double velocity_m_s = 0.0;  ///< d(gap)/dt
  double coil_current_a = 0.0;
};

/// Nonlinear simulator of paper 000's ball: m·ẍ = m·g − k·(i/(x + x0))², L·di/dt + R·i = e, with
/// an inelastic mechanical stop at the support (below) and at the magnet face (above). The force
/// uses i², so negative current attracts as well. advance() integrates with fixed-step RK4
/// sub-steps and clamps the state at the stops after each sub-step (the force law is evaluated
/// at the gap clamped to the free region, so RK4 stages that overshoot a stop stay finite). The
/// linearisations about a gap give the paper's models: voltage input (state x, ẋ, i; eq. 11–12)
/// and current input (state x, ẋ; the current-feedback amplifier of §3). One channel. The power
/// stage is configuration: advance() takes the controller's command and `drive` turns it into the
/// coil's terminal voltage (the command itself for a voltage drive; a saturated transconductance
/// stage for a current amplifier), so the coil equation, and with it slew limiting by the
/// supply, stays in the model whatever the rig's actuator is.
class BallPlant final : public PlantModel {
 public:
  explicit BallPlant(const BallParameters& parameters = {}, const CoilDriveParameters& drive = {});

  std::string_view kind() const override { return "ball"; }
  int channel_count() const override { return 1; }
  void reset_to_rest() override;
  void advance(std::span<const double> voltage_v, double dt_s) override;
  void set_disturbance_force_n(std::span<const double> force_n) override {
    disturbance_force_n_ = force_n.empty() ? 0.0 : force_n[0];
  }
  void measure(PlantSignals& signals) const override;
  bool is_landed() const override;
  double time_s() const override { return time_s_; }

  /// Levitated and still at gap_m with the equilibrium current; time to 0.
  void reset_to_equilibrium(double gap_m);
  void set_state(const BallState& state) { state_ = state; }
  const BallState& state() const { return state_; }
  bool is_at_magnet_face() const;
  const BallParameters& parameters() const { return parameters_; }

  const CoilDriveParameters& drive() const { return drive_; }

  /// Free-flight derivative d/dt [gap, velocity, current] at the given state and command (no
  /// contact forces; the gap in the force law is clamped to the free region). The command is the
  /// coil voltage for a voltage drive and the amplifier input for a current amplifier [V].
  Eigen::Vector3d derivative(const Eigen::Vector3d& state, double command_v) const;

  double equilibrium_current_a(double gap_m) const;
  double equilibrium_voltage_v(double gap_m) const;
  double open_loop_unstable_pole_rad_s(double gap_m) const;

  /// Voltage-driven 3-state model at equilibrium at gap_m: state [x, ẋ, i], input e, output x.
  /// A = [[0,1,0],[Kx/m,0,−Ki/m],[0,0,−R/L]], B = [0;0;1/L], C = [1,0,0], D = 0.
  LinearModel linearize(double gap_m) const;
  /// Current-driven 2-state model (ideal current amplifier): state [x, ẋ], input i, output x.
  /// A = [[0,1],[Kx/m,0]], B = [0;−Ki/m], C = [1,0], D = 0.
  LinearModel linearize_current_input(double gap_m) const;
  /// Linearisation with the rig's power stage as input, output x. Voltage drive: linearize().
  /// Current amplifier (unsaturated, within the current limit): state [x, ẋ, i], input the
  /// amplifier command u [V], di/dt = ω_a·(G·u − i): A(2,2) = −ω_a, B = [0;0;ω_a·G],
  /// u_op = I/G. R and L drop out because the stage's current loop compensates them.
  LinearModel linearize_command(double gap_m) const;

 private:
  void enforce_stops();

  BallParameters parameters_;
  CoilDriveParameters drive_;
  // Cached derived constants: advance() runs at 10 kHz.
  double k_over_m_;
  double gap_offset_m_;
  double inductance_h_;
  BallState state_;
  double disturbance_force_n_ = 0.0;  // downward (gap-increasing) external force [N]
  double time_s_ = 0.0;
};

}  // namespace maglev::core
