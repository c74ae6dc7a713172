// The supervisor's YAML configuration: which rig it guards, how it levitates,
// and the thresholds of every trip. SI units throughout; the unit is in the key.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include "config/config_error.h"

namespace maglev::supervisor {

/// Thresholds of the latched trips. A trip fires when its condition holds for longer
/// than its duration, measured in plant time (PlantSample.t_ns) so that a lockstep
/// plant running faster than real time trips after the same simulated interval.
/// Timeouts of liveness (controller lost, plant stale) are wall time: they are about
/// processes and networks, not about the physics.
struct TripThresholds {
  double gap_band_m = 2e-3;              ///< |gap - reference| allowed [m]
  double gap_band_duration_s = 0.05;     ///< for longer than this [s]
  std::optional<double> over_current_a;  ///< |i| limit [A]; unset: PlantInfo.current_max_a
  double over_current_duration_s = 0.02;
  double saturation_duration_s = 0.2;      ///< SAMPLE_FLAG_CLAMPED for longer than this [s]
  double deadline_miss_rate = 0.01;        ///< misses per tick over the LoopStats window [1]
  double controller_lost_timeout_s = 0.5;  ///< no ControllerStatus for this long [s]
  double plant_stale_timeout_s = 0.5;      ///< no plant/trace or plant/stats for this long [s]
};

/// Where the rig's recording is written. kSupervisor: by a recording thread of the supervisor
/// process (one process fewer; a supervisor crash ends the recording, so whatever the plant's
/// guard does afterwards is not in it). kProcess: by `maglev-recorder`, a process of its own
/// that the supervisor tells when to record (recorder/control) and follows (recorder/status), so
/// a supervisor crash and the landing after it are in the recording.
enum class RecorderPlacement { kSupervisor, kProcess };

/// Everything config/supervisor/<rig>.yaml may say. Loaded once at start and
/// recorded verbatim (`source_text`) as the "supervisor_config" metadata of every
/// recording, so a recording names the thresholds it was guarded by.
struct SupervisorConfig {
  std::string rig = "ball";
  std::string recordings_dir = "recordings";
  /// An experiment that is not recorded did not happen: when true, ARM is refused while no
  /// recording runs, a stop-recording request is refused while ARMED or LEVITATING, and a
  /// recording that fails (full disk, write error) trips "recording failed", which lands the
  /// rig. When false a failure is an event and is latched in SupervisorState.recording_error,
  /// and the rig flies on unrecorded.
  bool recording_required = false;
  /// Besides the trace batches, every tick as a message of its own (plant/sample,
  /// controller/<id>/command, plant/scenario) for generic MCAP tools; false keeps files ~5x
  /// smaller and the batches alone (maglev-review reads those either way).
  bool record_every_tick = true;
  RecorderPlacement recorder = RecorderPlacement::kSupervisor;
  /// With `recorder: process`: no recorder/status for this long, once one was seen, counts as a
  /// failed recording (the recorder process died or hangs) [s].
  double recorder_lost_timeout_s = 1.0;
  std::optional<double> operating_gap_m;  ///< unset: PlantInfo.operating_gap_m [m]
  double reference_rate_m_s = 0.0;        ///< ramp rate of levitation and landing, 0 = jump [m/s]
  double step_rate_m_s = 0.0;             ///< ramp rate of a `step` request, 0 = a true step [m/s]
  std::uint64_t switch_lead_ticks = 20;   ///< a switch takes effect this many ticks ahead
  std::string default_controller;         ///< the controller ARM makes active
  std::optional<std::string> backup_controller;  ///< failover target on "controller lost"
  double heartbeat_period_s = 0.1;               ///< SupervisorState publication period [s]
  TripThresholds trips;
  std::string source_path;  ///< the file it came from (empty when built in code)
  std::string source_text;  ///< the file as read
  /// Not from the YAML: who runs this experiment and how it is tagged (`supervisor run
  /// --operator NAME --tag T`), recorded as the "experiment" metadata of every recording.
  std::map<std::string, std::string> experiment;
};

/// A configuration error; what() is "<file>:<line>: <key>: <problem>" — the same error,
/// and the same strict YAML reader, as the rig and controller files (config/).
using ConfigError = config::ConfigError;

/// Loads and validates a supervisor config file. Unknown keys are errors (a typo in a
/// trip threshold must not silently fall back to a default). Throws ConfigError.
SupervisorConfig load_supervisor_config(const std::string& path);
/// The same from text; `file_name` only labels the error messages.
SupervisorConfig parse_supervisor_config(const std::string& text, const std::string& file_name);

/// "supervisor" | "process" <-> RecorderPlacement; parse throws std::invalid_argument naming
/// the accepted values.
RecorderPlacement parse_recorder_placement(const std::string& text);
std::string_view recorder_placement_name(RecorderPlacement placement);

}  // namespace maglev::supervisor
