# ISO 14839-3 sensitivity of paper 000's levitated ball: a multisine test voltage is added to the
# active controller's command on its way to the coil (plant_server/plant_loop.h) while the ball
# levitates; `maglev-review sensitivity REC.mcap --rig config/rigs/ball.yaml --controller
# config/controllers/ball_pd.yaml` estimates S = V/D at every line and sets |S|max and its zone
# beside the sampled-loop model's. Ideal sensors, so the lines carry no noise.
# Units are SI; each key's unit is in its name. Loaded by config::load_scenario().

scenario:
  name: ball_sensitivity
  description: Schroeder multisine 2-4000 Hz at the coil voltage, 5 mV per line

disturbances: []

injection:
  kind: multisine
  channel: 0
  amplitude_v: 0.005        # each line [V]
  period_s: 0.5             # 5000 samples: lines on multiples of 2 Hz, whole periods in any window
  band_hz: [2, 4000]
  lines_per_decade: 40      # log-spaced harmonics
