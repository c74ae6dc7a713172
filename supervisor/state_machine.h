// The supervisor's safety state machine: pure logic over wire messages, no DDS.
#pragma once

#include <algorithm>
#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "supervisor/config.h"
#include "supervisor/controller_liveness.h"
#include "supervisor/held_condition.h"
#include "supervisor/plant_seq_estimate.h"
#include "transport/wire_types.h"

namespace maglev::supervisor {

/// What one step of the state machine asks the process to publish.
struct Outputs {
  enum class Recording { kNone, kStart, kStop };
  std::optional<msg::SupervisorDirective> directive;  ///< set when the directive changed
  std::vector<msg::SupervisorEvent> events;
  bool state_changed = false;  ///< publish SupervisorState now, not just on the heartbeat
  Recording recording = Recording::kNone;
};

/// The rig's safety logic: IDLE → ARMED → LEVITATING → (TRIPPED → LANDING → IDLE), ESTOP
/// from anywhere, with latched trips. It is a plain object fed with every input the
/// supervisor process receives (requests, each plant sample of plant/trace, LoopStats,
/// PlantInfo, ControllerStatus with its receipt time) and with the passage of wall time
/// (on_timer), and it answers with Outputs to publish. Keeping DDS out makes every rule
/// testable with synthetic inputs and makes the process a thin wiring of topics to these
/// calls. It is not thread-safe: the process serialises calls with one mutex (the
/// supervisor is not real time; the 10 kHz loop never waits for it).
///
/// Time: durations of physical conditions (gap band, over-current, saturation) are
/// measured in plant time (PlantSample.t_ns); liveness timeouts (controller lost, plant
/// stale) in the caller's wall clock `now_wall_ns`.
///
/// directive_seq starts at `first_directive_seq` and increments on every change. The
/// plant applies a directive only if its seq is larger than the last one it applied, so
/// the process seeds it from the wall clock: a restarted supervisor must not start
/// below what the plant already saw.
class StateMachine {
 public:
  explicit StateMachine(SupervisorConfig config, std::uint64_t first_directive_seq = 1);

  /// `requester_role`: with DDS Security, the role of the identity that wrote the request
  /// (roles.h), checked against the role table before anything else; empty without Security,
  /// where every request is judged on the rig's state alone.
  void on_request(const msg::SupervisorRequest& request, std::int64_t now_wall_ns,
                  const std::string& requester_role = {});
  /// One message of plant/trace: every sample in it is evaluated, in order.
  void on_plant_trace(const msg::PlantTrace& trace, std::int64_t now_wall_ns);
  void on_plant_sample(const msg::PlantSample& sample, std::int64_t now_wall_ns);
  void on_plant_info(const msg::PlantInfo& info, std::int64_t now_wall_ns);
  /// `refused_who`: the participant of stats.last_refused_origin as the process can name it
  /// (e.g. "'rogue' 01.0f.…"); `refused_is_this_supervisor`: that participant is this process.
  void on_loop_stats(const msg::LoopStats& stats, std::int64_t now_wall_ns,
                     const std::string& refused_who = {}, bool refused_is_this_supervisor = false);
  void on_controller_status(const msg::ControllerStatus& status, std::int64_t now_wall_ns);
  void on_timer(std::int64_t now_wall_ns);
  /// The recorder opened `path`: the experiment is recorded from now on.
  void on_recording_started(const std::string& path, std::int64_t now_wall_ns);
  /// The recording was closed on request.
  void on_recording_stopped(std::int64_t now_wall_ns);
  /// The recording stopped on an error (`error`, e.g. "No space left on device"): an event,
  /// latched in SupervisorState.recording_error until RESET, and with recording_required a
  /// "recording failed" trip, which lands the rig.
  void on_recording_failed(const std::string& path, const std::string& error,
                           std::int64_t now_wall_ns);
  /// Everything produced since the last call.
  Outputs take_outputs();

  std::uint32_t state() const { return state_; }
  const msg::SupervisorDirective& directive() const { return directive_; }
  const std::vector<msg::Trip>& latched_trips() const { return trips_; }
  bool recording() const { return recording_; }
  const std::string& recording_error() const { return recording_error_; }
  std::uint64_t last_plant_seq() const { return last_plant_seq_; }
  /// The heartbeat/state message as of now.
  msg::SupervisorState state_message(std::uint64_t heartbeat,
                                     const std::string& recording_path) const;

 private:
  struct PlantView {  // the parts of PlantInfo the rules need
    bool known = false;
    std::uint32_t channel_count = 1;
    double operating_gap_m = 0.0;
    double gap_min_m = 0.0;
    double gap_max_m = 0.0;
    double current_max_a = 0.0;
  };

  // Requests.
  void arm(const msg::SupervisorRequest& r, std::int64_t now);
  void levitate(const msg::SupervisorRequest& r, std::int64_t now);
  void land(const msg::SupervisorRequest& r);
  void estop(const msg::SupervisorRequest& r);
  void reset(const msg::SupervisorRequest& r, std::int64_t now);
  void activate(const msg::SupervisorRequest& r, std::int64_t now);
  void step(const msg::SupervisorRequest& r);
  void disarm(const msg::SupervisorRequest& r);
  void accept(const msg::SupervisorRequest& r, const std::string& text);
  void reject(const msg::SupervisorRequest& r, const std::string& reason);

  // Trips.
  void check_sample_trips(const msg::PlantSample& s);
  void trip(std::uint32_t cause, const std::string& subject, const std::string& detail);
  /// Every input's first step: takes its time and notices when nothing, not even the 10 ms
  /// timer, ran for longer than the plant may stay silent (the process was stopped or starved).
  void advance_clock(std::int64_t now);
  bool can_fail_over(std::int64_t now) const;

  // Effects.
  void transition(std::uint32_t to, std::uint64_t request_id, const std::string& why);
  void begin_landing(std::uint64_t request_id, const std::string& why);
  void switch_to(const std::string& id, std::uint64_t request_id, const std::string& why,
                 bool urgent = false);
  void set_plant_mode(std::uint32_t mode);
  void set_reference(double target_m, double rate_m_s);
  void bump_directive();
  void refresh_live_keys(std::int64_t now);
  void emit(std::uint32_t kind, const std::string& text, const std::string& subject = {},
            std::uint64_t request_id = 0, std::uint32_t trip_cause = msg::TRIP_NONE);

  bool plant_fresh(std::int64_t now) const;
  bool plant_de_energised(std::int64_t now) const;
  double operating_gap_m() const;
  std::string active_id() const { return directive_.active_controller_id().to_string(); }

  SupervisorConfig config_;
  ControllerLiveness controllers_;
  std::uint32_t state_ = msg::SUPERVISOR_STATE_IDLE;
  msg::SupervisorDirective directive_;
  std::vector<msg::Trip> trips_;                             // latched, at most MAX_LATCHED_TRIPS
  std::set<std::pair<std::uint32_t, std::string>> tripped_;  // (cause, wire subject) since reset
  std::set<std::pair<std::string, std::string>> refused_duplicates_;  // (id, origin) announced
  Outputs out_;
  std::uint64_t event_seq_ = 0;
  std::int64_t now_wall_ns_ = 0;      // of the input being handled, for event stamps
  std::int64_t latest_input_ns_ = 0;  // the newest `now` of any input (the timer's every 10 ms)

  PlantView plant_;
  /// The plant's channel count once PlantInfo was heard, else 0 (not checked).
  std::uint32_t plant_channels() const { return plant_.known ? plant_.channel_count : 0; }
  std::optional<std::int64_t> plant_rx_wall_ns_;  // last plant/trace or plant/stats
  bool have_sample_ = false;
  std::uint64_t last_plant_seq_ = 0;
  PlantSeqEstimate plant_seq_;  // where the plant is now, for scheduling a switch
  std::uint32_t last_plant_mode_ = msg::PLANT_MODE_OFF;
  std::uint32_t last_flags_ = 0;
  double reference_target_m_ = 0.0;
  bool ramp_done_ = false;
  bool switch_pending_ = false;
  bool recording_ = false;
  std::string recording_error_;  // latched until reset

  // The plant's provenance refusals (LoopStats): the counts already reported, and when.
  struct RefusalReport {
    std::uint64_t reported = 0;
    std::int64_t last_event_ns = 0;
  };
  RefusalReport refused_commands_, refused_claims_, refused_directives_;
  void report_refusals(const msg::LoopStats& stats, const std::string& who, bool is_me);

  HeldCondition gap_out_of_band_;
  HeldCondition over_current_;
  HeldCondition saturated_;
};

}  // namespace maglev::supervisor
