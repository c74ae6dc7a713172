# Servo state feedback with integrator for the ball rig (paper 000 section 3.2): gains placed
# by pole placement on the rig's current-input model at the operating gap.
# Loaded by config::load_controller(); unknown keys are errors.

id: servo                   # controller id (<= 31 chars); its key on the wire is FNV-1a(id)
type: servo_state_feedback  # registry type: pd | servo_state_feedback
description: servo state feedback + integrator, poles -50+/-30j, -60 (paper 000)
rig: ../rigs/ball.yaml      # the rig model it is designed on (relative to this file)
sample_period_s: 1.0e-4     # Ts it is discretised for [s]; must equal the rig's

limits:
  voltage_min_v: -30        # command clamp, low [V] (within the rig's limits)
  voltage_max_v: 30         # command clamp, high [V]

design:
  poles: [[-50, 30], [-50, -30], [-60, 0]]   # closed-loop poles [re, im] [rad/s]: gap, velocity, integrator
  operating_gap_m: 1.6e-3                    # gap the model is linearised at [m] (default: the rig's)
  derivative_filter_s: 3.333e-4              # tau of the filtered velocity estimate [s] (>= Ts)
  current_loop_bandwidth_rad_s: 1500         # inner current loop (R + Kc)/L [rad/s]
  # or: current_loop_gain_v_per_a: 33.7      # Kc directly [V/A] (give exactly one of the two)
