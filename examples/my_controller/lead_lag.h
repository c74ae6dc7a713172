// A lead-lag law for paper 000's ball, written only against the installed SDK (core/controller.h,
// core/linear_model.h, core/design/). plugin.cpp turns it into a controller_node plugin; this
// file knows nothing of plugins, so a test can run it against the simulator directly.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string_view>

#include "core/controller.h"
#include "core/design/lti.h"
#include "core/design/sampled_loop.h"
#include "core/linear_model.h"

namespace my_controller {

/// The design block of lead_lag.yaml. The compensator on the measured gap deviation is
///   C(s) = K · (1 + s/z_lead)/(1 + s/p_lead) · (s + z_lag)/(s + p_lag)
/// in amperes of current command per metre: a lead (unit DC gain) for phase at crossover, and a
/// lag (unit gain at high frequency, z_lag/p_lag at DC) that stiffens the loop against slow
/// force errors.
struct LeadLagGains {
  double gain_a_per_m = 0.0;     ///< K [A/m]
  double lead_zero_rad_s = 0.0;  ///< z_lead < p_lead [rad/s]
  double lead_pole_rad_s = 0.0;  ///< p_lead [rad/s]
  double lag_zero_rad_s = 0.0;   ///< z_lag ≥ p_lag [rad/s]
  double lag_pole_rad_s = 0.0;   ///< p_lag > 0 [rad/s]
  /// (R + Kc)/L of the software current loop (core/current_loop.h) [rad/s].
  double current_loop_bandwidth_rad_s = 1500.0;
};

/// What the law needs of the rig, read off its voltage-input linearisation at the operating gap
/// (state [x, ẋ, i], input e; core::BallPlant::linearize): A(1,0) = Kx/m, A(1,2) = −Ki/m,
/// A(2,2) = −R/L, B(2) = 1/L.
struct BallOperatingPoint {
  double gap_m = 0.0;                    ///< X
  double current_a = 0.0;                ///< I at X
  double current_per_gap_a_per_m = 0.0;  ///< dI_eq/dX = Kx/Ki
  double coil_resistance_ohm = 0.0;      ///< R
  double inductance_h = 0.0;             ///< L
};

/// Throws std::invalid_argument unless `voltage_model` has the ball's shape (3 states, one
/// voltage input into the current state, the gap as the first output).
BallOperatingPoint ball_operating_point(const maglev::core::LinearModel& voltage_model);

/// One first-order section (b0 + b1·z⁻¹)/(1 + a1·z⁻¹) in transposed direct form II, with its
/// one state: y_k = b0·u_k + s_k, s_{k+1} = b1·u_k − a1·y_k.
struct Section {
  double b0 = 1.0, b1 = 0.0, a1 = 0.0;
  double state = 0.0;

  /// Tustin (s ← (2/Ts)(z − 1)/(z + 1)) of gain·(s + zero)/(s + pole).
  static Section tustin(double gain, double zero_rad_s, double pole_rad_s, double ts);
  double output(double u) const { return b0 * u + state; }
  void advance(double u, double y) { state = b1 * u - a1 * y; }
  /// The state at which a constant input u gives a constant output.
  void rest_at(double u) { state = (b1 - a1 * dc_gain()) * u; }
  double dc_gain() const { return (b0 + b1) / (1.0 + a1); }
};

/// How the reference enters the law (its second degree of freedom): the lag's input is
/// lead(y − X) − γ·(r − X), and the current command adds (c + δ)·(r − X). γ = 1, δ = 0 is the
/// plain lead-lag on lead(y) − r, whose reference steps excite the lag's slow closed-loop pole;
/// cancel_slow_pole() chooses the pair that keeps it out of them.
struct ReferencePath {
  double lag_weight = 1.0;                 ///< γ
  double extra_feedforward_a_per_m = 0.0;  ///< δ [A/m]
};

/// The (γ, δ) whose reference-to-current path F(s) = c + δ − K·γ·(s + z_lag)/(s + p_lag) keeps
/// the static gain that y = r needs, F(0) = c − K·z_lag/p_lag, and is zero at the closed loop's
/// slow real pole `slow_pole_rad_s` (< 0), so that a reference step does not excite it. Throws
/// std::invalid_argument when there is no such pair (no lag, or the pole sits on −p_lag).
ReferencePath cancel_slow_pole(const LeadLagGains& gains, const BallOperatingPoint& plant,
                               double slow_pole_rad_s);

/// i_ref = I + (c + δ)·(r − X) + K·lag(lead(y − X) − γ·(r − X)), then the current loop
/// e = R̂·i_ref + Kc·(i_ref − i) and the clamp. The lead acts on the measurement only, as the
/// built-in PD's derivative does, so a reference step meets no lead zero (no kick, no extra
/// overshoot); the feedforward c·(r − X) is the ball's equilibrium current at r (exact for its
/// force law, and zero static error at any reference on the nominal model). Tustin sections at
/// the rig's Ts; everything on the 10 kHz path is scalar arithmetic: nothing allocates.
///
/// track(): the lead only follows y; the lag state is the one the applied voltage corrects. When
/// the previous output differs from the applied voltage (standby, or clamped by this law or the
/// plant's guard), the lag state is set so that the previous output would have been it: a
/// bumpless take-over, and back-calculation anti-windup when clamped.
class LeadLagController final : public maglev::core::Controller {
 public:
  LeadLagController(const LeadLagGains& gains, const BallOperatingPoint& plant, double ts,
                    const maglev::core::VoltageLimits& limits);

  std::string_view kind() const override { return "lead_lag"; }
  int channel_count() const override { return 1; }
  double sample_period_s() const override { return ts_; }
  const maglev::core::VoltageLimits& voltage_limits() const override { return limits_; }
  void reset() override;
  void step(const maglev::core::PlantSignals& s, std::span<double> voltage_v) override;
  void track(const maglev::core::PlantSignals& s) override;

  /// The law as the loop sees it at r = X, in deviations from the operating point: input
  /// [gap − X, current − I], output the voltage, state [lead, lag]. What check_closed_loop()
  /// judges; the same coefficients as step().
  maglev::core::design::DiscreteStateSpace law() const;
  /// Kc of the current loop [V/A].
  double current_loop_gain_v_per_a() const { return loop_gain_v_per_a_; }
  const ReferencePath& reference_path() const { return reference_; }
  void set_reference_path(const ReferencePath& path) { reference_ = path; }

 private:
  double current_command_a(double voltage_v, double coil_current_a) const;

  double ts_;
  maglev::core::VoltageLimits limits_;
  BallOperatingPoint plant_;
  double gain_a_per_m_;
  double loop_gain_v_per_a_;
  Section lead_;
  Section lag_;
  ReferencePath reference_;
  // The previous step(), for track().
  bool has_last_step_ = false;
  std::uint64_t last_seq_ = 0;
  double last_feedforward_a_ = 0.0;
  double last_lag_output_ = 0.0;
  double last_coil_current_a_ = 0.0;
  double last_unclamped_v_ = 0.0;
  double last_output_v_ = 0.0;
};

/// The closed loop of `law` on the ZOH discretisation of `voltage_model` (gap and current
/// measured), with the one-tick computational delay (design::sampled_loop_poles).
maglev::core::design::SampledLoopPoles closed_loop_poles(
    const LeadLagController& law, const maglev::core::LinearModel& voltage_model);

/// Throws std::runtime_error naming the unstable poles unless the closed loop is stable.
void check_closed_loop(const LeadLagController& law,
                       const maglev::core::LinearModel& voltage_model);

/// The law for a rig's voltage-input model at Ts: built, its closed loop checked (throws
/// std::runtime_error if unstable), and its reference path cancelling the slow pole of the lag.
std::unique_ptr<LeadLagController> design_lead_lag(const LeadLagGains& gains,
                                                   const maglev::core::LinearModel& voltage_model,
                                                   double ts,
                                                   const maglev::core::VoltageLimits& limits);

}  // namespace my_controller
