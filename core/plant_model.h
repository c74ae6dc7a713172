#pragma once

#include <span>
#include <string_view>

#include "core/signals.h"

namespace maglev::core {

/// A simulated rig: nonlinear dynamics of one or more levitated bodies driven through their
/// coils' power stage (core/coil_drive.h). The plant owns time: advance() integrates over one
/// tick with the commands held constant (the zero-order hold of the output stage) and measure()
/// reports gaps and currents at the current instant. advance() and measure() run on the 10 kHz path
/// and must not allocate. Concrete models (single ball, plate, AMB rotor, flexible plate) keep
/// their physical state explicit and expose their linearisations for design.
class PlantModel {
 public:
  virtual ~PlantModel() = default;

  /// Short model identifier for logs and recordings, e.g. "ball".
  virtual std::string_view kind() const = 0;
  /// Number of coil/gap channels, 1 … kMaxChannels.
  virtual int channel_count() const = 0;
  /// Puts the body at rest on its mechanical support with all coil currents zero; time to 0.
  virtual void reset_to_rest() = 0;
  /// Integrates the dynamics over dt_s with voltage_v[c] as coil c's command (missing entries
  /// count as 0 V): the coil's terminal voltage for a voltage drive, the amplifier's input for a
  /// current amplifier (the model's CoilDriveParameters decide; the coil then sees the stage's
  /// output, within its supply). Mechanical stops are enforced.
  virtual void advance(std::span<const double> voltage_v, double dt_s) = 0;
  /// Sets the external force on the body at each channel's actuator/sensor location [N],
  /// positive in the direction of increasing gap (away from the magnet), held until changed.
  /// Missing entries count as 0 N; reset_to_rest() clears it. Disturbance programs (step, sine,
  /// noise injected through a unit, as paper 003 does) drive the simulator through this.
  virtual void set_disturbance_force_n(std::span<const double> force_n) = 0;
  /// Fills channel_count, t_s, gap_m and coil_current_a; leaves seq, reference and applied voltage
  /// to the host, which owns them.
  virtual void measure(PlantSignals& signals) const = 0;
  /// True while the body rests on its support (not levitated).
  virtual bool is_landed() const = 0;
  /// Simulated time since the last reset [s].
  virtual double time_s() const = 0;
};

}  // namespace maglev::core
