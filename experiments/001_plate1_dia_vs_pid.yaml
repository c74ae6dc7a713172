# Paper 001 (steel plate on four electromagnets), section 5.2.1: plate 1 (0.537 kg, plate1.yaml)
# levitated by the PID, a 1 mm reference step on all four magnets, back, then a live switch to the
# H-infinity DIA controller of eq. 21 (plate_hinf_dia.yaml) and the same step. The paper prints no
# overshoot or settling figures (Fig. 7, 10): it says the DIA's overshoot is the larger but that it
# does not ring after reaching the target as the PID does, so both are measured and the claims
# are checked in experiments/README.md. The PID is the repo's (the paper's K_PID(s) is lost).

experiment:
  name: paper001_plate1_dia_vs_pid
  paper: "001"
  description: "H-infinity DIA vs PID, 1 mm reference steps on plate 1 (0.537 kg)"

rig: ../config/rigs/plate1.yaml
supervisor: supervisor/plate1.yaml
mode: lockstep
controllers:
  - ../config/controllers/plate_pid.yaml        # the rig's default, active at levitation
  - ../config/controllers/plate_hinf_dia.yaml   # designed on plate 1 (gamma = 1, eq. 21)

sequence:
  - levitate
  - {do: settle, band_m: 2.0e-5, for_s: 0.2, timeout_s: 60}
  - {do: step, offset_m: 1.0e-3, label: pid_step}
  - {do: hold, for_s: 1.5}
  - {do: step, offset_m: 0}
  - {do: settle, band_m: 2.0e-5, for_s: 0.2, timeout_s: 60}
  - {do: activate, controller: plate_hinf_dia, label: switch}
  - {do: settle, band_m: 2.0e-5, for_s: 0.3, timeout_s: 60}
  - {do: step, offset_m: 1.0e-3, label: dia_step}
  - {do: hold, for_s: 1.5}
  - {do: step, offset_m: 0}
  - {do: settle, band_m: 2.0e-5, for_s: 0.2, timeout_s: 60}
  - land

report:
  - {name: PID 1 mm step overshoot, step: pid_step, quantity: overshoot_pct,
     source: "not in the text (Fig. 7)"}
  - {name: PID 1 mm step settling time (2 %), step: pid_step, quantity: settling_time_s,
     source: "not in the text (Fig. 7)"}
  - {name: PID ringing after the step (std over 0.5-1.5 s), window: {from: pid_step, after_s: 0.5, for_s: 1.0},
     signal: gap_error_m, channel: 0, statistic: std, source: "sec. 5.2: the PID vibrates violently after reaching the target"}
  - {name: PID -> DIA voltage jump, switch: switch, quantity: voltage_jump_v, paper: 0, tolerance: 0.5,
     source: "not in the paper: maglev's bumpless transfer"}
  - {name: DIA 1 mm step overshoot, step: dia_step, quantity: overshoot_pct,
     source: "sec. 5.2.1: the DIA's overshoot is large (Fig. 10)"}
  - {name: DIA 1 mm step settling time (2 %), step: dia_step, quantity: settling_time_s,
     source: "not in the text (Fig. 10)"}
  - {name: DIA ringing after the step (std over 0.5-1.5 s), window: {from: dia_step, after_s: 0.5, for_s: 1.0},
     signal: gap_error_m, channel: 0, statistic: std, source: "sec. 5.2: no violent vibration after reaching the target"}
  - {name: DIA steady-state error, step: dia_step, quantity: steady_state_error_m,
     source: "not in the paper; W_v = 5e3/(s + 0.01) is close to integral action"}

plots:
  - {file: pid_step.svg, title: "Paper 001: PID, 1 mm step, plate 1", from: pid_step, before_s: 0.05,
     for_s: 1.5, signals: [gap_m, coil_current_a], channels: [0, 1, 2, 3]}
  - {file: dia_step.svg, title: "Paper 001: H-infinity DIA, 1 mm step, plate 1", from: dia_step,
     before_s: 0.05, for_s: 1.5, signals: [gap_m, coil_current_a], channels: [0, 1, 2, 3]}
