# ISO 14839-3 sensitivity of paper 000's servo loop, measured on the running loop (issue 14
# item 4): a Schroeder multisine of 5 mV per line, 2 Hz - 4 kHz, added at the controller's
# output while the ball floats (scenarios/ball_sensitivity.yaml); S = V/D at each line from
# whole periods of the recording, set against the model of the same loop (the rig's
# linearisation with ZOH, the one-tick delay and the servo as the registry builds it). The
# paper prints no sensitivity: the comparison is with the model, within 10 %, same zone.

experiment:
  name: paper000_ball_sensitivity
  paper: "000"
  description: input sensitivity |S| of the servo loop on the running ball, ISO 14839-3 zone

rig: ../config/rigs/ball.yaml
supervisor: ../config/supervisor/ball.yaml
scenario: scenarios/ball_sensitivity.yaml
mode: lockstep
controllers:
  - ../config/controllers/ball_servo.yaml

sequence:
  - levitate
  - {do: settle, band_m: 2.0e-5, for_s: 0.2, timeout_s: 30, label: floating}
  - {do: hold, for_s: 3.0}
  - land

report:
  - {name: "|S|max, servo loop", sensitivity: floating, quantity: peak_sensitivity, channel: 0,
     model: servo, tolerance_pct: 10, source: "model of the same sampled loop (maglev-review sensitivity)"}
  - {name: "frequency of |S|max", sensitivity: floating, quantity: peak_frequency_hz, channel: 0,
     model: servo, source: "model of the same sampled loop"}
