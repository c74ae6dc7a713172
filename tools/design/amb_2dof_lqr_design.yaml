# Example design file for maglev-design (YAML mode) on config/rigs/amb_2dof.yaml, axes x and y:
#   build/bin/maglev-design --rig config/rigs/amb_2dof.yaml \
#       --design tools/design/amb_2dof_lqr_design.yaml --out /tmp/amb_2dof_lqr.yaml
# Decentralised per axis on the 1-DOF bearing of the same rotor (unstable pole sqrt(ks/m) =
# 200 rad/s, current amplifier G = 1 A/V at 3000 rad/s; state [gap, gap rate, coil current]); the
# gyroscopic coupling of the spinning rotor (Ip/It = 0.3 at 314 rad/s) is left to the coupled check.
# LQR weights (Bryson): 0.3 mm of gap and 3 um*s of integrated error cost as much as 1 V of
# command (1 A); heavier weights hit solve_care's relative imaginary-axis test (core/design/README.md).
id: amb_2dof_lqr
description: decentralised LQR observer servo per axis, maglev-design example (paper 002 rotor)
method: lqr
discretise: tustin
channels:
  - names: [x, y]
    Q: [[1.0e7, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 1.0e11]]
    R: [[1]]
    observer_poles: [-1000, -1200, -4000]
