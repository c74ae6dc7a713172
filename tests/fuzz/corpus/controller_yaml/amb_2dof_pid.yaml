# Decentralised PID for the 2-DOF AMB rotor rig of paper 002 (amb_2dof.yaml; amb_pid.yaml is the
# same law designed on the 1-DOF rig), one loop
# per radial axis through the rigs' current amplifiers (G = 1 A/V), e = y - r. The gains place
# (s + 300)^3 on the current-input model (m = 1 kg, ks = 4e4 N/m, ki = 40 N/A); the permanent
# magnet provides the bias, so the operating command is 0 V. Lift-off from the touchdown bearing
# is checked in tests/control. It is the rigs' fallback controller (guard.fallback_controller);
# paper 002's own compensators (zero-power, integral, unbalance) are in core/control.
# Loaded by config::load_controller().

id: amb_2dof_pid
type: pid
description: decentralised PID per axis over the current amplifiers, poles (s+300)^3 (paper 002 rotor)
rig: ../rigs/amb_2dof.yaml
sample_period_s: 1.0e-4

limits:
  voltage_min_v: -3         # amplifier input [V] (x G = +-3 A)
  voltage_max_v: 3

design:
  kp_v_per_m: 7750          # [V/m]
  ki_v_per_m_s: 6.75e5      # [V/(m*s)]
  kd_v_s_per_m: 22.5        # [V*s/m]
  derivative_filter_s: 3.333e-4
  anti_windup_per_s: 1000
  bias: equilibrium         # 0 V: the permanent-magnet bias carries the rotor
