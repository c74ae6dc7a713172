# Decentralised PID for paper 003's flexible plate, one gap loop per unit through the rig's current
# amplifiers (G = 0.1 A/V), e = y - r. The per-unit design is the one of
# tests/flexible_plate/test_plate_levitation.cpp (340 A/m, 2000 A/(m*s), 3.6 A*s/m on a fifth of
# the plate: poles near -60 +/- 60j rad/s plus a slow integrator) expressed as amplifier input
# volts (divided by G). It is the rig's fallback controller. Loaded by config::load_controller().

id: flexible_plate_pid
type: pid
description: decentralised PID per unit over the current amplifiers (paper 003 plate)
rig: ../rigs/flexible_plate.yaml
sample_period_s: 1.0e-4

limits:
  voltage_min_v: -20
  voltage_max_v: 20

design:
  kp_v_per_m: 3400          # [V/m] = 340 A/m / G
  ki_v_per_m_s: 20000       # [V/(m*s)]
  kd_v_s_per_m: 36          # [V*s/m]
  derivative_filter_s: 3.0e-4
  anti_windup_per_s: 1000
  bias: equilibrium         # I/G at 5 mm (about 6 V for 0.6 A)
