# Decentralised PID for the ball rig, voltage output (core::PidController), on e = y - r:
# positive gains push more current when the ball falls away (the magnet pulls up; more current,
# smaller gap). Gains by coefficient matching on the voltage-driven linearisation at 1.6 mm
# (tests/core/pid_test_design.h): closed-loop poles -50+/-30j, -60 and -183 rad/s (the pole sum
# of this structure is pinned at -R/L = -343 rad/s). Reference jumps overshoot (the integral
# zero sits at -Ki/Kp = -6 rad/s); the plant's reference ramp keeps that clear of the support.
# Loaded by config::load_controller(); unknown keys are errors.

id: pid                     # controller id (<= 31 chars); its key on the wire is FNV-1a(id)
type: pid                   # registry type: pd | servo_state_feedback | pid | state_space
description: PID on the coil voltage, poles -50+/-30j, -60, -183 on the voltage-driven model
rig: ../rigs/ball.yaml      # the rig model it is designed on (relative to this file)
sample_period_s: 1.0e-4     # Ts it is discretised for [s]; must equal the rig's

limits:
  voltage_min_v: -30        # command clamp, low [V] (within the rig's limits)
  voltage_max_v: 30         # command clamp, high [V]

design:
  kp_v_per_m: 8437.87       # Kp on e = y - r [V/m]; a number for all channels or a list per channel
  ki_v_per_m_s: 51793.9     # Ki on the integral of e [V/(m*s)]
  kd_v_s_per_m: 70.4734     # Kd on the filtered d(gap)/dt [V*s/m] (derivative on the measurement)
  derivative_filter_s: 3.333e-4   # tau of the first-order derivative filter [s] (>= Ts)
  anti_windup_per_s: 10000        # Kt of back-calculation anti-windup [1/s] (0 .. 1/Ts; 0: off)
  bias: equilibrium               # u_bias: the rig's operating voltage; or bias_v: 9.33 [V]
