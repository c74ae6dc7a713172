# ISO 14839-3 sensitivity of the 1-DOF magnetic bearing under its PID (paper 002's rotor),
# measured on the running loop (issue 14 item 4): a Schroeder multisine of 2 mV per line,
# 2 Hz - 2 kHz, at the amplifier input (scenarios/amb_sensitivity.yaml), S from whole periods of
# the recording against the model of the same sampled loop, within 10 %, same zone. ISO
# 14839-3 is the AMB standard; the paper prints no sensitivity.

experiment:
  name: paper002_amb_sensitivity
  paper: "002"
  description: input sensitivity |S| of the 1-DOF bearing's PID loop on the running rotor, ISO 14839-3 zone

rig: ../config/rigs/amb_1dof.yaml
supervisor: ../config/supervisor/amb_1dof.yaml
scenario: scenarios/amb_sensitivity.yaml
mode: lockstep
controllers:
  - ../config/controllers/amb_pid.yaml

sequence:
  - levitate
  - {do: settle, band_m: 2.0e-6, for_s: 0.2, timeout_s: 30, label: floating}
  - {do: hold, for_s: 3.0}
  - land

report:
  - {name: "|S|max, PID loop", sensitivity: floating, quantity: peak_sensitivity, channel: 0,
     model: amb_pid, tolerance_pct: 10, source: "model of the same sampled loop (maglev-review sensitivity)"}
  - {name: "frequency of |S|max", sensitivity: floating, quantity: peak_frequency_hz, channel: 0,
     model: amb_pid, source: "model of the same sampled loop"}
