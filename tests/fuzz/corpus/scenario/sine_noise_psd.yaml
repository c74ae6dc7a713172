scenario: {name: mixed, description: one of each}
disturbances:
  - {kind: sine, channel: 1, amplitude_n: 0.2, frequency_hz: 50, phase_rad: 0.5, start_s: 0.1, stop_s: 2}
  - {kind: white_noise, channel: 2, psd_n2_per_hz: 1.0e-4, band_hz: [5, 200], filter_order: 2, seed: 7, start_s: 0, stop_s: 1}
  - {kind: step, channel: 3, amplitude_n: -1, at_s: 0.0001}
  - {kind: unbalance, channels: [4, 5], mass_eccentricity_kg_m: 2.0e-6, speed_rad_s: 1000, phase_rad: 3, start_s: 0.5}
sensors:
  seed: 3
  gap: {noise_m: 1.0e-6, offset_m: 2.0e-5, adc_bits: 16, full_scale_m: [0, 0.01]}
  current: {noise_a: 0.01, offset_a: -0.02, adc_bits: 10, full_scale_a: [-5, 5]}
actuator: {saturation_v: [-12, 12]}
