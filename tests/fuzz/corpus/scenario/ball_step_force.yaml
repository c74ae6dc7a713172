# Paper 000's ball under a 0.5 N downward force step while it floats at 1.6 mm: the gap sags
# transiently and an integrating controller (the servo) brings it back to the reference; the
# PD keeps a static offset of F/(Ki·Kp − Kx). Ideal sensors apart from a 12-bit gap ADC.
# Units are SI; each key's unit is in its name. Loaded by config::load_scenario().

scenario:
  name: ball_step_force
  description: 0.5 N force step on the levitated ball at t = 2 s, released at t = 3 s

disturbances:
  - {kind: step, channel: 0, amplitude_n: 0.5, at_s: 2.0, until_s: 3.0}   # + = away from the magnet

sensors:
  seed: 1
  gap: {noise_m: 0, adc_bits: 12, full_scale_m: [0, 0.005]}   # q = 1.22 um

actuator:
  saturation_v: [-30, 30]   # the power stage's own rails, independent of the plant guard
