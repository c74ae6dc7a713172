# The soak's scenario for paper 000's ball (experiments/scenarios/ has none with noise for the
# ball): band-limited force noise on the ball plus noisy, quantised gap and current sensors, so
# that every tick of a long run carries fresh values through the controllers, the trace and the
# recorder's compression, instead of a constant the loop could settle into.
# Levels: 0.05 N RMS is 0.6 % of the ball's weight (7.84 N), the share flexible_plate_noise.yaml
# gives the plate; the sensor figures are that file's (typical eddy-current gap sensors).

scenario:
  name: ball_soak_noise
  description: 0-20 Hz white-noise force (0.05 N RMS) on the ball, noisy 12-bit gap and current sensors

disturbances:
  - kind: white_noise
    channel: 0
    rms_n: 0.05            # output RMS of the band-limited force [N]
    band_hz: [0, 20]       # 0 Hz low edge: a Butterworth low-pass at 20 Hz
    filter_order: 4
    seed: 1
    start_s: 0

sensors:
  seed: 2
  gap: {noise_m: 1.0e-6, adc_bits: 12, full_scale_m: [0, 0.005]}      # q = 1.22 um
  current: {noise_a: 1.0e-3, adc_bits: 12, full_scale_a: [-5, 5]}     # q = 2.44 mA

actuator:
  saturation_v: [-30, 30]   # the rig's own rails
