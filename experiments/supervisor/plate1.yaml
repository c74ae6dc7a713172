# paper 001's 1 mm reference steps on plate1: config/supervisor/plate1.yaml with a 2 mm gap band (the
# shipped 1 mm band equals the step, which the experiment runner refuses as a certain trip).
# Supervisor of the plate1 rig. SI units; the unit is in each key's name.
# Loaded by `supervisor run --config config/supervisor/plate1.yaml`; unknown keys are errors.

rig: plate1                      # DDS partition rig/<rig>; --rig overrides it
recordings_dir: recordings     # where <rig>-<UTC yyyymmddThhmmssZ>.mcap files go
# operating_gap_m: omitted, so LEVITATE targets PlantInfo.operating_gap_m [m]
reference_rate_m_s: 0.004      # reference ramp rate for levitation and landing, 0 = jump [m/s]
step_rate_m_s: 0               # ramp rate of `ctl step`; 0 = a true step, as in the papers [m/s]
switch_lead_ticks: 1000        # a switch takes effect at newest plant seq + this [ticks]; 100 ms covers
                               # the directive's delivery, in real time and in lockstep
default_controller: plate_pid   # made active by ARM (must be alive with shadow_ok)
# backup_controller: (none)  # failover target when the active controller is lost (optional;
                               # without one, losing the active controller lands the rig)
heartbeat_period_s: 0.1        # SupervisorState period; keep well below the plant's supervisor_timeout [s]

trips:
  gap_band:
    band_m: 0.002              # |gap - reference| allowed [m]: 2 mm, so the 1 mm step of paper 001 does not trip
    duration_s: 0.05           # ... for longer than this [s, plant time]
  over_current:
    # limit_a: omitted, so PlantInfo.current_max_a is the limit [A]
    duration_s: 0.02           # [s, plant time]
  saturation:
    duration_s: 0.2            # applied voltage clamped (SAMPLE_FLAG_CLAMPED) for longer than this [s]
  deadline_miss:
    max_rate: 0.01             # deadline misses per tick over the LoopStats window [1]
  controller_lost:
    timeout_s: 0.5             # active controller's ControllerStatus older than this [s, wall]
  plant_stale:
    timeout_s: 0.5             # no plant/trace or plant/stats for this long while not IDLE [s, wall]
