# Paper 002's 2-DOF magnetic bearing rotor with a mass unbalance: the centrifugal force
# m·e·w^2 (1e-5 kg·m at 300 rad/s: 0.9 N) rotates through the x and y bearing channels 0 and 1,
# the disturbance that the paper's unbalance compensation cancels. Ideal sensors.

scenario:
  name: amb_unbalance
  description: rotating unbalance 1e-5 kg m at 300 rad/s on channels 0 (x) and 1 (y)

disturbances:
  - {kind: unbalance, channels: [0, 1], mass_eccentricity_kg_m: 1.0e-5, speed_rad_s: 300, phase_rad: 0}
