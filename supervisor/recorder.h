// Records a rig's experiment to MCAP on its own thread.
#pragma once

#include <array>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "supervisor/seq_continuity.h"
#include "transport/cdr.h"
#include "transport/wire_types.h"

namespace maglev::supervisor {

/// The channels of a recording: every topic except the two 10 kHz ones. plant/sample and
/// controller/command are recorded through their lossless twins plant/trace and
/// controller/trace, which carry every tick: an extra best-effort reader on the loop
/// topics would add a delivery to the plant's 10 kHz writer (load on the hard path) and
/// would record best-effort losses that the loop itself never suffered. The recorder then
/// writes every tick of the twins as its own message (kPerTickSampleTopic and the others).
enum class RecordedTopic : std::uint8_t {
  kPlantTrace,
  kControllerTrace,
  kControllerStatus,
  kPlantStats,
  kPlantInfo,
  kSupervisorDirective,
  kSupervisorState,
  kSupervisorEvent,
  kSupervisorRequest,
};
inline constexpr std::size_t kRecordedTopicCount = 9;

/// The per-tick channels the recorder derives from the trace batches, so that generic MCAP
/// tools (Foxglove, PlotJuggler) plot every tick: plant/sample (wire::PlantSample),
/// plant/scenario (wire::ScenarioSample, simulated rigs with a scenario) and
/// controller/<id>/command (wire::VoltageCommand), one message per tick each.
inline constexpr std::string_view kPerTickSampleTopic = "plant/sample";
inline constexpr std::string_view kPerTickScenarioTopic = "plant/scenario";

/// Topic name and IDL type name ("maglev::msg::<Type>") of a recorded channel.
std::string_view recorded_topic_name(RecordedTopic topic);
std::string_view recorded_type_name(RecordedTopic topic);

struct RecorderOptions {
  std::string directory = "recordings";
  std::string rig = "ball";
  /// Metadata "software": which program wrote the file, and its version.
  std::string software_name = "maglev-hil supervisor";
  std::string software_version = "unknown";
  std::string supervisor_config_path;
  std::string supervisor_config_text;
  /// Metadata "experiment" (operator, tags), when given.
  std::map<std::string, std::string> experiment;
  /// Each tick as a message of its own besides the batches (SupervisorConfig::record_every_tick).
  bool record_every_tick = true;
  /// Messages waiting to be written; beyond this new ones are dropped and counted
  /// (the DDS listener threads never wait for the disk).
  std::size_t queue_capacity = 8192;
  /// Longest wall-clock time a recorded message may wait in memory before it is in the file
  /// (flushed to the OS, so a crash of the supervisor loses at most this much) [s].
  double max_unflushed_s = 0.05;
  /// Called on the recording thread when the open file fails while writing (full disk, I/O
  /// error): the file is abandoned (what reached it stays recoverable) and nothing is
  /// recorded until the next start(). Failures of start() and stop() throw to their caller
  /// instead. Must not block on anything that may wait for the recorder.
  std::function<void(const std::string& path, const std::string& error)> on_failure;
};

/// Completeness of one recording file, written to it at close as "recording_summary".
struct RecordingSummary {
  std::string path;
  SeqContinuity plant;
  std::uint64_t controller_dropped_before = 0;
  std::uint64_t queue_dropped = 0;
  std::uint64_t messages = 0;
};

/// Writes one MCAP file per recording: schemas "maglev::msg::<Type>" in "omgidl" (the
/// IDL text), messages as CDR exactly as on the wire, log_time = receipt wall time,
/// publish_time = the writer's source timestamp, a sequence number per channel. Besides the
/// batches, each tick is written as its own message on the per-tick channels above, with
/// log_time = plant time (anchored at the wall time of tick 0) and sequence = the tick. The
/// MCAP writer is owned by a recording thread fed through a bounded queue, because the
/// callers are Fast DDS listener threads that must not wait on compression or disk:
/// the callers only serialise (microseconds) and enqueue; a full queue drops and counts.
/// The thread also follows plant seq continuity so the closing "recording_summary"
/// metadata states first/last seq, samples, gaps and drops. Metadata "software" and
/// "supervisor_config" are written at open, "rig" when PlantInfo is known, so a crashed
/// recording keeps them. Thread-safe.
class Recorder {
 public:
  explicit Recorder(RecorderOptions options);
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  /// Closes the current file (if any) and opens <dir>/<rig>-<UTC yyyymmddThhmmssZ>.mcap.
  /// Returns its path; throws std::runtime_error if it cannot be opened.
  std::string start();
  /// The same with an explicit path.
  std::string start(const std::string& path);
  /// Closes the current file after everything queued before this call is written.
  /// Returns its summary (empty path if nothing was open).
  RecordingSummary stop();

  std::string path() const;
  bool recording() const { return !path().empty(); }
  /// Of the current file: messages written to it, and messages dropped for it (queue full).
  struct Progress {
    std::uint64_t messages = 0, queue_dropped = 0;
  };
  Progress progress() const;

  template <class PubSubType>
  void record(RecordedTopic topic, const typename PubSubType::type& message,
              std::int64_t log_time_ns, std::int64_t publish_time_ns) {
    enqueue(message_item<PubSubType>(topic, message, log_time_ns, publish_time_ns));
  }
  void record_plant_trace(const msg::PlantTrace& trace, std::int64_t log_ns,
                          std::int64_t publish_ns);
  void record_controller_trace(const msg::ControllerTrace& trace, std::int64_t log_ns,
                               std::int64_t publish_ns);
  void record_plant_info(const msg::PlantInfo& info, std::int64_t log_ns, std::int64_t publish_ns);
  /// A controller process's controller/info: the metadata record "controller/<id>" (type,
  /// description, path, yaml) of this recording and of every later one.
  void record_controller_info(const msg::ControllerInfo& info);

 private:
  struct Item {
    enum class Kind { kMessage, kOpen, kClose, kMetadata } kind = Kind::kMessage;
    RecordedTopic topic = RecordedTopic::kPlantTrace;
    std::int64_t log_ns = 0;
    std::int64_t publish_ns = 0;
    std::vector<std::uint8_t> bytes;
    std::vector<std::uint64_t> plant_seqs;   // plant/trace: the samples' seqs
    std::uint64_t dropped_before = 0;        // plant/trace, controller/trace
    std::string path;                        // kOpen
    std::map<std::string, std::string> rig;  // plant/info (and kOpen once known): "rig" metadata
    /// kMetadata, and kOpen: the controllers' records known so far ("controller/<id>").
    std::map<std::string, std::map<std::string, std::string>> controllers;
    std::shared_ptr<std::promise<RecordingSummary>> done;  // kOpen, kClose
  };
  class File;

  /// An Item of `topic` carrying `message` serialised exactly as on the wire, in a spare
  /// item's buffers when there is one.
  template <class PubSubType>
  Item message_item(RecordedTopic topic, const typename PubSubType::type& message,
                    std::int64_t log_ns, std::int64_t publish_ns) {
    Item item = take_spare();
    item.topic = topic;
    item.log_ns = log_ns;
    item.publish_ns = publish_ns;
    transport::serialize_cdr<PubSubType>(message, item.bytes);
    return item;
  }
  /// A written message's item, emptied but with its buffers' capacity, for the next message:
  /// at a steady message rate the recording path then allocates nothing (tests/soak/README.md).
  Item take_spare();
  void give_back(Item&& item);
  void give_back_locked(Item&& item);
  void enqueue(Item item);
  RecordingSummary control(Item item);
  void run();
  /// After a write failure: drops the file, stops queuing for it, tells on_failure.
  void abandon(std::unique_ptr<File>& file, const std::exception& error);

  RecorderOptions options_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  /// FIFO of items as a ring over a vector that only grows: a std::deque allocates and frees a
  /// node every few items.
  class ItemQueue {
   public:
    bool empty() const { return size_ == 0; }
    void push_back(Item&& item);
    Item pop_front();

   private:
    std::vector<Item> ring_;
    std::size_t head_ = 0, size_ = 0;
  };
  ItemQueue queue_;
  std::vector<Item> spares_;  // under mutex_
  /// Enough for the steady state (a few tens of messages in flight); what a burst takes beyond
  /// is freed again, so a burst does not stay resident (a trace item holds up to ~50 KB: 1024
  /// spares kept ~50 MB, and the soak saw its step).
  static constexpr std::size_t kMaxSpares = 64;
  std::size_t queued_messages_ = 0;
  std::uint64_t dropped_since_open_ = 0;
  std::atomic<std::uint64_t> written_since_open_{0};
  bool stopping_ = false;
  std::string path_;
  std::map<std::string, std::string> rig_metadata_;
  /// The newest plant/info message. It is latched, published once: each file opened after it
  /// arrived starts with a copy, so every recording knows its rig (review, compare, Foxglove).
  std::optional<Item> latest_plant_info_;
  std::map<std::string, std::map<std::string, std::string>> controller_metadata_;  // mutex_
  std::thread thread_;
};

}  // namespace maglev::supervisor
