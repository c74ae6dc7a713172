# H-infinity DIA controller of paper 001 (central controller of eq. 8 from the Riccati equations
# 4 and 6, conditions (A1)-(A4)) for steel plate 1 on four electromagnets (plate1.yaml), one
# identical decentralised law per magnet, each designed on that magnet's quarter-mass model
# (Table 3, eqs. 10-14: m/4 = 0.134 kg, X = 5 mm, k = 8.50e-4 N m^2/A^2, x0 = 2.80 mm; current
# input). The generalized plant of the lost eq. 19 is the seeds README's reconstruction; its
# weights are eq. 20's except W_v = 5e3/(s + 0.01), 100x below the printed gain, which is what
# reproduces the printed K_DIA(s) of eq. 21 within 3 % (poles -9.78e-3, -224, -6250; zeros -7.48,
# -49.3; gain 1.96e6; tests/design/test_hinf_dia.cpp and tests/control/test_paper_controllers.cpp).
# gamma = 1 as in the paper (gamma_opt of this plant is about 0.059); N = 1.013e-2*I3 is the
# paper's initial-state weight, and (A4) is checked with it.
# The paper drives its coils with current amplifiers; plate1.yaml's coils are voltage driven
# (R = 10 ohm, L = 0.218 H, both assumed), so the current command goes through a software current
# loop of 1000 rad/s (Kc = 208 V/A), ~10x the loop's crossover.
# Loaded by config::load_controller(); unknown keys are errors.

id: plate_hinf_dia
type: hinf_dia
description: paper 001 H-infinity DIA controller per magnet (gamma = 1, eq. 21), plate 1
rig: ../rigs/plate1.yaml
sample_period_s: 1.0e-4

limits:
  voltage_min_v: -30
  voltage_max_v: 30

design:
  disturbance_weight_gain: 5.0e3       # W_v(s) = 5e3/(s + 0.01) (seeds README; eq. 20 prints 5e5)
  disturbance_weight_pole_rad_s: 0.01  # [rad/s] (eq. 20)
  noise_weight_m: 0.5                  # W_w (eq. 20)
  position_weight_per_m: 1.0e-2        # theta1 (eq. 20, Theta = diag(1e-2, 1e-4))
  velocity_weight_s_per_m: 1.0e-4      # theta2
  control_weight_per_a: 1.0e-6         # rho (eq. 20)
  gamma: 1.0                           # the paper's gamma
  dia_weight_n: 1.013e-2               # N = 1.013e-2 * I3 (paper), (A4) must hold
  discretise: zoh                      # K(s) -> discrete law at Ts = 100 us
  current_loop_bandwidth_rad_s: 1000   # software current loop on the voltage-driven coils [rad/s]
