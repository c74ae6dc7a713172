# Example design file for maglev-design (YAML mode) on config/rigs/flexible_plate.yaml, five units:
#   build/bin/maglev-design --rig config/rigs/flexible_plate.yaml \
#       --design tools/design/flexible_plate_place_design.yaml --out /tmp/flexible_plate_servo.yaml
# Decentralised per unit, each unit designed on the plate as its coil pulls on it above the plate's
# modes (m_c = 1/(M_r^-1)_cc = 0.03 kg; unstable pole 153-156 rad/s, just beyond the plate's five
# unstable local modes at 100-125 rad/s), through the rig's current amplifier (G = 0.1 A/V,
# 1500 rad/s; state [gap, gap rate, coil current]). The units carry nearly equal shares (0.604 A
# centre, 0.602 A corners), so the five laws differ only slightly.
# What the coupled check taught (the report's "all channels together", 41 plant states): the
# plate's elastic modes (16-143 rad/s, damping ratio 0.02) sit below the loops' crossover, and an
# integrator pole near them (-30 .. -60) lags the law's phase there and undamps them; at -5 rad/s
# it does not. Their resonance stays in |S|max (about 4 at 33 rad/s, ISO zone C): a per-unit law
# adds damping only where the units are, and one slow plate mode (-0.25 rad/s) is barely reached.
id: flexible_plate_servo
description: decentralised observer servo per unit, maglev-design example (paper 003 plate)
method: place
discretise: tustin
poles: [[-200, 100], [-200, -100], -5, -1500]   # every unit: n + 1 = 4 poles [rad/s]
observer_poles: [-800, -900, -2000]             # n = 3 poles of A - L*C [rad/s]
