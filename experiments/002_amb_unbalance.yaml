# Paper 002 (active magnetic bearing), section 5 on the 2-DOF rotor (amb_2dof.yaml): the rotor
# spins at 314.16 rad/s (50 Hz) with a mass-centre offset of 10 um, so the rig's PID lets it
# whirl at 50 Hz; the unbalance compensator of eq. 33 (zero whirl, regulate: displacement, with
# integral action) is switched in live on the spinning rotor and the whirl must vanish, while
# the coil current now ripples at 50 Hz to carry the rotating force (eq. 43: zero whirl and
# zero current ripple cannot both hold). The paper prints no numbers: the "paper" column is
# each claim's limit, computed for the current from the rig: m*eps*w^2 / ki = 1 kg * 1e-5 m *
# 314.16^2 / 40 N/A = 24.7 mA (plus the negative stiffness' share, 0 at zero whirl).
# Then the rotor slows to 45 Hz at plant time 12 s (scenarios/amb_speed_step.yaml) with the
# 50 Hz compensator still in: the whirl comes back, at 45 Hz, as eq. 33 says it must (the
# compensator's internal model is of one speed).

experiment:
  name: paper002_amb_unbalance
  paper: "002"
  description: unbalance compensation at 50 Hz switched in live on the spinning 2-DOF rotor

rig: ../config/rigs/amb_2dof.yaml
supervisor: ../config/supervisor/amb_2dof.yaml
scenario: scenarios/amb_speed_step.yaml
mode: lockstep
controllers:
  - ../config/controllers/amb_2dof_pid.yaml        # the rig's default, active at levitation
  - ../config/controllers/amb_unbalance_50hz.yaml

sequence:
  - levitate
  - {do: hold, for_s: 1.0, label: pid_whirl}
  - {do: activate, controller: amb_unbalance_50hz, label: compensated}
  - {do: hold, for_s: 1.5}
  - {do: hold, until_plant_s: 12.5, label: slowed}   # the speed step is at 12 s (scenario)
  - {do: hold, for_s: 1.0}
  - {do: activate, controller: amb_2dof_pid, label: back_to_pid}
  - {do: hold, for_s: 0.5}
  - land

report:
  - {name: "PID: whirl amplitude x at 50 Hz", window: {from: pid_whirl, after_s: 0, for_s: 0.4},
     signal: gap_error_m, channel: 0, statistic: amplitude, frequency_hz: 50,
     source: "sec. 5: a controller without the internal model of 50 Hz lets the rotor whirl"}
  - {name: "PID: current ripple x at 50 Hz", window: {from: pid_whirl, after_s: 0, for_s: 0.4},
     signal: coil_current_a, channel: 0, statistic: amplitude, frequency_hz: 50}
  - {name: "compensated: whirl amplitude x at 50 Hz", window: {from: compensated, after_s: 1.0, for_s: 0.4},
     signal: gap_error_m, channel: 0, statistic: amplitude, frequency_hz: 50, paper: 0, tolerance: 0.01,
     source: "eq. 33: zero whirl at the rotor speed"}
  - {name: "compensated: whirl amplitude y at 50 Hz", window: {from: compensated, after_s: 1.0, for_s: 0.4},
     signal: gap_error_m, channel: 1, statistic: amplitude, frequency_hz: 50, paper: 0, tolerance: 0.01,
     source: "eq. 33: zero whirl at the rotor speed"}
  - {name: "compensated: current ripple x at 50 Hz", window: {from: compensated, after_s: 1.0, for_s: 0.4},
     signal: coil_current_a, channel: 0, statistic: amplitude, frequency_hz: 50, paper: 24.67, tolerance: 1,
     source: "eq. 43 (whirl and ripple not both zero); m*eps*w^2/ki with the rig's values"}
  - {name: "slowed to 45 Hz: whirl amplitude x at 45 Hz", window: {from: slowed, after_s: 0.4, for_s: 0.4},
     signal: gap_error_m, channel: 0, statistic: amplitude, frequency_hz: 45,
     source: "eq. 33 holds at the design speed only: the whirl returns off it"}
  - {name: "slowed to 45 Hz: whirl amplitude x at 50 Hz", window: {from: slowed, after_s: 0.4, for_s: 0.4},
     signal: gap_error_m, channel: 0, statistic: amplitude, frequency_hz: 50,
     source: "nothing rotates at 50 Hz any more"}
  - {name: "PID -> compensator voltage jump", switch: compensated, quantity: voltage_jump_v,
     paper: 0, tolerance: 0.1, source: "not in the paper: maglev's bumpless transfer"}

plots:
  - {file: unbalance_compensation.svg, title: "Paper 002: unbalance compensation at 50 Hz switched in on the spinning rotor",
     from: compensated, before_s: 0.3, for_s: 1.5, signals: [gap_m, coil_current_a], channels: [0, 1]}
  - {file: speed_step.svg, title: "Paper 002: the rotor slowed to 45 Hz under the 50 Hz compensator",
     from: slowed, before_s: 0.7, for_s: 1.2, signals: [gap_m, coil_current_a], channels: [0, 1]}
