# Supervisor of the single-axis ball rig. SI units; the unit is in each key's name.
# Loaded by `supervisor run --config config/supervisor/ball.yaml`; unknown keys are errors.

rig: ball                      # DDS partition rig/<rig>; --rig overrides it
recordings_dir: recordings     # where <rig>-<UTC yyyymmddThhmmssZ>.mcap files go
recording_required: false      # true: no ARM without a recording, and a failed recording lands the rig
record_every_tick: true        # also each tick as its own message (Foxglove plots 10 kHz); false: ~5x smaller files
recorder: supervisor           # who writes the recording: supervisor (a thread of this process) or
                               # process (maglev-recorder, which also records a supervisor crash);
                               # `supervisor run --recorder` overrides it
recorder_lost_timeout_s: 1.0   # recorder: process: no recorder/status for this long is a failed recording [s]
operating_gap_m: 1.6e-3        # LEVITATE target; omit to use PlantInfo.operating_gap_m [m]
reference_rate_m_s: 0.004      # reference ramp rate for levitation and landing, 0 = jump [m/s]
step_rate_m_s: 0               # ramp rate of `ctl step`; 0 = a true step, as in the papers [m/s]
switch_lead_ticks: 1000        # a switch takes effect at newest plant seq + this [ticks]; 100 ms covers
                               # the directive's delivery, in real time and in lockstep
default_controller: servo      # made active by ARM (must be alive with shadow_ok)
# backup_controller: pd        # failover target when the active controller is lost (optional;
                               # without one, losing the active controller lands the rig)
heartbeat_period_s: 0.1        # SupervisorState period; keep well below the plant's supervisor_timeout [s]

trips:
  gap_band:
    band_m: 0.001              # |gap - reference| allowed once the reference ramp finished [m]
    duration_s: 0.05           # ... for longer than this [s, plant time]
  over_current:
    limit_a: 2.8               # |coil current| limit; omit to use PlantInfo.current_max_a [A]
    duration_s: 0.02           # [s, plant time]
  saturation:
    duration_s: 0.2            # applied voltage clamped (SAMPLE_FLAG_CLAMPED) for longer than this [s]
  deadline_miss:
    max_rate: 0.01             # deadline misses per tick over the LoopStats window [1]
  controller_lost:
    timeout_s: 0.5             # active controller's ControllerStatus older than this [s, wall]
  plant_stale:
    timeout_s: 0.5             # no plant/trace or plant/stats for this long while not IDLE [s, wall]
