# Paper 003's levitation test: 0-20 Hz white noise injected as a disturbance through
# electromagnet unit No. 5 (channel index 4) while the thin plate floats at 5 mm; the figure of
# merit is the standard deviation of the measured displacement (paper Fig. 12, 13). The paper
# gives no noise level: 0.05 N RMS here is ~0.6 % of the plate weight (8.86 N) per unit.
# Sensors: 1 um RMS gap noise and 12-bit ADCs, typical of eddy-current gap sensors.

scenario:
  name: flexible_plate_noise
  description: 0-20 Hz white-noise force through unit No. 5 (paper 003), from t = 1 s

disturbances:
  - kind: white_noise
    channel: 4             # unit No. 5
    rms_n: 0.05            # output RMS of the band-limited force [N]
    band_hz: [0, 20]       # 0 Hz low edge: a Butterworth low-pass at 20 Hz
    filter_order: 4        # -24 dB at 40 Hz
    seed: 1
    start_s: 1.0           # let the levitation settle first

sensors:
  seed: 2
  gap: {noise_m: 1.0e-6, adc_bits: 12, full_scale_m: [0, 0.01]}        # q = 2.44 um
  current: {noise_a: 1.0e-3, adc_bits: 12, full_scale_a: [-5, 5]}     # q = 2.44 mA

actuator:
  saturation_v: [-24, 24]
