# Example design file for maglev-design (YAML mode), method hinf_dia, on config/rigs/plate1.yaml:
#   build/bin/maglev-design --rig config/rigs/plate1.yaml \
#       --design tools/design/plate1_hinf_dia_design.yaml --out /tmp/plate1_hinf_dia.yaml
# Paper 001's H-infinity DIA controller, one central controller per magnet on its quarter-mass
# model. design: holds the keys of the controller type hinf_dia (config/hinf_dia_controller.h),
# the same as config/controllers/plate_hinf_dia.yaml, except that gamma is found by bisection
# (the design at 1.1 x gamma_opt) instead of the paper's gamma = 1. The written file is
# type: hinf_dia with that gamma as a number.
id: plate1_hinf_dia
description: paper 001 H-infinity DIA per magnet at 1.1 x gamma_opt, maglev-design example
method: hinf_dia
design:
  disturbance_weight_gain: 5.0e3       # W_v(s) = 5e3/(s + 0.01) (seeds README)
  disturbance_weight_pole_rad_s: 0.01  # [rad/s]
  noise_weight_m: 0.5                  # W_w
  position_weight_per_m: 1.0e-2        # theta1
  velocity_weight_s_per_m: 1.0e-4      # theta2
  control_weight_per_a: 1.0e-6         # rho
  gamma: bisection                     # a number, bisection, or {low, high, rel_tol, factor}
  dia_weight_n: 1.013e-2               # N = nu*I3: (A4) must hold
  discretise: zoh
  current_loop_bandwidth_rad_s: 1000   # software current loop on plate1's voltage-driven coils
