# Integral compensator of paper 002 (eq. 23, Fig. 3; minimal proper order by the same constrained
# pole placement as eq. 57, core/control/amb_compensators.h) for the 1-DOF AMB rig (amb_1dof.yaml:
# m = 1 kg, ks = 4e4 N/m, ki = 40 N/A, current amplifier G = 1 A/V): zero steady displacement
# under a constant force A0, the coil carrying i = -A0/ki.
# The paper prints no rig and no pole locations: the closed-loop poles -150 +- 150j, -300, -400
# rad/s are those of the in-process checks of core/control (tests/control/test_amb_regulation.cpp).
# Loaded by config::load_controller(); unknown keys are errors.

id: amb_integral
type: integral
description: paper 002 integral compensator (x -> 0 under a constant force), poles -150+-150j, -300, -400
rig: ../rigs/amb_1dof.yaml
sample_period_s: 1.0e-4

limits:
  voltage_min_v: -3         # amplifier input [V] (x G = +-3 A)
  voltage_max_v: 3

design:
  poles: [[-150, 150], [-150, -150], [-300, 0], [-400, 0]]   # roots of a*g + b0*h [rad/s]
  properness: proper               # h/g with a direct term
  tracking_rate_rad_s: 1000        # standby law converges to the applied command at ~2000 rad/s
  takeover_time_constant_s: 0.02   # the offset left at a takeover fades in 20 ms
