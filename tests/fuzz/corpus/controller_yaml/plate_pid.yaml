# Decentralised PID for the plate rigs of paper 001 (plate1.yaml, plate2.yaml), one gap loop per
# magnet on the voltage drive, e = y - r. The same gains hold both plates (paper 001 swaps the
# plate under one controller); why these values, and their closed-loop check on both plates, are in
# tests/rigid_plants/test_magnet_plate_pid.cpp (slowest decay 8.5 rad/s; light damping because
# the four dominant poles of a PID on this plant sum to -R/L = -45.9 rad/s). It is the rigs'
# fallback controller (guard.fallback_controller). Loaded by config::load_controller().

id: plate_pid
type: pid
description: decentralised PID per magnet, voltage drive (paper 001 plate, both presets)
rig: ../rigs/plate1.yaml
sample_period_s: 1.0e-4

limits:
  voltage_min_v: -30
  voltage_max_v: 30

design:
  kp_v_per_m: 900           # [V/m]
  ki_v_per_m_s: 4000        # [V/(m*s)]
  kd_v_s_per_m: 30          # [V*s/m], on the filtered gap rate
  derivative_filter_s: 3.333e-4
  anti_windup_per_s: 1000
  bias: equilibrium         # R*I at the operating gap of the design rig (3.07 V per magnet)
