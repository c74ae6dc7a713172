# A lead-lag controller for the ball rig (paper 000), from the plugin in this directory
# (README.md): controller_node finds maglev_controller_lead_lag.so for `type: lead_lag` on
# MAGLEV_PLUGIN_PATH or in <prefix>/lib/maglev_hil/plugins. Unknown keys are errors.
#
# C(s) = K (1 + s/z_lead)/(1 + s/p_lead) (s + z_lag)/(s + p_lag) on the measured gap, a current
# command around the equilibrium current at the reference, a software current loop. With the
# current loop, Ts = 100 us and the one-tick delay, these gains put the closed-loop poles at
# -50 +/- 30.5j rad/s (the built-in PD's pair), -426 rad/s and the lag's -9.6 rad/s, which the
# plugin keeps out of reference steps; the lag makes the loop 4x stiffer at DC than K alone.

id: lead_lag                # controller id (<= 31 chars)
type: lead_lag              # the plugin's type: controller_node loads maglev_controller_lead_lag.so
description: lead-lag on the gap (examples/my_controller), 1500 rad/s current loop
rig: ../../config/rigs/ball.yaml   # the rig model it is designed on (relative to this file)
sample_period_s: 1.0e-4     # Ts it is discretised for [s]; must equal the rig's

limits:
  voltage_min_v: -30        # command clamp, low [V] (within the rig's limits)
  voltage_max_v: 30         # command clamp, high [V]

design:
  gain_a_per_m: 724         # K: current per metre of gap error between the corners [A/m]
  lead_zero_rad_s: 128      # z_lead [rad/s]
  lead_pole_rad_s: 600      # p_lead > z_lead [rad/s]
  lag_zero_rad_s: 2         # z_lag [rad/s]
  lag_pole_rad_s: 0.5       # 0 < p_lag <= z_lag: DC gain z_lag/p_lag = 4 x K [rad/s]
  current_loop_bandwidth_rad_s: 1500   # inner current loop (R + Kc)/L [rad/s]
