# Rig: steel plate 1 (500 x 500 x 0.3 mm, 0.537 kg) held by four electromagnets (paper 001,
# Tables 2 and 3), the paper's nominal plant. Rigid plate in heave, pitch and roll; one gap
# sensor and one coil per magnet. Units are SI throughout; each key's unit is in its name or
# comment. Values the paper does not give are marked "assumed" (core/rigid_plants/README.md).
# Loaded by config::load_rig(); unknown keys are errors.

rig:
  name: plate1          # rig name; DDS partition "rig/plate1"
  model: magnet_plate   # rigid plate on four magnets (four gap channels)

sample_period_s: 1.0e-4   # Ts, the plant tick [s]

magnet_plate:
  preset: plate1                  # plate1 | plate2: fills every key; keys below override it
  mass_kg: 0.537                  # m, plate mass [kg] (Table 2; Table 3's quarter mass 0.134 kg)
  side_m: 0.5                     # square plate side [m] (Table 2: 500 x 500 mm)
  thickness_m: 0.3e-3             # [m] (Table 2); only enters the tilt inertia m(a^2 + t^2)/12
  # magnet centres relative to the plate centre [m], channel order (quadrants I-IV); assumed:
  # the quadrant centroids (the paper's layout figure is lost; its frame is 600 x 600 mm)
  magnet_positions_m: [[0.125, 0.125], [-0.125, 0.125], [-0.125, -0.125], [0.125, -0.125]]
  force_constant_n_m2_per_a2: 8.50e-4   # k in f = k (i / (x + x0))^2 [N m^2/A^2] (Table 3)
  gap_offset_m: 2.80e-3           # x0 [m] (Table 3)
  coil_resistance_ohm: 10         # R [ohm]; assumed (not in the paper)
  inductance_h: 0.218             # L [H]; assumed 2k/(X + x0), paper 000's ideal-circuit relation
  gravity_m_s2: 9.8               # g [m/s^2]
  operating_gap_m: 5.0e-3         # X, steady gap [m] (Table 3); I = 0.3069 A per magnet here
  support_gap_m: 8.0e-3           # gap at which the plate rests on its supports [m]; assumed
  magnet_face_gap_m: 0            # mechanical stop at the magnet faces [m] (< operating_gap_m)
  rk4_substeps: 4                 # RK4 sub-steps per tick of the simulator [-]

actuator:                # power stage between the command and the coils (all four)
  kind: voltage          # voltage: the command is the coil voltage | current_amplifier
  # with kind: current_amplifier (as the paper drives its coils; the command is then the
  # amplifier input [V]), also:
  # transconductance_a_per_v: 0.1   # G, commanded current per input volt [A/V]
  # bandwidth_rad_s: 2000           # closed current-loop bandwidth [rad/s]
  # current_limit_a: 3.0            # output current limit [A]
  # supply_voltage_v: 30            # compliance voltage across the coil [V]

limits:
  voltage_min_v: -30     # lowest coil voltage [V] (<= 0)
  voltage_max_v: 30      # highest coil voltage [V]; the equilibrium needs R I = 3.07 V
  current_max_a: 3.0     # the guard keeps every coil current below this [A]

guard:                   # plant-local guard (no network involved)
  hold_ticks: 50               # consecutive deadline misses (voltage held) before the guard lands the plate
  supervisor_timeout_s: 1.0    # levitating with no supervisor heartbeat for this long: land [s]
  lockstep_timeout_s: 0.05     # lockstep mode: longest wall-clock wait for the commands of a tick [s]
  landing_rate_m_s: 0.005      # reference ramp towards the supports while landing [m/s]
  landed_tolerance_m: 2.0e-5   # within this distance of support_gap_m a corner counts as landed [m]
  landing_overshoot_m: 2.0e-4  # landing target beyond support_gap_m, so the body is pressed onto its support [m]
  landed_confirm_ticks: 100   # ticks resting on the support before the coils are de-energised [ticks]
  fallback_controller: ../controllers/plate_pid.yaml   # decentralised PID, one loop per magnet (relative to this file)

reference:
  rate_m_s: 0.004        # default ramp rate of the gap references [m/s] (0: jump)

channels: [magnet1, magnet2, magnet3, magnet4]   # quadrants I (+x,+y), II (-x,+y), III (-x,-y), IV (+x,-y)
