# ISO 14839-3 sensitivity of paper 002's magnetic bearing (amb_1dof.yaml, or axis x of
# amb_2dof.yaml): a multisine test voltage at the current amplifier's input, added to the active
# controller's command while the rotor levitates (plant_server/plant_loop.h); `maglev-review
# sensitivity REC.mcap --rig config/rigs/amb_1dof.yaml --controller config/controllers/amb_pid.yaml`
# estimates S = V/D at every line and sets |S|max and its zone beside the sampled-loop model's.
# Units are SI; each key's unit is in its name. Loaded by config::load_scenario().

scenario:
  name: amb_sensitivity
  description: Schroeder multisine 2-2000 Hz at the amplifier input, 2 mV per line

disturbances: []

injection:
  kind: multisine
  channel: 0
  amplitude_v: 0.002        # each line [V] (x G = 1 A/V: 2 mA)
  period_s: 0.5             # 5000 samples: lines on multiples of 2 Hz
  band_hz: [2, 2000]
  lines_per_decade: 40
