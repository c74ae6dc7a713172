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

/// Physical parameters of paper 001's rig: a rigid square steel plate (Table 2) held from above by
/// four identical electromagnets (Table 3), gaps positive downward from the magnet faces. The
/// constants and where each comes from:
///   - mass_kg, side_m, thickness_m: Table 2 (plate 1: 0.537 kg, 0.3 mm; plate 2: 0.937 kg,
///     0.5 mm; both 500 × 500 mm). The mass is used as printed; thickness only enters the inertia.
///     (7850 kg/m³ steel would weigh 0.589 kg / 0.981 kg: the printed masses are 9 % / 4.5 %
///     lighter.)
///   - force_constant_n_m2_per_a2 k = 8.50e-4 and gap_offset_m x0 = 2.80e-3: Table 3, identified,
///     per magnet f = k·(i/(x + x0))² (eq. 11), the same for both plates (the paper swaps plates
///     under one model).
///   - operating_gap_m X = 5.0e-3: Table 3.
///   - magnet_positions_m: the paper prints no layout (Fig. 2 is lost; the frame is 600 × 600 mm
///     with a fifth, unused magnet in the centre). Assumed: the centroids of the plate's four
///     quadrants, (±side/4, ±side/4), the layout under which the paper's "four mass points of a
///     quarter of the weight" each carry the quadrant they lump. Channel order: quadrants I–IV, c0
///     (+,+), c1 (−,+), c2 (−,−), c3 (+,−); x to the right, y away from the viewer.
///   - coil_resistance_ohm R = 10 Ω: assumed (not in the paper; the paper drives current).
///   - inductance_h L = 0.218 H: assumed, 2k/(X + x0), the ideal magnetic-circuit relation that
///     gives paper 000's L from its k and x0 (L = N²μ0S/(2(X + x0)), k = N²μ0S/4), applied to
///     Table 3's k and x0; constant (paper 000 assumption 5), no motional EMF.
///   - gravity_m_s2 = 9.8, support_gap_m = 8 mm (the plate rests 3 mm below the operating gap) and
///     magnet_face_gap_m = 0: assumed.
/// Table 3's mass balance is off by 1.6 % (k·(I/(X + x0))² = 1.334 N with the printed I = 0.309 A,
/// m·g/4 = 1.313 N with its rounded 0.134 kg): this model holds k, x0, X and the mass fixed and
/// lets the equilibrium current follow from the force balance (0.3069 A for plate 1), so the
/// simulator's equilibrium and its linearisation are the same point; Kx and Ki then come out 1.4 %
/// and 0.7 % below the values the printed I gives (see per_magnet_linearization()).
struct MagnetPlateParameters {
  double mass_kg = 0.537;
  double side_m = 0.5;
  double thickness_m = 0.3e-3;
  std::array<std::array<double, 2>, 4> magnet_positions_m{
      {{0.125, 0.125}, {-0.125, 0.125}, {-0.125, -0.125}, {0.125, -0.125}}};
  double force_constant_n_m2_per_a2 = 8.50e-4;
  double gap_offset_m = 2.80e-3;
  double coil_resistance_ohm = 10.0;
  double inductance_h = 0.218;
  double gravity_m_s2 = 9.8;
  double operating_gap_m = 5.0e-3;
  double support_gap_m = 8.0e-3;
  double magnet_face_gap_m = 0.0;
  int rk4_substeps = 4;  ///< RK4 sub-steps per advance()

  /// Steel plate 1 of Table 2, the paper's nominal plant: 0.537 kg, 0.3 mm.
  static MagnetPlateParameters plate1();
  /// Steel plate 2 of Table 2: 0.937 kg, 0.5 mm; everything else as plate 1 (same magnets).
  static MagnetPlateParameters plate2();

  /// Throws std::invalid_argument naming the offending field: positive constants, ordered gaps,
  /// magnets on the plate and no three of them collinear (the plate must be statically held).
  void validate() const;

  /// Moment of inertia for pitch and roll about the centroid, m·(side² + thickness²)/12 [kg·m²].
  double tilt_inertia_kg_m2() const;
  /// The paper's lumped mass per magnet, m/4 [kg] (Table 3 prints 0.134 kg for plate 1).
  double per_magnet_mass_kg() const { return mass_kg / 4.0; }
  /// Current that holds m/4 at gap_m: (gap + x0)·sqrt(m·g/(4k)) [A] (Table 3 prints 0.309 A).
  double per_magnet_equilibrium_current_a(double gap_m) const;
  /// Kx = 2kI²/(X + x0)³ = 2·(m/4)·g/(X + x0) at I = per_magnet_equilibrium_current_a [N/m].
  double position_stiffness_n_per_m(double gap_m) const;
  /// Ki = 2kI/(X + x0)² [N/A] at the same current.
  double current_gain_n_per_a(double gap_m) const;
  /// sqrt(Kx/(m/4)) = sqrt(2g/(X + x0)) [rad/s]: the per-magnet (and heave) open-loop pole; the
  /// same for every plate mass, which is why one controller can hold both plates.
  double open_loop_unstable_pole_rad_s(double gap_m) const;
};

/// Nonlinear simulator of paper 001's plate on four electromagnets: a rigid plate in heave z (the
/// gap at the centroid), pitch α = ∂gap/∂x and roll β = ∂gap/∂y (small-angle kinematics, gap_c =
/// z + x_c·α + y_c·β; tilts are bounded by the stops to ≈ 0.03 rad, where tan differs from the
/// angle by 0.03 %), pulled up by magnet forces f_c = k·(i_c/(gap_c + x0))² at the four magnet
/// positions, down by gravity at the centroid and by the external forces of
/// set_disturbance_force_n() at the magnets. Each coil obeys L·di/dt + R·i = e with e from the
/// rig's CoilDriveParameters, so the command is a voltage or an amplifier input by configuration.
/// The four gap sensors sit at the magnets (Fig. 3: opposite each magnet, below the plate). Contact
/// with the support (below) and the magnet faces (above) is inelastic and exact: after each RK4
/// sub-step the configuration is projected, in the kinetic-energy metric, onto the box
/// F ≤ gap_c ≤ S at all four corners, and the velocity onto the cone that does not push into the
/// stops touched, i.e. the plastic impulse at the contacts. This small QP (three coordinates,
/// eight bounds) is solved by enumerating active sets, so resting flat on all four supports is an
/// exact fixed point and a plate on one corner pivots about it. The paper treats the plate as
/// four decoupled quarter masses (SISO, per_magnet_linearization()); the full 4-channel
/// linearisations keep the coupling. Fixed-size Eigen throughout: advance() and measure() do not
/// allocate.
class MagnetPlatePlant final : public PlantModel {
 public:
  static constexpr int kMagnets = 4;
  /// [z, α, β, ż, α̇, β̇, i0, i1, i2, i3]: heave [m], pitch and roll [rad], their rates, coil
  /// currents [A]; also the state order of linearize() and linearize_command().
  using StateVector = Eigen::Matrix<double, 10, 1>;
  using MagnetVector = Eigen::Matrix<double, kMagnets, 1>;

  explicit MagnetPlatePlant(const MagnetPlateParameters& parameters = {},
                            const CoilDriveParameters& drive = {});

  std::string_view kind() const override { return "magnet_plate"; }
  int channel_count() const override { return kMagnets; }
  /// Flat on the four supports, at rest, currents zero, disturbance cleared, time 0.
  void reset_to_rest() override;
  void advance(std::span<const double> voltage_v, double dt_s) override;
  void set_disturbance_force_n(std::span<const double> force_n) override;
  void measure(PlantSignals& signals) const override;
  /// True while any corner rests on its support.
  bool is_landed() const override;
  double time_s() const override { return time_s_; }

  /// Level at gap_m, still, with the equilibrium currents; time to 0.
  void reset_to_equilibrium(double gap_m);
  void set_state(const StateVector& state) { state_ = state; }
  const StateVector& state() const { return state_; }
  /// Gaps at the four magnets (= sensors) for a state [m].
  MagnetVector magnet_gaps_m(const StateVector& state) const;
  /// True while any corner touches its magnet face.
  bool is_at_magnet_face() const;
  const MagnetPlateParameters& parameters() const { return parameters_; }
  const CoilDriveParameters& drive() const { return drive_; }

  /// Free-flight derivative of the state under the per-magnet commands [V] (no contact forces;
  /// each gap in the force law is clamped to the free region).
  StateVector derivative(const StateVector& state, const MagnetVector& command_v) const;

  /// Magnet forces that hold the level plate at rest: the least-squares (minimum Σf²)
  /// distribution of the weight over the four magnets, m·g/4 each for a symmetric layout [N].
  /// Four magnets, three rigid-body equations: the plate is statically indeterminate, and the
  /// minimum-norm share is what a symmetric decentralised controller settles to.
  MagnetVector equilibrium_forces_n() const;
  /// Coil currents producing equilibrium_forces_n() with the plate level at gap_m [A].
  MagnetVector equilibrium_currents_a(double gap_m) const;

  /// Paper 001's per-magnet SISO model (eqs. 10–14, Table 3): a quarter mass m/4 under one
  /// magnet, state [x, ẋ], input the coil current i [A], output x: A = [[0,1],[Kx/(m/4),0]],
  /// B = [0; −Ki/(m/4)], C = [1, 0], u_op = I. Mass and k, x0, X held; I from the force balance.
  LinearModel per_magnet_linearization(double gap_m) const;
  /// 4-channel current-input model about the level plate at gap_m: state [z, α, β, ż, α̇, β̇],
  /// input the four coil currents [A], output the four gaps [m].
  LinearModel linearize_current_input(double gap_m) const;
  /// 4-channel voltage-input model: state as StateVector, input the four coil voltages [V],
  /// output the four gaps [m]; coil rows di/dt = (e − R·i)/L.
  LinearModel linearize(double gap_m) const;
  /// The same with the rig's power stage as input: linearize() for a voltage drive; for a current
  /// amplifier (unsaturated) each coil row becomes di/dt = ω_a·(G·u − i) and u_op = I/G.
  LinearModel linearize_command(double gap_m) const;

 private:
  using Coordinates = Eigen::Vector3d;  // [z, α, β]
  /// Mass-metric projection of x onto {a_j·x ≤ b_j, j enabled} (rows a_j are ±J_c).
  Coordinates project(const Coordinates& x, const std::array<Coordinates, 2 * kMagnets>& rows,
                      const std::array<double, 2 * kMagnets>& bounds,
                      const std::array<bool, 2 * kMagnets>& enabled) const;
  void enforce_stops();

  MagnetPlateParameters parameters_;
  CoilDriveParameters drive_;
  // Cached at construction: advance() runs at 10 kHz.
  std::array<Coordinates, kMagnets> jacobian_;  // J_c = [1, x_c, y_c]: gap_c = J_c·q
  Coordinates inverse_mass_;                    // diag(M)⁻¹ for [z, α, β]
  StateVector state_;
  MagnetVector disturbance_force_n_ = MagnetVector::Zero();  // downward, at each magnet [N]
  double time_s_ = 0.0;
};

}  // namespace maglev::core
