# Rig: thin 800 x 600 x 0.24 mm steel plate on five electromagnet units (paper 003).
# Units are SI throughout; each key's unit is in its name or comment. Values the paper does not
# give (unit pole area, iron offset, coil resistance, permanent-magnet law) are the documented
# assumptions of core/flexible_plate/README.md. Loaded by config::load_rig(); unknown keys are errors.

rig:
  name: flexible_plate
  model: flexible_plate  # five channels, one gap sensor and coil pair per unit

sample_period_s: 1.0e-4

flexible_plate:
  plate:                       # galvanised SS400 sheet (paper 003 section 4; steel constants: seeds README)
    length_x_m: 0.8
    width_y_m: 0.6
    thickness_m: 0.24e-3
    youngs_modulus_pa: 206.0e9
    poisson_ratio: 0.3
    density_kg_m3: 7850
    gravity_m_s2: 9.8
    grid_spacing_m: 0.01       # FDM grid: 81 x 61 = 4941 nodes (must divide both sides)
  unit:                        # one U-core unit: two series coils of 1005 turns (paper); the rest assumed
    turns_per_coil: 1005
    pole_area_m2: 1.0e-4       # assumed: 1 cm^2 per pole
    gap_offset_m: 1.0e-4       # assumed iron reluctance as an equivalent gap
    coil_resistance_ohm: 14    # assumed: 2 x 80 m of 0.5 mm copper
    operating_gap_m: 5.0e-3    # the paper's controlled gap
  unit_positions_m: [[0.400, 0.300], [0.150, 0.120], [0.650, 0.120], [0.150, 0.480], [0.650, 0.480]]  # No. 1 (centre) ... No. 5
  landing_gap_m: 8.0e-3        # landing stops under each unit
  magnet_face_gap_m: 0
  permanent_magnets_m: []      # [[x, y], ...]: none in this configuration (the layout optimiser places them)
  permanent_magnet_gap_m: 0.05
  permanent_magnet_law:        # assumed fitted law F0 / (1 + g/g0)^n, neighbour factor 1 + a exp(-d/d0)
    contact_force_n: 1.5
    decay_length_m: 0.03
    exponent: 4
    interaction_gain: 0.3
    interaction_length_m: 0.04
  mode_count: 12               # fixed-interface elastic modes kept (Craig-Bampton)
  modal_damping_ratio: 0.02
  rk4_substeps: 1              # minimum; raised automatically for RK4 stability

actuator:                      # current amplifiers per unit (the paper drives the coils by current)
  kind: current_amplifier
  transconductance_a_per_v: 0.1   # G [A/V]
  bandwidth_rad_s: 1500           # current-loop bandwidth [rad/s]
  current_limit_a: 2.0            # [A]
  supply_voltage_v: 30            # [V]

limits:
  voltage_min_v: -20     # amplifier input range [V] (x G = +-2 A)
  voltage_max_v: 20
  current_max_a: 2.0

guard:
  hold_ticks: 50
  supervisor_timeout_s: 1.0
  lockstep_timeout_s: 0.05
  landing_rate_m_s: 0.005
  landed_tolerance_m: 2.0e-5
  landing_overshoot_m: 2.0e-4  # landing target beyond support_gap_m, so the body is pressed onto its support [m]
  landed_confirm_ticks: 100   # ticks resting on the support before the coils are de-energised [ticks]
  fallback_controller: ../controllers/flexible_plate_pid.yaml

reference:
  rate_m_s: 0.004

channels: [unit1, unit2, unit3, unit4, unit5]
