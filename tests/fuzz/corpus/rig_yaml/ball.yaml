# Rig: one steel ball under one electromagnet (paper 000, Table 1).
# Units are SI throughout; each key's unit is in its name or comment.
# Loaded by config::load_rig(); unknown keys are errors.

rig:
  name: ball          # rig name; DDS partition "rig/ball" (letters, digits, _ - .; <= 31 chars)
  model: ball         # plant model: ball (single magnet, one gap channel)

sample_period_s: 1.0e-4   # Ts, the plant tick [s]; controllers must be designed for the same Ts

ball:
  mass_kg: 0.8                 # m, ball mass [kg]
  coil_turns: 500              # N, coil turns [-]
  core_area_m2: 3.0e-4         # S, magnet pole face area [m^2]
  magnetic_path_m: 0.1         # l, iron path length [m]
  relative_permeability: 3000  # mu_s, relative permeability of the core [-] (>= 1)
  coil_resistance_ohm: 10      # R, coil resistance [ohm]
  inductance_h:                # L [H]; empty: N^2 mu0 S / (l/mu_s + 2X) at operating_gap_m (0.02915 H)
  gravity_m_s2: 9.8            # g [m/s^2]
  operating_gap_m: 1.6e-3      # X, levitation operating gap [m]
  support_gap_m: 3.0e-3        # gap at which the ball rests on its support [m] (> operating_gap_m)
  magnet_face_gap_m: 0         # gap at the mechanical stop at the magnet face [m] (< operating_gap_m)
  rk4_substeps: 4              # RK4 sub-steps per tick of the simulator [-]

actuator:                # power stage between the command and the coil (all coils of the rig)
  kind: voltage          # voltage: the command is the coil voltage | current_amplifier: a transconductance stage
  # with kind: current_amplifier, also (the command is then the amplifier input [V]):
  # transconductance_a_per_v: 0.5   # G, commanded current per input volt [A/V]
  # bandwidth_rad_s: 3000           # closed current-loop bandwidth [rad/s]
  # current_limit_a: 3.0            # output current limit [A]
  # supply_voltage_v: 30            # compliance voltage across the coil [V]

limits:
  voltage_min_v: -30     # lowest coil voltage the amplifier applies [V] (<= 0)
  voltage_max_v: 30      # highest coil voltage [V] (> voltage_min_v)
  current_max_a: 3.0     # the guard limits the voltage so the coil current stays below this [A]

guard:                   # plant-local guard (no network involved)
  hold_ticks: 50               # consecutive deadline misses (voltage held) before the guard lands the ball
  supervisor_timeout_s: 1.0    # levitating with no supervisor heartbeat for this long: land [s]
  lockstep_timeout_s: 0.05     # lockstep mode: longest wall-clock wait for the commands of a tick [s]
  landing_rate_m_s: 0.005      # reference ramp towards the support while landing [m/s]
  landed_tolerance_m: 2.0e-5   # within this distance of support_gap_m the ball counts as landed [m]
  landing_overshoot_m: 2.0e-4  # landing target beyond support_gap_m, so the body is pressed onto its support [m]
  landed_confirm_ticks: 100   # ticks resting on the support before the coils are de-energised [ticks]
  fallback_controller: ../controllers/ball_pd.yaml   # safety controller run inside the plant (relative to this file)

reference:
  rate_m_s: 0.004        # default ramp rate of the gap reference [m/s] (0: jump)

channels: [gap]          # one name per channel (<= 15 chars); the ball has one
