# Rig: radial bearing of a spinning rotor, axes x and y (paper 002, Fig. 2, eqs. 7-18): per axis
# m x'' = ks x + ki i + w, coupled by the gyroscopic term and driven by the rotating unbalance
# m eps omega^2 e^{j(omega t + gamma)}; bias flux from a permanent magnet, so the
# coil carries only the control current. The paper prints no numbers: the values below are a
# plausible small test rig (open-loop unstable pole sqrt(ks/m) = 200 rad/s).
# Channel "x" = nominal_gap_m - x, "y" = nominal_gap_m - y (displacements towards each magnet).
# At 314.159 rad/s (50 Hz) the unbalance force m eps omega^2 is 0.987 N.
# Units are SI throughout; each key's unit is in its name or comment. Unknown keys are errors.

rig:
  name: amb_2dof      # rig name; DDS partition "rig/amb_2dof"
  model: amb_rotor    # plant model: amb_rotor (1 or 2 radial gap channels)

sample_period_s: 1.0e-4   # Ts, the plant tick [s]; controllers must be designed for the same Ts

amb_rotor:
  dof: 2                       # 1: one axis (Fig. 1) | 2: radial x and y (Fig. 2)
  mass_kg: 1.0                 # m, equivalent mass at the bearing [kg]
  ks_n_per_m: 4.0e4            # ks > 0, negative magnetic stiffness [N/m] (a0 = ks/m)
  ki_n_per_a: 40               # ki > 0, force per ampere of control current [N/A] (b0 = ki/m)
  coil_resistance_ohm: 2       # R of the control coil [ohm]
  inductance_h: 0.01           # L of the control coil [H] (L/R = 5 ms)
  nominal_gap_m: 5.0e-4        # air gap at zero displacement [m]
  clearance_m: 2.5e-4          # touchdown-bearing clearance |x| <= c [m] (< nominal_gap_m); rests at gap + c
  current_model: coil          # coil: L di/dt + R i = e from the actuator | ideal_current: i = G u at once
  polar_inertia_kg_m2: 0.003   # Ip [kg m^2]; 0: no gyroscopic coupling. Ip/It = 0.3, a disc-like rotor
  transverse_inertia_kg_m2: 0.01  # It [kg m^2] (> 0 when Ip > 0)
  eccentricity_m: 1.0e-5       # epsilon, unbalance mass-centre offset [m]; or unbalance_mass_kg_m (m epsilon)
  unbalance_phase_rad: 0       # gamma of eqs. (9)-(10) [rad]
  rotor_speed_rad_s: 314.159    # omega at start [rad/s]; changed at run time by the simulator's API
  rk4_substeps: 2              # RK4 sub-steps per tick of the simulator [-]

actuator:                # power stage between the commands and the coils (both axes)
  kind: current_amplifier          # the paper's current-output amplifier (§1)
  transconductance_a_per_v: 1.0    # G, commanded current per input volt [A/V]
  bandwidth_rad_s: 3000            # closed current-loop bandwidth [rad/s] (L w_a = 30 V per A of error)
  current_limit_a: 3.0             # output current limit [A]
  supply_voltage_v: 60             # compliance voltage across the coil [V]

limits:
  voltage_min_v: -3      # lowest command [V]: -3 A through G = 1 A/V
  voltage_max_v: 3       # highest command [V]
  current_max_a: 3.0     # the guard keeps the coil current below this [A]

guard:                   # plant-local guard (no network involved)
  hold_ticks: 50               # consecutive deadline misses (command held) before the guard lands the rotor
  supervisor_timeout_s: 1.0    # levitating with no supervisor heartbeat for this long: land [s]
  lockstep_timeout_s: 0.05     # lockstep mode: longest wall-clock wait for the commands of a tick [s]
  landing_rate_m_s: 0.005      # reference ramp towards the touchdown bearing while landing [m/s]
  landed_tolerance_m: 2.0e-6   # within this distance of support_gap_m the rotor counts as landed [m]
  landing_overshoot_m: 2.0e-4  # landing target beyond support_gap_m, so the body is pressed onto its support [m]
  landed_confirm_ticks: 100   # ticks resting on the support before the coils are de-energised [ticks]
  fallback_controller: ../controllers/amb_2dof_pid.yaml   # decentralised PID, one loop per axis (relative to this file)

reference:
  rate_m_s: 0.005        # default ramp rate of the gap reference [m/s] (0: jump)

channels: [x, y]         # one name per channel (<= 15 chars): the x-axis and y-axis magnets
