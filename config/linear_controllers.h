#pragma once

#include <Eigen/Dense>
#include <complex>
#include <optional>
#include <string>
#include <vector>

#include "config/controller_registry.h"

namespace maglev::config {

/// Where a linear law's operating voltage u_op (PID bias) comes from: given per channel in the
/// file, or `equilibrium`, the voltage that holds the rig's body at its operating gaps (the rig
/// linearisation's u_op), so one file stays right when the rig's mass or coil changes.
struct BiasSpec {
  bool equilibrium = false;
  std::vector<double> bias_v;  ///< one value for all channels, or one per channel [V]
};

/// `type: pid` — decentralised parallel-form PID on the gap error e = y − r with its output in
/// volts (core::PidController): gains per channel (a list) or one set for all channels (a
/// number), a first-order filter on the derivative of the measurement, back-calculation
/// anti-windup gain Kt [1/s] and the bias. The gains are given, not designed: the design tool or
/// a hand calculation supplies them (the file states where its numbers come from).
struct PidDesign final : ControllerDesign {
  std::vector<double> kp_v_per_m;    ///< one entry, or one per channel
  std::vector<double> ki_v_per_m_s;  ///< one entry, or one per channel
  std::vector<double> kd_v_s_per_m;  ///< one entry, or one per channel
  double derivative_filter_s = 0.0;  ///< τ of the derivative filter [s], ≥ Ts
  double anti_windup_per_s = 0.0;    ///< Kt [1/s], 0 … 1/Ts
  BiasSpec bias;
};

/// `type: state_space` — a discrete law x⁺ = Ad·x + Bd·y', u = Cd·x + Dd·y' + u_op on
/// y' = y − r (core::StateSpaceController). The file gives either the discrete matrices
/// (Ad, Bd, Cd, Dd, for the sample period of the file) or a continuous controller (A, B, C, D)
/// with `discretise: zoh | tustin` (optionally `prewarp_rad_s` for Tustin), which is discretised
/// at load with core/design/c2d.h. Matrices are lists of rows.
struct StateSpaceDesign final : ControllerDesign {
  Eigen::MatrixXd A, B, C, D;             ///< as written (discrete or continuous)
  std::optional<std::string> discretise;  ///< "zoh" | "tustin" when A..D are continuous
  double prewarp_rad_s = 0.0;
  BiasSpec bias;
};

/// Registry entries.
ControllerType pid_controller_type();
ControllerType state_space_controller_type();

/// Reads a matrix given as a list of rows of numbers (all rows the same length; `[]` is 0×0)
/// from `design.key`; throws ConfigError at the offending row. Shared with the design tool.
Eigen::MatrixXd parse_matrix(YamlMap& design, std::string_view key);

/// Reads `design.key`, a list of closed-loop poles `[[re, im], ...]` [rad/s]: every pole finite
/// and stable, complex ones with their conjugates (the designs built from them are real);
/// `example` goes into the message for a key that is not such a list. Throws ConfigError at the
/// offending pole. Shared by the pole-placement types (servo, paper 002's compensators).
std::vector<std::complex<double>> parse_stable_poles(YamlMap& design, std::string_view key,
                                                     std::string_view example);

/// The gain Kc [V/A] of the software current loop e = R·i_ref + Kc·(i_ref − i) that gives a
/// coil of `coil_resistance_ohm` and `inductance_h` the loop bandwidth `bandwidth_rad_s`
/// (`design.current_loop_bandwidth_rad_s`) on a voltage-driven rig, for the types whose laws
/// command a current; nullopt on a rig with a current amplifier, which closes that loop itself.
/// Throws ConfigError when the key is missing on a voltage-driven rig, given on an amplified one,
/// or too low to exceed the coil's own R/L.
std::optional<double> software_current_loop_gain_v_per_a(const ControllerConfig& config,
                                                         const RigConfig& rig,
                                                         std::optional<double> bandwidth_rad_s,
                                                         double coil_resistance_ohm,
                                                         double inductance_h);

/// The rig's operating voltage per channel (the command that holds the body at its operating
/// gaps); throws ConfigError for rig models that do not provide one.
std::vector<double> rig_operating_voltage_v(const ControllerConfig& config, const RigConfig& rig);

}  // namespace maglev::config
