#pragma once

#include <Eigen/Dense>
#include <span>
#include <string_view>

#include "core/coil_drive.h"
#include "core/control/amb_compensators.h"
#include "core/controller.h"
#include "core/current_loop.h"
#include "core/design/lti.h"

namespace maglev::core::control {

/// Everything a CompensatorController needs besides the compensator itself. SI units.
struct CompensatorControllerConfig {
  double sample_period_s = 1e-4;
  /// The power stage the commands go to: kCurrentAmplifier sends i_ref/G; kVoltage closes a
  /// software CurrentLoop e = R̂·i_ref + Kc·(i_ref − i) on the measured coil current.
  CoilDriveParameters drive{};
  double coil_resistance_ohm = 2.0;         ///< R̂ (kVoltage only)
  double current_loop_gain_v_per_a = 28.0;  ///< Kc (kVoltage only)
  /// How fast a standby (or clamped) law's output converges to the applied command [rad/s]:
  /// every controller mode slower than this is moved to about twice it by the tracking gain.
  double tracking_rate_rad_s = 1000.0;
  /// Time constant with which the output offset left at a takeover (or by a clamp) fades [s].
  double takeover_time_constant_s = 0.02;
  VoltageLimits voltage_limits{};

  /// Throws std::invalid_argument naming the offending field.
  void validate() const;
};

/// A linear compensator of paper 002 (zero-power, integral, unbalance; any CompensatorDesign)
/// running as a core::Controller on 1 or 2 channels. Input: the displacement towards the magnet
/// relative to the reference, x − x_r = r − gap per channel; output: the current command of
/// realize() (a complex law acts on x + j·y exactly as its real-variable form, eqs. 36–37),
/// turned into commands by the drive. The compensator is the Tustin realisation of discretize(),
/// so its poles at z = 1 and e^{jωTs} — the internal model of the constant or unbalance force —
/// are exact. track() makes the law bumpless and anti-windup in one mechanism. With i_applied the
/// current command recovered from the applied voltage (inverse of the output stage) and δ =
/// i_applied − (Cd·x + Dd·e) of the previous sample, it corrects the state, x += Ld·δ, and sets a
/// fading output offset b = λ·δ (λ = e^{−Ts/τ}, τ = takeover_time_constant_s; output = Cd·x +
/// Dd·e + b), so that the previous output would have been exactly the applied one. In standby
/// the state runs Ad − Ld·Cd, which is stable even though the minimal zero-power compensator has
/// an unstable pole (seeds README), so a shadow law never diverges, and b carries the remaining
/// difference; after a takeover b fades in τ and the law is the designed one again. Ld is Ts·L
/// with L the dual LQR gain of (A + σI)ᵀ (σ = tracking_rate_rad_s, vanishing weight: the modes
/// slower than σ are mirrored about −σ); the constructor checks that Ad − Ld·Cd is Schur. All
/// matrices have fixed maximum size, so step() and track() allocate nothing.
class CompensatorController final : public Controller {
 public:
  static constexpr int kMaxOrder = 16;
  static constexpr int kMaxAxes = 2;

  CompensatorController(const CompensatorDesign& design, int axes,
                        const CompensatorControllerConfig& config);

  std::string_view kind() const override { return "amb_compensator"; }
  int channel_count() const override { return axes_; }
  double sample_period_s() const override { return config_.sample_period_s; }
  const VoltageLimits& voltage_limits() const override { return config_.voltage_limits; }
  void reset() override;
  void step(const PlantSignals& s, std::span<double> voltage_v) override;
  void track(const PlantSignals& s) override;

  /// The current command of the last step() [A] per channel, before the output stage.
  double current_command_a(int channel) const { return last_output_a_[channel]; }
  /// Spectral radius of Ad − Ld·Cd (< 1): how fast tracking converges per tick.
  double tracking_spectral_radius() const { return tracking_radius_; }
  const CompensatorDesign& design() const { return design_; }

 private:
  using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxOrder, kMaxOrder>;
  using Vector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxOrder, 1>;
  double command_for(double current_a, double coil_current_a) const;
  double current_for(double command_v, double coil_current_a) const;

  CompensatorDesign design_;
  int axes_;
  CompensatorControllerConfig config_;
  CurrentLoop current_loop_;
  Matrix ad_, bd_, cd_, dd_, ld_;
  Vector state_, input_, output_, offset_a_, dynamic_a_;
  double offset_decay_ = 0.0;
  Eigen::Matrix<double, kMaxAxes, 1> last_output_a_ = Eigen::Matrix<double, kMaxAxes, 1>::Zero();
  Eigen::Matrix<double, kMaxAxes, 1> last_coil_current_a_ =
      Eigen::Matrix<double, kMaxAxes, 1>::Zero();
  bool primed_ = false;
  double tracking_radius_ = 0.0;
};

}  // namespace maglev::core::control
