# Paper 003 (thin 800 x 600 x 0.24 mm steel plate on five electromagnet units), section 5: the
# plate levitated at 5 mm under a 0-20 Hz white-noise force injected through unit No. 5
# (channel 4; scenarios/flexible_plate_noise.yaml, 0.05 N RMS from t = 1 s), and the standard
# deviation of each unit's displacement. The paper shows these only in Fig. 12 (means of five
# runs, for GA-optimised permanent-magnet layouts this rig does not have) and prints no noise
# level, so the rows are ours alone; the paper's claim is about the layouts (lowest deviation
# at W_Z = W_D = 0.5), which issue 16's layout study takes up. The controller is the repo's
# decentralised PID (the paper's state-feedback gains are not printed).

experiment:
  name: paper003_flexible_plate_noise
  paper: "003"
  description: displacement standard deviation per unit under 0-20 Hz noise from unit No. 5

rig: ../config/rigs/flexible_plate.yaml
supervisor: ../config/supervisor/flexible_plate.yaml
scenario: scenarios/flexible_plate_noise.yaml
mode: lockstep
controllers:
  - ../config/controllers/flexible_plate_pid.yaml

sequence:
  - levitate
  - {do: hold, until_plant_s: 1.0}          # the noise starts at plant time 1 s
  - {do: hold, for_s: 1.0, label: noise}    # let the levitation settle under it
  - {do: hold, for_s: 4.0}
  - land

report:
  - {name: unit 1 displacement std, window: {from: noise, after_s: 0, for_s: 4.0}, signal: gap_error_m,
     channel: 0, statistic: std, source: "Fig. 12 (not in the text)"}
  - {name: unit 2 displacement std, window: {from: noise, after_s: 0, for_s: 4.0}, signal: gap_error_m,
     channel: 1, statistic: std, source: "Fig. 12 (not in the text)"}
  - {name: unit 3 displacement std, window: {from: noise, after_s: 0, for_s: 4.0}, signal: gap_error_m,
     channel: 2, statistic: std, source: "Fig. 12 (not in the text)"}
  - {name: unit 4 displacement std, window: {from: noise, after_s: 0, for_s: 4.0}, signal: gap_error_m,
     channel: 3, statistic: std, source: "Fig. 12 (not in the text)"}
  - {name: unit 5 displacement std (the noisy unit), window: {from: noise, after_s: 0, for_s: 4.0},
     signal: gap_error_m, channel: 4, statistic: std, source: "Fig. 12 (not in the text)"}

plots:
  - {file: noise.svg, title: "Paper 003: flexible plate under 0-20 Hz noise from unit No. 5",
     from: noise, before_s: 0.5, for_s: 4.0, signals: [gap_m, coil_current_a], channels: [0, 1, 2, 3, 4]}
