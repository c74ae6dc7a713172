#pragma once

namespace maglev::core {

/// Inner proportional current loop that realises a current command on a voltage-driven coil:
/// e = R̂·i_ref + Kc·(i_ref − i). The outer laws (PD, servo) are designed, as in paper 000 §3, for
/// a current-driven magnet; this is the current-feedback amplifier the paper assumes, done in
/// software. With R̂ = R the coil L·di/dt + R·i = e gives i/i_ref = (R + Kc)/(L·s + R + Kc): unity
/// DC gain, bandwidth (R + Kc)/L. The default 1500 rad/s is ~25× the 60 rad/s outer poles (so the
/// current-input design holds) and well below the limit set by the sample-and-delay at Ts = 100 µs
/// (1.5 samples of lag cost 13° at 1500 rad/s; Nyquist is 31 416 rad/s). Higher bandwidth also
/// needs more voltage per ampere of error (Kc ≈ 34 V/A here against a ±30 V supply).
class CurrentLoop {
 public:
  /// resistance_ohm: nominal coil resistance R̂; gain_v_per_a: Kc.
  CurrentLoop(double resistance_ohm, double gain_v_per_a)
      : resistance_ohm_(resistance_ohm), gain_v_per_a_(gain_v_per_a) {}

  /// Kc chosen so that (R̂ + Kc)/L̂ = bandwidth_rad_s.
  static CurrentLoop from_bandwidth(double inductance_h, double resistance_ohm,
                                    double bandwidth_rad_s) {
    return CurrentLoop(resistance_ohm, bandwidth_rad_s * inductance_h - resistance_ohm);
  }

  /// Voltage that drives coil_current_a towards current_command_a [V].
  double voltage_v(double current_command_a, double coil_current_a) const {
    return (resistance_ohm_ + gain_v_per_a_) * current_command_a - gain_v_per_a_ * coil_current_a;
  }

  /// Inverse of voltage_v(): the current command that would have produced voltage_v at the
  /// measured coil_current_a [A]. Used by track() to back-calculate outer-loop states.
  double current_command_a(double voltage_v, double coil_current_a) const {
    return (voltage_v + gain_v_per_a_ * coil_current_a) / (resistance_ohm_ + gain_v_per_a_);
  }

  double resistance_ohm() const { return resistance_ohm_; }
  double gain_v_per_a() const { return gain_v_per_a_; }

 private:
  double resistance_ohm_;
  double gain_v_per_a_;
};

}  // namespace maglev::core
