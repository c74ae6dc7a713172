# Discrete state-space law for the ball rig (core::StateSpaceController) on y' = y - r, given
# here as a continuous controller and discretised at load (Tustin). It is the PID of
# ball_pid.yaml with its filtered derivative, C(s) = Kp + Ki/s + Kd*s/(tau*s + 1), tau = 1/3000 s,
# as states [integral of y', derivative filter]: A = [[0, 0], [0, -1/tau]], B = [1; 1/tau],
# C = [Ki, -Kd/tau], D = Kp + Kd/tau. maglev-design writes files of this type (as Ad..Dd).
# Loaded by config::load_controller(); unknown keys are errors.

id: state_space             # controller id (<= 31 chars); its key on the wire is FNV-1a(id)
type: state_space           # registry type: pd | servo_state_feedback | pid | state_space
description: continuous PID as a state-space law, Tustin at 100 us
rig: ../rigs/ball.yaml      # the rig model it is designed on (relative to this file)
sample_period_s: 1.0e-4     # Ts it is discretised for [s]; must equal the rig's

limits:
  voltage_min_v: -30        # command clamp, low [V] (within the rig's limits)
  voltage_max_v: 30         # command clamp, high [V]

design:
  # continuous controller, input y - r [m], output volts; lists of rows
  A: [[0, 0], [0, -3000]]
  B: [[1], [3000]]
  C: [[51793.9, -211420.2]]
  D: [[219858.07]]
  discretise: tustin        # zoh | tustin (optional prewarp_rad_s for tustin)
  # or the discrete law directly: Ad, Bd, Cd, Dd (for sample_period_s), without discretise
  bias: equilibrium         # u_op: the rig's operating voltage; or bias_v: 9.33 [V]
