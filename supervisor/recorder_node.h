// maglev-recorder: a rig's recording in a process of its own.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "supervisor/recorder.h"
#include "supervisor/trace_watermark.h"
#include "transport/dds_reader.h"
#include "transport/dds_writer.h"
#include "transport/participant.h"
#include "transport/wire_types.h"

namespace maglev::supervisor {

struct RecorderNodeOptions {
  RecorderOptions recording;     ///< directory, rig, software, the supervisor config as metadata
  double status_period_s = 0.2;  ///< recorder/status heartbeat period [s]
  std::string origin;            ///< RecorderStatus.origin, "host:pid"
  std::int64_t started_wall_ns = 0;
};

/// The rig's recorder as a process of its own. It reads every recorded topic with the same
/// readers and QoS as the supervisor's in-process recorder and feeds a Recorder; it follows
/// the supervisor's recorder/control (a control_seq higher than the last applied wins) and
/// publishes recorder/status on every change and every status_period_s. It records from its
/// start, so one started by hand on a rig without a supervisor records; the first control it
/// applies only says whether to record, never "new file", so a supervisor (re)starting while it
/// records joins the current file. Nothing that happens to the supervisor stops it: a
/// supervisor crash, and what the plant's guard does after it, are in the file. A failed write
/// (full disk) abandons the file, counts in RecorderStatus.failures and waits for the next
/// control that asks to record.
class RecorderNode {
 public:
  RecorderNode(RecorderNodeOptions options, const transport::ParticipantConfig& participant);
  ~RecorderNode();
  RecorderNode(const RecorderNode&) = delete;
  RecorderNode& operator=(const RecorderNode&) = delete;

  /// Stops the readers, closes the file and publishes a last status that names it as failed
  /// ("maglev-recorder stopped"): a supervisor that still wants a recording must hear that
  /// the rig is no longer recorded. Returns the closed file's summary. Idempotent.
  RecordingSummary shutdown();

 private:
  void open_readers();
  void on_control(const msg::RecorderControl& control);
  void on_failure(const std::string& path, const std::string& error);
  void publish_status();  // callers hold mutex_
  void status_loop();

  RecorderNodeOptions options_;
  std::unique_ptr<transport::Participant> participant_;
  Recorder recorder_;

  std::mutex mutex_;  // guards everything below, and the order of status messages
  std::uint64_t heartbeat_ = 0;
  std::uint64_t applied_control_seq_ = 0;
  std::uint64_t failures_ = 0;
  std::string failed_path_, error_;
  bool shut_down_ = false;
  RecordingSummary last_summary_;

  // Failures reported by the recording thread; it must not wait for mutex_ (on_control holds
  // it while start() waits for that thread), so they are handed to the status thread.
  std::mutex failures_mutex_;
  std::vector<std::pair<std::string, std::string>> pending_failures_;

  std::unique_ptr<transport::Writer<msg::RecorderStatusPubSubType>> status_writer_;
  std::unique_ptr<transport::Reader<msg::RecorderControlPubSubType>> control_reader_;
  TraceWatermark trace_watermark_;  ///< before the readers: their callbacks feed it
  std::unique_ptr<transport::Reader<msg::PlantTracePubSubType>> plant_trace_reader_;
  std::unique_ptr<transport::Reader<msg::LoopStatsPubSubType>> plant_stats_reader_;
  std::unique_ptr<transport::Reader<msg::PlantInfoPubSubType>> plant_info_reader_;
  std::unique_ptr<transport::Reader<msg::ControllerInfoPubSubType>> controller_info_reader_;
  std::unique_ptr<transport::Reader<msg::ControllerStatusPubSubType>> status_reader_;
  std::unique_ptr<transport::Reader<msg::ControllerTracePubSubType>> controller_trace_reader_;
  std::unique_ptr<transport::Reader<msg::SupervisorDirectivePubSubType>> directive_reader_;
  std::unique_ptr<transport::Reader<msg::SupervisorStatePubSubType>> state_reader_;
  std::unique_ptr<transport::Reader<msg::SupervisorEventPubSubType>> event_reader_;
  std::unique_ptr<transport::Reader<msg::SupervisorRequestPubSubType>> request_reader_;

  std::mutex wake_mutex_;
  std::condition_variable wake_;
  bool stop_status_ = false;
  bool status_due_ = false;
  std::thread status_thread_;
};

}  // namespace maglev::supervisor
