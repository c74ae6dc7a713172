#pragma once

#include <algorithm>
#include <span>
#include <string_view>

#include "core/signals.h"

namespace maglev::core {

/// Coil voltage range a controller may command [V]; the plant's guard clamps again.
struct VoltageLimits {
  double min_v = -30.0;
  double max_v = 30.0;

  double clamp(double voltage_v) const { return std::clamp(voltage_v, min_v, max_v); }
  double range_v() const { return max_v - min_v; }
};

/// A discrete-time control law with explicit internal state, run once per plant tick at
/// sample_period_s(). step() answers sample k with the voltages the plant will apply from tick k+1
/// (a one-sample computational delay, as on any digital controller), clamped to the configured
/// VoltageLimits. The host calls track(s) every tick before step(s), for the active controller as
/// well as for standby ones: track() adjusts the state (integrators, filters) so that, had this
/// controller been active, its previous output would have equalled s.applied_voltage_v. For the
/// active controller without clamping this is a no-op; with clamping it is back-calculation
/// anti-windup; for a standby controller it makes the switch-over bumpless. step() and track()
/// allocate nothing: they run at 10 kHz.
class Controller {
 public:
  virtual ~Controller() = default;

  /// Design family, e.g. "pd", "servo_state_feedback".
  virtual std::string_view kind() const = 0;
  virtual int channel_count() const = 0;
  virtual double sample_period_s() const = 0;
  virtual const VoltageLimits& voltage_limits() const = 0;
  /// Forgets all history; the next track() or step() initialises the state from its sample.
  virtual void reset() = 0;
  /// Computes the command answering sample s into voltage_v[0 … channel_count()).
  virtual void step(const PlantSignals& s, std::span<double> voltage_v) = 0;
  /// Aligns the state with the voltage actually applied over [t_k, t_k + Ts).
  virtual void track(const PlantSignals& s) = 0;
};

}  // namespace maglev::core
