# Zero-power compensator of paper 002 section 6 (eqs. 56-65; minimal proper order, eq. 57, with
# the seeds-README errata applied) for the 1-DOF AMB rig (amb_1dof.yaml: m = 1 kg, ks = 4e4 N/m,
# ki = 40 N/A, current amplifier G = 1 A/V). Under a constant force A0 the coil current goes to
# zero and the rotor settles at x = -A0/ks instead of x = 0 (seeds README; paper eq. 26).
# The paper prints no rig and no pole locations: the closed-loop poles -150 +- 150j, -300, -400
# rad/s are those of the in-process checks of core/control (tests/control/test_amb_regulation.cpp),
# 1-2x the open-loop unstable pole sqrt(ks/m) = 200 rad/s and well below the 3000 rad/s amplifier.
# SAFETY: the minimal zero-power compensator always has one unstable controller pole
# (g0 = -d0/a0 < 0, seeds README): the closed loop is stable, but the law must never run open
# loop. controller_node logs this at load; in standby the law tracks the applied command through
# a stable observer (Ad - Ld*Cd, core/control/compensator_controller.h), so its shadow output
# follows the active controller's and cannot diverge.
# Loaded by config::load_controller(); unknown keys are errors.

id: amb_zero_power
type: zero_power
description: paper 002 zero-power compensator (i -> 0, x -> -A0/ks), poles -150+-150j, -300, -400
rig: ../rigs/amb_1dof.yaml
sample_period_s: 1.0e-4

limits:
  voltage_min_v: -3         # amplifier input [V] (x G = +-3 A)
  voltage_max_v: 3

design:
  poles: [[-150, 150], [-150, -150], [-300, 0], [-400, 0]]   # roots of a*g + b0*h [rad/s]
  properness: proper               # eq. 57 (h/g with a direct term)
  tracking_rate_rad_s: 1000        # standby law converges to the applied command at ~2000 rad/s
  takeover_time_constant_s: 0.02   # the offset left at a takeover fades in 20 ms
