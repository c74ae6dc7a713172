# Example design file for maglev-design (YAML mode) on config/rigs/plate1.yaml, four magnets:
#   build/bin/maglev-design --rig config/rigs/plate1.yaml \
#       --design tools/design/plate1_place_design.yaml --out /tmp/plate1_servo.yaml
# Decentralised as paper 001: each magnet designed on its quarter-mass model (m/4 = 0.134 kg,
# voltage-driven coil R = 10 ohm, L = 0.218 H; state [gap, gap rate, coil current]), open-loop
# poles +50.1, -50.1, -45.9 rad/s. The four identical laws are judged together on the coupled
# heave/pitch/roll plate (the report's "all channels together").
id: plate1_servo
description: decentralised observer servo per magnet, maglev-design example (plate 1)
method: place                                # place | lqr
discretise: tustin                           # zoh | tustin
channels:                                    # which design each of the rig's channels gets
  - names: [magnet1, magnet2, magnet3, magnet4]
    poles: [[-40, 30], [-40, -30], -60, -80]  # n + 1 = 4 poles of the servo [rad/s]
    observer_poles: [-250, -300, -350]        # n = 3 poles of A - L*C [rad/s]
