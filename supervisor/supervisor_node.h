// The supervisor process: the state machine and the recorder wired to a rig's topics.
#pragma once

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "supervisor/config.h"
#include "supervisor/recorder.h"
#include "supervisor/recorder_link.h"
#include "supervisor/state_machine.h"
#include "supervisor/trace_watermark.h"
#include "transport/dds_reader.h"
#include "transport/dds_writer.h"
#include "transport/participant.h"
#include "transport/wire_types.h"

namespace maglev::supervisor {

/// Owns the DDS entities of the supervisor and feeds every input to the StateMachine
/// (under one mutex: this process is not real time, and one lock keeps the order of
/// directives and events identical to the order of the inputs that caused them) and to
/// the Recorder. Publishes what the machine outputs, the SupervisorState heartbeat at the
/// configured period and on every change, and calls on_timer every 10 ms from its own
/// thread. Construction starts recording and publishing; shutdown() lands a levitating
/// rig first, then closes the recording. With `recorder: process` there is no Recorder here:
/// the node tells maglev-recorder what to record (recorder/control) and feeds what its
/// recorder/status says to the machine through a RecorderLink; shutdown() leaves that recorder
/// recording (it records what the rig does after the supervisor is gone).
class SupervisorNode {
 public:
  SupervisorNode(SupervisorConfig config, const transport::ParticipantConfig& participant,
                 std::string software_version);
  ~SupervisorNode();
  SupervisorNode(const SupervisorNode&) = delete;
  SupervisorNode& operator=(const SupervisorNode&) = delete;

  /// Lands if levitating (waiting up to `land_timeout_s` for the plant to report landed),
  /// de-energises an armed plant, stops the timer and the readers, and closes the
  /// recording. Returns the path of the last recording (empty if none). Idempotent.
  std::string shutdown(double land_timeout_s = 5.0);

 private:
  // Construction, in this order: the writers (and the initial directive and state), then
  // the readers, whose callbacks may publish at once.
  void open_writers();
  void open_plant_readers();
  void open_controller_readers();
  void open_request_reader();
  void open_recorder_link();  // recorder: process

  /// Runs `input(machine_)` under mutex_ and publishes what it produced: every input of
  /// the machine goes through here, so directives and events keep the inputs' order.
  template <class Input>
  void step_machine(Input&& input);
  void publish(Outputs outputs);  // callers hold mutex_
  void publish_state();           // callers hold mutex_
  void handle_recording(Outputs::Recording action);
  /// The file being recorded (by either placement), empty if none.
  std::string recording_path() const;
  template <class PubSubType>
  void record(RecordedTopic topic, const typename PubSubType::type& message, std::int64_t log_ns,
              std::int64_t publish_ns) {
    if (recorder_) recorder_->record<PubSubType>(topic, message, log_ns, publish_ns);
  }
  // recorder: process (callers hold mutex_).
  void publish_recorder_control(const msg::RecorderControl& control);
  void write_recorder_controls();  // callers do not hold mutex_
  void apply_recorder_changes(const std::vector<RecorderLink::Change>& changes,
                              std::int64_t now_wall_ns);
  void timer_loop();

  // Shutdown, in this order.
  void bring_to_rest(double land_timeout_s);
  void stop_timer();
  void close_dds();

  struct RecordingFailure {
    std::string path, error;
  };
  std::vector<RecordingFailure> take_recording_failures();

  SupervisorConfig config_;
  std::mutex failures_mutex_;  // guards recording_failures_ (filled on the recording thread)
  std::vector<RecordingFailure> recording_failures_;
  std::unique_ptr<Recorder> recorder_;  // recorder: supervisor
  std::mutex mutex_;  // guards machine_, heartbeat_, recorder_link_, the writers' order
  StateMachine machine_;
  RecorderLink recorder_link_;  // recorder: process
  std::vector<msg::RecorderControl> pending_controls_;
  std::uint64_t heartbeat_ = 0;
  std::int64_t last_state_wall_ns_ = 0;
  std::string last_recording_path_;

  std::unique_ptr<transport::Participant> participant_;
  std::unique_ptr<transport::Writer<msg::SupervisorDirectivePubSubType>> directive_writer_;
  std::unique_ptr<transport::Writer<msg::SupervisorStatePubSubType>> state_writer_;
  std::unique_ptr<transport::Writer<msg::SupervisorEventPubSubType>> event_writer_;
  TraceWatermark trace_watermark_;  ///< before the readers: their callbacks feed it
  std::unique_ptr<transport::Reader<msg::PlantTracePubSubType>> plant_trace_reader_;
  std::unique_ptr<transport::Reader<msg::LoopStatsPubSubType>> plant_stats_reader_;
  std::unique_ptr<transport::Reader<msg::PlantInfoPubSubType>> plant_info_reader_;
  std::unique_ptr<transport::Reader<msg::ControllerInfoPubSubType>> controller_info_reader_;
  std::unique_ptr<transport::Reader<msg::ControllerStatusPubSubType>> status_reader_;
  std::unique_ptr<transport::Reader<msg::ControllerTracePubSubType>> controller_trace_reader_;
  std::unique_ptr<transport::Reader<msg::SupervisorRequestPubSubType>> request_reader_;
  std::unique_ptr<transport::Writer<msg::RecorderControlPubSubType>> recorder_control_writer_;
  std::unique_ptr<transport::Reader<msg::RecorderStatusPubSubType>> recorder_status_reader_;

  std::atomic<bool> stop_timer_{false};
  std::mutex timer_mutex_;
  std::condition_variable timer_wake_;
  std::thread timer_;
  bool shut_down_ = false;
};

}  // namespace maglev::supervisor
