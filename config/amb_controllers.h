#pragma once

#include <complex>
#include <optional>
#include <vector>

#include "config/controller_registry.h"
#include "core/control/amb_compensators.h"

namespace maglev::config {

/// What every paper-002 compensator file shares (`type: zero_power | integral | unbalance`, on an
/// `amb_rotor` rig; core/control/amb_compensators.h does the design and
/// core/control/compensator_controller.h runs it). The keys of `design:`:
///
///   poles: [[re, im], ...]         closed-loop poles of t(s) = a(s)·g(s) + b0·h(s) [rad/s], Re <
///   0,
///                                  complex ones in conjugate pairs; as many as the minimal order
///                                  needs (zero_power / integral: 4 proper, 5 strictly proper;
///                                  unbalance: 4, or 5 with a static constraint; +1 strictly
///                                  proper)
///   properness: proper | strictly_proper   h/g with (eq. 57) or without (eq. 64) a direct term
///   tracking_rate_rad_s: 1000      how fast a standby law's output converges to the applied
///                                  command [rad/s] (> 0, < 1/Ts): the modes slower than this —
///                                  integrator, unbalance model, the zero-power unstable pole —
///                                  are moved to about −2× it while tracking
///   takeover_time_constant_s: 0.02 the output offset left at a takeover fades with this [s] (≥ Ts)
///   current_loop_bandwidth_rad_s: 3000   only on a rig with `actuator: kind: voltage`: the
///                                  software current loop (R + Kc)/L that turns the compensator's
///                                  current command into a coil voltage [rad/s]; refused on a
///                                  current-amplifier rig (the amplifier closes that loop)
///
/// The design model is the rig's: a0 = ks/m, b0 = ki/m and, on a gyroscopic 2-DOF rotor, the
/// gyroscopic term at the design speed (the rig's rotor_speed_rad_s; for `unbalance` its
/// frequency). One channel per rotor axis: dof 1 (real law) or dof 2 (x + j·y; a complex law
/// couples the axes, eqs. 36–37).
struct AmbCompensatorDesignSpec : ControllerDesign {
  std::vector<std::complex<double>> poles;
  core::control::Properness properness = core::control::Properness::kProper;
  double tracking_rate_rad_s = 1000.0;
  double takeover_time_constant_s = 0.02;
  std::optional<double> current_loop_bandwidth_rad_s;
};

/// `type: zero_power` — paper 002 §6 (eqs. 56–65): the coil current goes to zero under a constant
/// force A0, the rotor settling at x = −A0/ks instead. The minimal compensator always has one
/// unstable pole (g0 = −d0/a0 < 0, seeds README): loading it logs a warning (controller_warnings)
/// and it must never run open loop — the law's standby tracking runs the stable Ad − Ld·Cd.
struct ZeroPowerDesign final : AmbCompensatorDesignSpec {};

/// `type: integral` — paper 002 eq. 23 (Fig. 3): zero steady displacement under a constant force.
struct IntegralDesign final : AmbCompensatorDesignSpec {};

/// `type: unbalance` — paper 002 eqs. 29–55: the unbalance e^{jωt} of the spinning rotor leaves no
/// trace in the regulated quantity. Keys besides the common ones:
///
///   regulate: displacement | current | force   what must not ripple at ω: whirl (eq. 33), coil
///                                  current (eq. 43) or transmitted bearing force (eq. 55, which
///                                  depends on a0, b0: not structurally stable, §5.5)
///   frequency_hz: 50               the rotor speed ω/2π at which the unbalance acts [Hz] (> 0)
///   static_regulation: integral | zero_power | none   what the law also does against a constant
///                                  force (one more pole when not none)
///
/// Needs a 2-DOF rig: the unbalance is a rotating force, a complex law on x + j·y.
struct UnbalanceDesign final : AmbCompensatorDesignSpec {
  core::control::RegulatedOutput regulate = core::control::RegulatedOutput::kDisplacement;
  double frequency_hz = 0.0;
  core::control::StaticRegulation static_regulation = core::control::StaticRegulation::kIntegral;
};

/// The compensator a file of one of these types designs on `rig` (what build() runs); throws
/// ConfigError. For tests and tools that check the design itself (poles, constraints).
core::control::CompensatorDesign design_amb_compensator(const ControllerConfig& config,
                                                        const RigConfig& rig);

/// Registry entries.
ControllerType zero_power_controller_type();
ControllerType integral_controller_type();
ControllerType unbalance_controller_type();

}  // namespace maglev::config
