# Example design file for maglev-design (YAML mode) on config/rigs/ball.yaml:
#   build/bin/maglev-design --rig config/rigs/ball.yaml --design tools/design/ball_lqr_design.yaml --out /tmp/ball_lqr.yaml
# LQR servo on the voltage-driven model, state [gap, velocity, current, integral of r - y].
# Bryson-style weights: 0.1 mm of gap and 10 um*s of integrated error cost as much as 10 V.
id: ball_lqr
description: LQR servo with observer, maglev-design example
method: lqr                                  # place | lqr
Q: [[1.0e8, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 1.0e11]]
R: [[0.01]]
# method: place
# poles: [[-50, 30], [-50, -30], -60, -343]  # n + 1 closed-loop poles [rad/s]
observer_poles: [-400, -450, -500]           # poles of A - L*C [rad/s]
discretise: tustin                           # zoh | tustin
