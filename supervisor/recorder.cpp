#include "supervisor/recorder.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <optional>
#include <sstream>

#include "transport/loop_clock.h"
#include "transport/mcap/mcap_writer.h"
#include "transport/topics.h"

namespace maglev::supervisor {
namespace {

std::string utc_stamp(std::time_t t) {
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y%m%dT%H%M%SZ", &tm);
  return buffer;
}

std::uint64_t unsigned_ns(std::int64_t ns) { return ns < 0 ? 0 : static_cast<std::uint64_t>(ns); }

std::string number(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

}  // namespace

std::string_view recorded_topic_name(RecordedTopic topic) {
  using namespace transport::topics;
  constexpr std::array<std::string_view, kRecordedTopicCount> names = {
      kPlantTrace,          kControllerTrace, kControllerStatus, kPlantStats,       kPlantInfo,
      kSupervisorDirective, kSupervisorState, kSupervisorEvent,  kSupervisorRequest};
  return names[static_cast<std::size_t>(topic)];
}

std::string_view recorded_type_name(RecordedTopic topic) {
  constexpr std::array<std::string_view, kRecordedTopicCount> names = {
      "maglev::msg::PlantTrace",       "maglev::msg::ControllerTrace",
      "maglev::msg::ControllerStatus", "maglev::msg::LoopStats",
      "maglev::msg::PlantInfo",        "maglev::msg::SupervisorDirective",
      "maglev::msg::SupervisorState",  "maglev::msg::SupervisorEvent",
      "maglev::msg::SupervisorRequest"};
  return names[static_cast<std::size_t>(topic)];
}

/// One open MCAP file with its channels, per-channel sequence numbers and continuity
/// counters. Lives on the recording thread only.
class Recorder::File {
 public:
  File(const std::string& path, const RecorderOptions& options)
      : writer_(writer_options(options)), every_tick_(options.record_every_tick) {
    summary_.path = path;
    const auto dir = std::filesystem::path(path).parent_path();
    if (!dir.empty()) std::filesystem::create_directories(dir);
    writer_.open(path);
    for (std::size_t i = 0; i < kRecordedTopicCount; ++i) {
      const auto topic = static_cast<RecordedTopic>(i);
      const auto schema =
          writer_.add_schema(recorded_type_name(topic), "omgidl", std::string_view(msg::kIdlText));
      channels_[i] = writer_.add_channel(recorded_topic_name(topic), "cdr", schema);
    }
    const auto idl = std::string_view(msg::kIdlText);
    sample_schema_ = writer_.add_schema("maglev::msg::PlantSample", "omgidl", idl);
    command_schema_ = writer_.add_schema("maglev::msg::VoltageCommand", "omgidl", idl);
    scenario_schema_ = writer_.add_schema("maglev::msg::ScenarioSample", "omgidl", idl);
    sample_channel_ = writer_.add_channel(kPerTickSampleTopic, "cdr", sample_schema_);
    writer_.write_metadata("software", {{"name", options.software_name},
                                        {"version", options.software_version},
                                        {"library", mcap::Writer::default_library()}});
    writer_.write_metadata("supervisor_config", {{"path", options.supervisor_config_path},
                                                 {"yaml", options.supervisor_config_text}});
    if (!options.experiment.empty()) writer_.write_metadata("experiment", options.experiment);
  }

  void write(const Item& item) {
    const auto index = static_cast<std::size_t>(item.topic);
    if (item.topic == RecordedTopic::kPlantTrace) {
      summary_.plant.observe_batch(item.dropped_before);
      for (const auto seq : item.plant_seqs) summary_.plant.observe(seq);
    } else if (item.topic == RecordedTopic::kControllerTrace) {
      summary_.controller_dropped_before += item.dropped_before;
    }
    if (!item.rig.empty()) write_rig(item.rig);
    writer_.write_message(channels_[index], ++sequences_[index], unsigned_ns(item.log_ns),
                          unsigned_ns(item.publish_ns), item.bytes);
    ++summary_.messages;
    if (!every_tick_) return;
    if (item.topic == RecordedTopic::kPlantTrace) {
      write_ticks_of_plant_trace(item);
    } else if (item.topic == RecordedTopic::kControllerTrace) {
      write_ticks_of_controller_trace(item.bytes, item.publish_ns);
    }
  }

  /// Each controller's record once per file, again only if it changed (a restarted process).
  void write_controllers(
      const std::map<std::string, std::map<std::string, std::string>>& controllers) {
    for (const auto& [name, record] : controllers) {
      const auto it = controllers_written_.find(name);
      if (it != controllers_written_.end() && it->second == record) continue;
      writer_.write_metadata(name, record);
      controllers_written_[name] = record;
      const std::string id = name.substr(name.find('/') + 1);
      controller_ids_[transport::controller_key(id)] = id;
    }
  }

  void write_rig(const std::map<std::string, std::string>& rig) {
    if (rig_written_) return;
    writer_.write_metadata("rig", rig);
    rig_written_ = true;
  }

  RecordingSummary close(std::uint64_t queue_dropped, const std::string& rig_name) {
    summary_.queue_dropped = queue_dropped;
    if (!rig_written_) write_rig({{"rig", rig_name}, {"plant_info", "not received"}});
    const auto& p = summary_.plant;
    const auto first = p.first() ? std::to_string(*p.first()) : std::string("none");
    const auto last = p.first() ? std::to_string(p.last()) : std::string("none");
    writer_.write_metadata(
        "recording_summary",
        {{"first_plant_seq", first},
         {"last_plant_seq", last},
         {"plant_samples", std::to_string(p.samples())},
         {"plant_seq_gaps", std::to_string(p.gaps())},
         {"plant_samples_missing", std::to_string(p.missing())},
         {"plant_dropped_before", std::to_string(p.dropped_before())},
         {"controller_dropped_before", std::to_string(summary_.controller_dropped_before)},
         {"recorder_queue_dropped", std::to_string(queue_dropped)},
         {"messages", std::to_string(summary_.messages)}});
    writer_.close();
    return summary_;
  }

  void flush_if_due() { writer_.flush_if_due(); }
  const std::string& path() const { return summary_.path; }

 private:
  static mcap::WriterOptions writer_options(const RecorderOptions& options) {
    mcap::WriterOptions w;
    w.chunk_max_age_ns = static_cast<std::uint64_t>(std::max(options.max_unflushed_s, 0.0) * 1e9);
    return w;
  }

  /// Every tick of a plant/trace batch as its own plant/sample message, and plant/scenario
  /// when the rig runs a scenario. Log time is plant time, anchored at the wall time of tick 0
  /// as the first batch of this file (or of a restarted plant) dates it: exactly one sample
  /// period apart in every mode. Publish time is the wall time the plant published the batch.
  void write_ticks_of_plant_trace(const Item& item) {
    if (!transport::deserialize_cdr<msg::PlantTracePubSubType>(item.bytes.data(), item.bytes.size(),
                                                               plant_trace_)) {
      ++undecodable_batches_;
      return;
    }
    const auto& samples = plant_trace_.samples();
    if (samples.empty()) return;
    const msg::PlantSample& last = samples.back();
    const std::int64_t wall_ns = item.publish_ns > 0 ? item.publish_ns : item.log_ns;
    if (!epoch_ns_ || last.seq() < last_tick_seq_) epoch_ns_ = wall_ns - last.t_ns();
    if (last.seq() > 0) period_ns_ = last.t_ns() / static_cast<std::int64_t>(last.seq());
    last_tick_seq_ = last.seq();
    const auto& scenario = plant_trace_.scenario();
    if (!scenario.empty() && scenario_channel_ == 0) {
      scenario_channel_ = writer_.add_channel(kPerTickScenarioTopic, "cdr", scenario_schema_);
    }
    for (std::size_t i = 0; i < samples.size(); ++i) {
      const msg::PlantSample& s = samples[i];
      // The message sequence is the tick (modulo 2^32: 119 h at 10 kHz).
      const auto tick = static_cast<std::uint32_t>(s.seq());
      const auto log_ns = unsigned_ns(*epoch_ns_ + s.t_ns());
      transport::serialize_cdr<msg::PlantSamplePubSubType>(s, tick_bytes_);
      writer_.write_message(sample_channel_, tick, log_ns, unsigned_ns(wall_ns), tick_bytes_);
      ++summary_.messages;
      if (i < scenario.size()) {
        transport::serialize_cdr<msg::ScenarioSamplePubSubType>(scenario[i], tick_bytes_);
        writer_.write_message(scenario_channel_, tick, log_ns, unsigned_ns(wall_ns), tick_bytes_);
        ++summary_.messages;
      }
    }
    // Commands that came before the plant's first batch dated the ticks.
    for (const auto& [publish_ns, bytes] : pending_commands_) {
      write_ticks_of_controller_trace(bytes, publish_ns);
    }
    pending_commands_.clear();
  }

  /// Every command of a controller/trace batch as its own controller/<id>/command message, at
  /// the log time of the sample it answers, with the tick as its sequence.
  void write_ticks_of_controller_trace(const std::vector<std::uint8_t>& bytes,
                                       std::int64_t publish_ns) {
    if (!epoch_ns_ || period_ns_ <= 0) {
      // Held until the first plant batch; a plant that never sends one leaves them in the
      // batches alone.
      if (pending_commands_.size() < kMaxPendingCommandBatches) {
        pending_commands_.emplace_back(publish_ns, bytes);
      }
      return;
    }
    if (!transport::deserialize_cdr<msg::ControllerTracePubSubType>(bytes.data(), bytes.size(),
                                                                    controller_trace_)) {
      ++undecodable_batches_;
      return;
    }
    for (const msg::VoltageCommand& c : controller_trace_.commands()) {
      const std::uint16_t channel = command_channel(c.controller_key());
      const auto log_ns =
          unsigned_ns(*epoch_ns_ + static_cast<std::int64_t>(c.sample_seq()) * period_ns_);
      transport::serialize_cdr<msg::VoltageCommandPubSubType>(c, tick_bytes_);
      writer_.write_message(channel, static_cast<std::uint32_t>(c.sample_seq()), log_ns,
                            unsigned_ns(publish_ns), tick_bytes_);
      ++summary_.messages;
    }
  }

  /// controller/<id>/command, made on first use; controller/key-<hex>/command for a key whose
  /// controller/info never came.
  std::uint16_t command_channel(std::uint32_t key) {
    if (const auto it = command_channels_.find(key); it != command_channels_.end()) {
      return it->second;
    }
    std::string name;
    if (const auto id = controller_ids_.find(key); id != controller_ids_.end()) {
      name = id->second;
    } else {
      char hex[16];
      std::snprintf(hex, sizeof hex, "key-%08x", key);
      name = hex;
    }
    const auto channel =
        writer_.add_channel("controller/" + name + "/command", "cdr", command_schema_);
    command_channels_[key] = channel;
    return channel;
  }

  static constexpr std::size_t kMaxPendingCommandBatches = 256;

  mcap::Writer writer_;
  bool every_tick_ = true;
  std::array<std::uint16_t, kRecordedTopicCount> channels_{};
  std::uint16_t sample_schema_ = 0, command_schema_ = 0, scenario_schema_ = 0;
  std::uint16_t sample_channel_ = 0, scenario_channel_ = 0;
  std::map<std::uint32_t, std::uint16_t> command_channels_;
  std::map<std::uint32_t, std::string> controller_ids_;
  std::optional<std::int64_t> epoch_ns_;  ///< wall time of tick 0 [ns]
  std::int64_t period_ns_ = 0;            ///< the plant's sample period [ns]
  std::uint64_t last_tick_seq_ = 0;
  std::vector<std::pair<std::int64_t, std::vector<std::uint8_t>>> pending_commands_;
  std::uint64_t undecodable_batches_ = 0;
  // Kept across batches so their buffers are reused: the recording path allocates nothing.
  msg::PlantTrace plant_trace_;
  msg::ControllerTrace controller_trace_;
  std::vector<std::uint8_t> tick_bytes_;
  std::array<std::uint32_t, kRecordedTopicCount> sequences_{};
  RecordingSummary summary_;
  bool rig_written_ = false;
  std::map<std::string, std::map<std::string, std::string>> controllers_written_;
};

Recorder::Recorder(RecorderOptions options) : options_(std::move(options)) {
  thread_ = std::thread([this] { run(); });
}

Recorder::~Recorder() {
  try {
    stop();
  } catch (const std::exception& e) {
    spdlog::error("recorder: closing at exit failed: {}", e.what());
  }
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

std::string Recorder::start() {
  const auto base = std::filesystem::path(options_.directory) /
                    (options_.rig + "-" + utc_stamp(std::time(nullptr)));
  std::string path = base.string() + ".mcap";
  for (int n = 1; std::filesystem::exists(path); ++n) {
    path = base.string() + "-" + std::to_string(n) + ".mcap";  // two starts in one second
  }
  return start(path);
}

std::string Recorder::start(const std::string& path) {
  Item item;
  item.kind = Item::Kind::kOpen;
  item.path = path;
  control(std::move(item));
  return path;
}

RecordingSummary Recorder::stop() {
  Item item;
  item.kind = Item::Kind::kClose;
  return control(std::move(item));
}

std::string Recorder::path() const {
  std::lock_guard lock(mutex_);
  return path_;
}

Recorder::Progress Recorder::progress() const {
  std::lock_guard lock(mutex_);
  return {written_since_open_.load(), dropped_since_open_};
}

void Recorder::record_plant_trace(const msg::PlantTrace& trace, std::int64_t log_ns,
                                  std::int64_t publish_ns) {
  auto item = message_item<msg::PlantTracePubSubType>(RecordedTopic::kPlantTrace, trace, log_ns,
                                                      publish_ns);
  item.dropped_before = trace.dropped_before();
  for (const auto& s : trace.samples()) item.plant_seqs.push_back(s.seq());
  enqueue(std::move(item));
}

void Recorder::record_controller_trace(const msg::ControllerTrace& trace, std::int64_t log_ns,
                                       std::int64_t publish_ns) {
  auto item = message_item<msg::ControllerTracePubSubType>(RecordedTopic::kControllerTrace, trace,
                                                           log_ns, publish_ns);
  item.dropped_before = trace.dropped_before();
  enqueue(std::move(item));
}

void Recorder::record_plant_info(const msg::PlantInfo& info, std::int64_t log_ns,
                                 std::int64_t publish_ns) {
  auto item =
      message_item<msg::PlantInfoPubSubType>(RecordedTopic::kPlantInfo, info, log_ns, publish_ns);
  std::string names;
  for (const auto& n : info.channel_names()) names += (names.empty() ? "" : ",") + n.to_string();
  item.rig = {{"rig", info.rig().to_string()},
              {"model", info.model().to_string()},
              {"mode", info.mode().to_string()},
              {"channel_count", std::to_string(info.channel_count())},
              {"channel_names", names},
              {"hold_ticks", std::to_string(info.hold_ticks())},
              {"sample_period_s", number(info.sample_period_s())},
              {"voltage_min_v", number(info.voltage_min_v())},
              {"voltage_max_v", number(info.voltage_max_v())},
              {"current_max_a", number(info.current_max_a())},
              {"gap_min_m", number(info.gap_min_m())},
              {"gap_max_m", number(info.gap_max_m())},
              {"operating_gap_m", number(info.operating_gap_m())},
              {"rig_yaml", info.rig_yaml().to_string()}};
  if (info.scenario_name().size() != 0) {
    item.rig["scenario"] = info.scenario_name().to_string();
    item.rig["scenario_yaml"] = info.scenario_yaml().to_string();
  }
  {
    std::lock_guard lock(mutex_);
    rig_metadata_ = item.rig;
    latest_plant_info_ = item;
  }
  enqueue(std::move(item));
}

void Recorder::record_controller_info(const msg::ControllerInfo& info) {
  const std::string name = "controller/" + info.controller_id().to_string();
  std::map<std::string, std::string> record{{"type", info.type().to_string()},
                                            {"description", info.description().to_string()},
                                            {"path", info.config_path().to_string()},
                                            {"yaml", info.config_yaml().to_string()}};
  {
    std::lock_guard lock(mutex_);
    controller_metadata_[name] = record;
    if (path_.empty()) return;  // not recording: the next file gets it at its open
    Item item;
    item.kind = Item::Kind::kMetadata;
    item.controllers[name] = std::move(record);
    queue_.push_back(std::move(item));
  }
  wake_.notify_one();
}

void Recorder::ItemQueue::push_back(Item&& item) {
  if (size_ == ring_.size()) {
    std::vector<Item> grown(std::max<std::size_t>(64, 2 * ring_.size()));
    for (std::size_t i = 0; i < size_; ++i) grown[i] = std::move(ring_[(head_ + i) % ring_.size()]);
    ring_ = std::move(grown);
    head_ = 0;
  }
  ring_[(head_ + size_) % ring_.size()] = std::move(item);
  ++size_;
}

Recorder::Item Recorder::ItemQueue::pop_front() {
  Item item = std::move(ring_[head_]);
  head_ = (head_ + 1) % ring_.size();
  --size_;
  return item;
}

Recorder::Item Recorder::take_spare() {
  std::lock_guard lock(mutex_);
  if (spares_.empty()) return Item{};
  Item item = std::move(spares_.back());
  spares_.pop_back();
  return item;
}

void Recorder::give_back(Item&& item) {
  std::lock_guard lock(mutex_);
  give_back_locked(std::move(item));
}

void Recorder::give_back_locked(Item&& item) {
  if (spares_.size() >= kMaxSpares) return;
  item.bytes.clear();
  item.plant_seqs.clear();
  item.dropped_before = 0;
  item.path.clear();
  item.rig.clear();
  item.controllers.clear();
  item.done.reset();
  item.kind = Item::Kind::kMessage;
  spares_.push_back(std::move(item));
}

void Recorder::enqueue(Item item) {
  {
    std::lock_guard lock(mutex_);
    if (path_.empty()) {  // not recording
      give_back_locked(std::move(item));
      return;
    }
    if (queued_messages_ >= options_.queue_capacity) {
      ++dropped_since_open_;
      give_back_locked(std::move(item));
      return;
    }
    ++queued_messages_;
    queue_.push_back(std::move(item));
  }
  wake_.notify_one();
}

RecordingSummary Recorder::control(Item item) {
  auto done = std::make_shared<std::promise<RecordingSummary>>();
  auto result = done->get_future();
  item.done = done;
  {
    std::lock_guard lock(mutex_);
    const bool opening = item.kind == Item::Kind::kOpen;
    if (opening) {
      path_ = item.path;  // messages enqueued from now on belong to the new file
      item.rig = rig_metadata_;
      item.controllers = controller_metadata_;
    } else {
      path_.clear();
    }
    queue_.push_back(std::move(item));
    if (opening && latest_plant_info_) {
      Item info = *latest_plant_info_;
      info.log_ns = transport::wall_clock_ns();  // when this file heard it; publish time stays
      ++queued_messages_;
      queue_.push_back(std::move(info));
    }
  }
  wake_.notify_one();
  return result.get();  // rethrows an open/close failure
}

void Recorder::abandon(std::unique_ptr<File>& file, const std::exception& error) {
  const std::string path = file->path();
  {
    std::lock_guard lock(mutex_);
    // New messages are not queued for a file that is gone (unless a start() already
    // named the next one).
    if (path_ == path) path_.clear();
  }
  spdlog::error(
      "recorder: {}; recording stopped (what reached {} is recoverable with "
      "`maglev-review recover`)",
      error.what(), path);
  file.reset();
  if (options_.on_failure) options_.on_failure(path, error.what());
}

void Recorder::run() {
  std::unique_ptr<File> file;
  const auto close_file = [&]() {
    RecordingSummary summary;
    if (!file) return summary;
    std::uint64_t dropped = 0;
    {
      std::lock_guard lock(mutex_);
      dropped = dropped_since_open_;
      dropped_since_open_ = 0;
    }
    summary = file->close(dropped, options_.rig);
    file.reset();
    spdlog::info("recorder: closed {} ({} messages, {} plant samples, {} gaps, {} dropped)",
                 summary.path, summary.messages, summary.plant.samples(), summary.plant.gaps(),
                 summary.plant.dropped_before() + summary.queue_dropped);
    return summary;
  };
  for (;;) {
    Item item;
    {
      std::unique_lock lock(mutex_);
      // Wake at least twice per max_unflushed_s so that an idle file's last chunk goes out.
      const auto ready = [&] { return stopping_ || !queue_.empty(); };
      if (options_.max_unflushed_s <= 0) {
        wake_.wait(lock, ready);
      } else if (!wake_.wait_for(lock, std::chrono::duration<double>(options_.max_unflushed_s / 2),
                                 ready)) {
        lock.unlock();
        try {
          if (file) file->flush_if_due();
        } catch (const std::exception& e) {
          abandon(file, e);
        }
        continue;
      }
      if (queue_.empty()) break;  // stopping and drained
      item = queue_.pop_front();
      if (item.kind == Item::Kind::kMessage) --queued_messages_;
    }
    try {
      switch (item.kind) {
        case Item::Kind::kMessage:
          if (file) {
            file->write(item);
            written_since_open_.fetch_add(1, std::memory_order_relaxed);
          }
          give_back(std::move(item));
          break;
        case Item::Kind::kOpen: {
          close_file();
          written_since_open_ = 0;
          file = std::make_unique<File>(item.path, options_);
          if (!item.rig.empty()) file->write_rig(item.rig);
          file->write_controllers(item.controllers);
          spdlog::info("recorder: recording to {}", item.path);
          item.done->set_value(RecordingSummary{item.path, {}, 0, 0, 0});
          break;
        }
        case Item::Kind::kClose:
          item.done->set_value(close_file());
          break;
        case Item::Kind::kMetadata:
          if (file) file->write_controllers(item.controllers);
          break;
      }
    } catch (const std::exception& e) {
      if (item.done) {
        spdlog::error("recorder: {}", e.what());
        file.reset();
        {
          std::lock_guard lock(mutex_);
          path_.clear();
        }
        item.done->set_exception(std::current_exception());
      } else {
        abandon(file, e);
      }
    }
  }
}

}  // namespace maglev::supervisor
