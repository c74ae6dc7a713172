# Paper 000 (steel ball under one electromagnet, Table 1): servo state feedback with integrator
# (poles -50±30j, -60) and PD, each answering a 0.5 mm reference step at the 1.6 mm operating
# gap, with a live switch servo -> PD between the steps. The paper is a simulation with an ideal
# current source; this rig is voltage driven behind a 1500 rad/s software current loop, and the
# printed servo gains are in mixed units (seeds README), so the servo here is the same poles on
# the physical model. ball_pd is a PD with poles -50±30j, not the paper's printed gains.
# Run: build/bin/maglev-experiment run experiments/000_ball.yaml (tools/experiment/README.md).

experiment:
  name: paper000_ball
  paper: "000"
  description: servo and PD reference steps of 0.5 mm at 1.6 mm, live switch servo -> PD

rig: ../config/rigs/ball.yaml
supervisor: ../config/supervisor/ball.yaml
mode: lockstep
controllers:
  - ../config/controllers/ball_servo.yaml   # id servo, active at levitation
  - ../config/controllers/ball_pd.yaml      # id pd

sequence:
  - levitate
  - {do: settle, band_m: 2.0e-5, for_s: 0.2, timeout_s: 30}
  - {do: step, offset_m: 5.0e-4, label: servo_step}
  - {do: hold, for_s: 1.0}
  - {do: activate, controller: pd, label: switch}
  - {do: hold, for_s: 0.5}
  - {do: step, offset_m: 0, label: pd_step}
  - {do: hold, for_s: 1.0}
  - land

report:
  - {name: servo step settling time (2 %), step: servo_step, quantity: settling_time_s,
     paper: 0.15, source: "§3.3, Fig. 5: follows the target in 0.15 s (reading of the figure)"}
  - {name: servo step overshoot, step: servo_step, quantity: overshoot_pct,
     source: "not in the text (Fig. 5)"}
  - {name: servo steady-state error, step: servo_step, quantity: steady_state_error_m,
     paper: 0, tolerance: 2, source: "§3.2 after eq. 27: e(t) -> 0 (integral action)"}
  - {name: switch servo -> pd voltage jump, switch: switch, quantity: voltage_jump_v,
     paper: 0, tolerance: 0.5, source: "not in the paper: maglev's bumpless transfer"}
  - {name: PD step settling time (2 %), step: pd_step, quantity: settling_time_s,
     paper: 0.2, source: "§3.3, Fig. 3: follows in about 0.2 s"}
  - {name: PD step overshoot, step: pd_step, quantity: overshoot_pct,
     source: "not in the text (Fig. 3)"}
  - {name: PD steady-state error, step: pd_step, quantity: steady_state_error_m,
     paper: 0, tolerance: 2, source: "§3.3: follows with no steady-state error"}

plots:
  - {file: servo_step.svg, title: "Paper 000: servo state feedback, +0.5 mm step",
     from: servo_step, before_s: 0.05, for_s: 0.6,
     signals: [gap_m, coil_current_a, applied_voltage_v], channels: [0]}
  - {file: switch_and_pd_step.svg, title: "Paper 000: live switch servo -> PD, then the PD's -0.5 mm step",
     from: switch, before_s: 0.1, for_s: 1.2,
     signals: [gap_m, applied_voltage_v], channels: [0]}
