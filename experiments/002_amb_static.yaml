# Paper 002 (active magnetic bearing), sections 4.1-4.2 on the 1-DOF rotor (amb_1dof.yaml)
# under a constant 2 N load A0 (scenarios/amb_static_load.yaml): levitated by the rig's PID,
# then integral compensation switched in live (the displacement must go to zero, eq. 23), then
# zero-power control (the coil current must go to zero and the rotor settle at z = -A0/ks,
# eqs. 21 and 26: 2 N / 4e4 N/m = 50 um), then back to the PID to land.
# The paper prints no rig and no numbers (pure theory): the "paper" column is each claim's
# limit with the rig's A0 and ks, and the tolerance is what the numbers must meet.

experiment:
  name: paper002_amb_static
  paper: "002"
  description: integral compensation (z -> 0) and zero-power control (i -> 0, z -> -A0/ks) under a 2 N load

rig: ../config/rigs/amb_1dof.yaml
supervisor: ../config/supervisor/amb_1dof.yaml
scenario: scenarios/amb_static_load.yaml
mode: lockstep
controllers:
  - ../config/controllers/amb_pid.yaml         # the rig's default, active at levitation
  - ../config/controllers/amb_integral.yaml
  - ../config/controllers/amb_zero_power.yaml

sequence:
  - levitate
  - {do: settle, band_m: 5.0e-6, for_s: 0.2, timeout_s: 30}
  - {do: activate, controller: amb_integral, label: integral}
  - {do: hold, for_s: 1.0}
  - {do: activate, controller: amb_zero_power, label: zero_power}
  - {do: hold, for_s: 1.5}
  - {do: activate, controller: amb_pid, label: back_to_pid}
  - {do: settle, band_m: 5.0e-6, for_s: 0.2, timeout_s: 30}
  - land

report:
  - {name: "integral: displacement z (mean)", window: {from: integral, after_s: 0.7, for_s: 0.2},
     signal: gap_error_m, channel: 0, statistic: mean, paper: 0, tolerance: 0.1,
     source: "eq. 23: g = s*g~ gives zero static displacement"}
  - {name: "integral: coil current (mean)", window: {from: integral, after_s: 0.7, for_s: 0.2},
     signal: coil_current_a, channel: 0, statistic: mean, paper: 50, tolerance: 1,
     source: "statics: i = A0/ki = 2 N / 40 N/A carries the load"}
  - {name: "integral -> zero power voltage jump", switch: zero_power, quantity: voltage_jump_v,
     paper: 0, tolerance: 0.1, source: "not in the paper: maglev's bumpless transfer"}
  - {name: "zero power: coil current (mean)", window: {from: zero_power, after_s: 1.2, for_s: 0.2},
     signal: coil_current_a, channel: 0, statistic: mean, paper: 0, tolerance: 1,
     source: "eq. 26: h = s*h~ gives zero static current"}
  - {name: "zero power: displacement z (mean)", window: {from: zero_power, after_s: 1.2, for_s: 0.2},
     signal: gap_error_m, channel: 0, statistic: mean, paper: -50, tolerance: 1,
     source: "eqs. 21, 26: z = -A0/ks, 50 um towards the magnet (A0 = 2 N, ks = 4e4 N/m): gap - reference = -50 um"}

plots:
  - {file: integral_and_zero_power.svg, title: "Paper 002: PID -> integral -> zero power under a 2 N load (1-DOF AMB)",
     from: integral, before_s: 0.2, for_s: 2.8, signals: [gap_m, coil_current_a], channels: [0]}
