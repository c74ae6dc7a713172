// The control law of the raw DDS controller: paper 000's PD for the steel ball, on a current
// command with gravity feedforward and a software current loop, written here from the rig's
// numbers rather than taken from the project's core/ (the point of this program is that it
// shares no code with the project but the IDL).
#pragma once

#include <cstdint>

namespace raw_dds {

/// The ball of config/rigs/ball.yaml and the PD of config/controllers/ball_pd.yaml, SI units.
struct BallPdParameters {
  double sample_period_s = 1.0e-4;
  // Rig: m, g, N, S, l, mu_s, R and the operating gap X of paper 000's Table 1.
  double mass_kg = 0.8;
  double gravity_m_s2 = 9.8;
  double coil_turns = 500;
  double core_area_m2 = 3.0e-4;
  double magnetic_path_m = 0.1;
  double relative_permeability = 3000;
  double coil_resistance_ohm = 10;
  double operating_gap_m = 1.6e-3;
  // PD: the gains place the poles of the current-input model at -50 +/- 30j rad/s.
  double kp_a_per_m = 738.6;
  double kd_a_s_per_m = 4.758;
  double derivative_filter_s = 3.333e-4;
  double current_loop_bandwidth_rad_s = 1500;
  double voltage_min_v = -30;
  double voltage_max_v = 30;
  /// How fast the takeover offset fades once active [s]: slower than the loop's own 20 ms, so
  /// the fade is no step of its own, yet gone within a fraction of a second.
  double takeover_fade_s = 0.05;
};

/// i_ref = I_eq(r) + Kp·(y − r) + Kd·v + b, e = (R + Kc)·i_ref − Kc·i, clamped. I_eq(r) =
/// (r + x0)·sqrt(m·g/k) holds the ball at any reference (force k·(i/(x + x0))²), v is a Tustin
/// dirty derivative of y, Kc sets the current loop's bandwidth (R + Kc)/L.
///
/// b is what makes the takeover bumpless. A PD has no state that the applied voltage could
/// correct, so the offset b between the current the applied voltage stands for and the current
/// this law would have asked for is that state: track() keeps b at that offset while another
/// controller drives (the first command after the switch continues the applied one), and once
/// this law drives, track() leaves b as it is unless the plant clamped, and b fades to zero.
class BallPdLaw {
 public:
  explicit BallPdLaw(const BallPdParameters& p);

  void reset();
  /// Follows u_k = `applied_voltage_v`, which the plant applies from this sample on. `driven`:
  /// the plant drives the coils with a controller's command (LEVITATE, LAND); otherwise u_k is
  /// no controller's (0 V armed, the guard's fallback) and there is nothing to take over from.
  /// `active`: u_k is this law's own answer, so the offset fades.
  void track(double applied_voltage_v, bool driven, bool active);
  /// The voltage for the sample (gap, reference, coil current), within the limits.
  double step(double gap_m, double reference_m, double coil_current_a);

  double voltage_min_v() const { return p_.voltage_min_v; }
  double voltage_max_v() const { return p_.voltage_max_v; }
  double current_loop_gain_v_per_a() const { return kc_v_per_a_; }
  double equilibrium_current_per_gap_a_per_m() const { return i_per_gap_a_per_m_; }
  double gap_offset_m() const { return x0_m_; }
  double takeover_offset_a() const { return offset_a_; }

 private:
  BallPdParameters p_;
  double x0_m_;               // l / (2·mu_s)
  double i_per_gap_a_per_m_;  // sqrt(m·g/k), k = N²·mu0·S/4
  double kc_v_per_a_;         // bandwidth·L − R, L = N²·mu0·S / (l/mu_s + 2X)
  double filter_a_, filter_b_;
  double fade_;

  bool primed_ = false;
  double previous_gap_m_ = 0.0;
  double velocity_m_s_ = 0.0;
  double offset_a_ = 0.0;
  // Of the last step(): the PD's current without the offset and the coil current it saw, which
  // is what the applied voltage of the next sample was computed against.
  bool have_step_ = false;
  double last_pd_current_a_ = 0.0;
  double last_coil_current_a_ = 0.0;
};

}  // namespace raw_dds
