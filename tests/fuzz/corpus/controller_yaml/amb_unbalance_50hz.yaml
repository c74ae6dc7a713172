# Unbalance compensator of paper 002 (eqs. 29-37 and 33: zero whirl) with integral action
# (eq. 23) for the spinning 2-DOF AMB rotor (amb_2dof.yaml: m = 1 kg, ks = 4e4 N/m, ki = 40 N/A,
# Ip/It = 0.3, unbalance m*eps*omega^2 = 0.987 N at 50 Hz, current amplifier G = 1 A/V). The
# complex law on x + j*y (eqs. 36-37) is designed on a(s) = s^2 - j*(Ip/It)*omega*s - a0 at the
# rotor speed omega = 2*pi*50 rad/s, so the 50 Hz component of the whirl goes to zero; regulate:
# current nulls the current ripple instead (eq. 43), force the transmitted force (eq. 55, not
# structurally stable, section 5.5).
# The paper prints no rig and no pole locations: the closed-loop poles -150 +- 150j, -300, -400,
# -500 rad/s are those of the in-process checks of core/control (tests/control/test_amb_regulation.cpp).
# Loaded by config::load_controller(); unknown keys are errors.

id: amb_unbalance_50hz
type: unbalance
description: paper 002 unbalance compensator at 50 Hz, zero whirl, integral action (2-DOF rotor)
rig: ../rigs/amb_2dof.yaml
sample_period_s: 1.0e-4

limits:
  voltage_min_v: -3         # amplifier input [V] (x G = +-3 A)
  voltage_max_v: 3

design:
  regulate: displacement           # displacement | current | force: what must not ripple at 50 Hz
  frequency_hz: 50                 # rotor speed = unbalance frequency [Hz]
  static_regulation: integral      # integral | zero_power | none: against a constant force
  poles: [[-150, 150], [-150, -150], [-300, 0], [-400, 0], [-500, 0]]   # roots of a*g + b0*h [rad/s]
  properness: proper               # h/g with a direct term
  tracking_rate_rad_s: 1000        # standby law converges to the applied command at ~2000 rad/s
  takeover_time_constant_s: 0.02   # the offset left at a takeover fades in 20 ms
