# PD controller for the ball rig (paper 000 eq. 20, on the current command, with
# equilibrium-current feedforward). Loaded by config::load_controller(); unknown keys are errors.
# These gains place the closed-loop poles of the current-input model at -50 +/- 30j rad/s
# (the servo's dominant pair); the paper's printed Kp = 1500, Kd = 50 are per millimetre.

id: pd                      # controller id (<= 31 chars); its key on the wire is FNV-1a(id)
type: pd                    # registry type: pd | servo_state_feedback
description: PD, poles -50+/-30j on the current-input model, 1500 rad/s current loop
rig: ../rigs/ball.yaml      # the rig model it is designed on (relative to this file)
sample_period_s: 1.0e-4     # Ts it is discretised for [s]; must equal the rig's

limits:
  voltage_min_v: -30        # command clamp, low [V] (within the rig's limits)
  voltage_max_v: 30         # command clamp, high [V]

design:
  kp_a_per_m: 738.6         # Kp: current per metre of gap error y - r [A/m] (> 0)
  kd_a_s_per_m: 4.758       # Kd: current per metre/second of gap velocity [A*s/m] (> 0)
  derivative_filter_s: 3.333e-4          # tau of the filtered derivative [s] (>= Ts)
  current_loop_bandwidth_rad_s: 1500     # inner current loop (R + Kc)/L [rad/s]
  # or: current_loop_gain_v_per_a: 33.7  # Kc directly [V/A] (give exactly one of the two)
