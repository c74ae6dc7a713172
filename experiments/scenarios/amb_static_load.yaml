# Paper 002's constant load on the 1-DOF magnetic bearing (amb_1dof.yaml): a 2 N force on the
# rotor from the start, the disturbance against which integral compensation drives the
# displacement to zero and zero-power control drives the coil current to zero, the rotor then
# resting where the magnets' negative stiffness alone carries the load: z = -A0/ks
# (A0 = 2 N, ks = 4e4 N/m: 50 um). Ideal sensors.

scenario:
  name: amb_static_load
  description: constant 2 N load on the 1-DOF bearing rotor from t = 0

disturbances:
  - {kind: step, channel: 0, amplitude_n: 2.0, at_s: 0.0}   # + = away from the magnet
