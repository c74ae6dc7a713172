#pragma once

#include <optional>
#include <string>
#include <vector>

#include "config/controller_registry.h"
#include "core/design/hinf.h"

namespace maglev::config {

/// `type: hinf_dia` — paper 001's H∞ DIA controller (central controller of eq. 8 from the two
/// Riccati equations, conditions (A1)–(A4)), decentralised: one SISO law per magnet of a
/// `magnet_plate` rig, each designed on that magnet's quarter-mass model (Table 3, eqs. 10–14:
/// state [x, ẋ] in gap coordinates, input the coil current). The generalized plant is the seeds
/// README's reconstruction of the lost eq. 19: state [x, ẋ, x_v], force disturbance v0 = W_v·w2
/// with W_v(s) = gain/(s + pole) entering through [0; 1/m] (realised B_v = gain, C_v = 1, the
/// realisation under which the paper's N = 1.013e-2·I passes (A4)), sensor noise W_w·w1 added to
/// y, z = [θ1·x, θ2·ẋ, ρ·u]. The keys of `design:` (a number, or a list with one entry per channel
/// for per-channel designs; equal entries share one synthesis):
///
///   disturbance_weight_gain: 5.0e3     numerator of W_v(s) [N/s per unit w2]; the seeds README's
///                                      5e3 (100x below the printed eq. 20) reproduces eq. 21
///   disturbance_weight_pole_rad_s: 0.01   pole of W_v(s) [rad/s] (> 0)
///   noise_weight_m: 0.5                W_w, sensor-noise weight [m per unit w1] (> 0)
///   position_weight_per_m: 1.0e-2      θ1 on the gap deviation [1/m] (> 0)
///   velocity_weight_s_per_m: 1.0e-4    θ2 on its rate [s/m] (>= 0)
///   control_weight_per_a: 1.0e-6       ρ on the coil current [1/A] (> 0)
///   gamma: 1.0                         the γ of ‖T_zw‖∞ < γ (> 0), or a mapping for bisection:
///     gamma: {low: 1.0e-3, high: 10, rel_tol: 1.0e-3, factor: 1.2}
///                                      γ_opt by bisection in [low, high], the design at
///                                      factor·γ_opt (factor >= 1: at γ_opt itself the central
///                                      controller is ill-conditioned)
///   dia_weight_n: 1.013e-2             optional: N = ν·I3, the initial-state weight of (A4); when
///                                      given, (A4) must hold or loading fails (without it the
///                                      largest admissible ν is only reported)
///   discretise: zoh | tustin           how K(s) becomes the discrete law at the file's Ts
///   current_loop_bandwidth_rad_s: 1000 only on a rig with `actuator: kind: voltage`: the software
///                                      current loop (R + Kc)/L realising the current command
///                                      [rad/s]; refused on a current-amplifier rig
///
/// Every failure of the synthesis — plant assumptions, (A1), (A2), (A3), or (A4) when N is given —
/// is a ConfigError naming the condition and its value. The law acts on y − r (gap minus
/// reference) and outputs I_op + K·(y − r) [A] (u = +K·y, the paper's sign), through
/// core::CurrentCommandController.
struct HinfDiaDesign final : ControllerDesign {
  std::vector<double> disturbance_weight_gain;
  std::vector<double> disturbance_weight_pole_rad_s;
  std::vector<double> noise_weight_m;
  std::vector<double> position_weight_per_m;
  std::vector<double> velocity_weight_s_per_m;
  std::vector<double> control_weight_per_a;
  std::optional<double> gamma;  ///< fixed γ; empty: bisection with the fields below
  double gamma_low = 0.0, gamma_high = 0.0, gamma_rel_tol = 1e-3, gamma_factor = 1.0;
  std::optional<double> dia_weight_n;
  std::string discretise = "zoh";
  std::optional<double> current_loop_bandwidth_rad_s;
};

/// One channel's synthesis as build() does it (for tests and tools).
struct HinfDiaChannel {
  core::design::GeneralizedPlant plant;
  core::design::HinfResult result;  ///< Ak..Dk: u = +K·y, y the gap deviation [m], u [A]
  double operating_current_a = 0.0;
};

/// The per-channel syntheses of a hinf_dia file on `rig`; throws ConfigError.
std::vector<HinfDiaChannel> design_hinf_dia(const ControllerConfig& config, const RigConfig& rig);

/// Registry entry.
ControllerType hinf_dia_controller_type();

}  // namespace maglev::config
