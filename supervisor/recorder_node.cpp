#include "supervisor/recorder_node.h"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <utility>

#include "transport/loop_clock.h"

namespace maglev::supervisor {
namespace {

using transport::QosRole;
namespace topics = transport::topics;

std::int64_t source_ns(const eprosima::fastdds::dds::SampleInfo& info) {
  return info.source_timestamp.to_ns();
}

std::string cut(const std::string& text) {
  return text.size() <= msg::MAX_TEXT_LENGTH ? text : text.substr(0, msg::MAX_TEXT_LENGTH);
}

RecorderOptions with_failure_callback(
    RecorderOptions options, std::function<void(const std::string&, const std::string&)> f) {
  options.on_failure = std::move(f);
  return options;
}

}  // namespace

RecorderNode::RecorderNode(RecorderNodeOptions options,
                           const transport::ParticipantConfig& participant)
    : options_(std::move(options)),
      participant_(std::make_unique<transport::Participant>(participant)),
      recorder_(with_failure_callback(
          options_.recording,
          [this](const std::string& path, const std::string& error) { on_failure(path, error); })) {
  status_writer_ = std::make_unique<transport::Writer<msg::RecorderStatusPubSubType>>(
      *participant_, topics::kRecorderStatus, QosRole::kLatched);
  {
    std::lock_guard lock(mutex_);
    try {
      recorder_.start();
    } catch (const std::exception& e) {
      spdlog::error("recording: {}", e.what());
      ++failures_;
      failed_path_.clear();
      error_ = e.what();
    }
  }
  // Readers once the file is open, so the latched topics (plant/info, the supervisor's state
  // and directive) are in it; the first status once the readers exist, so whoever waits for it
  // (a supervisor, a test) knows the recorder hears the rig.
  open_readers();
  control_reader_ = std::make_unique<transport::Reader<msg::RecorderControlPubSubType>>(
      *participant_, topics::kRecorderControl, QosRole::kLatched,
      [this](const msg::RecorderControl& m, const auto&) { on_control(m); });
  {
    std::lock_guard lock(mutex_);
    publish_status();
  }
  status_thread_ = std::thread([this] { status_loop(); });
  spdlog::info("maglev-recorder of rig '{}' up (domain {}), recording to {}", participant_->rig(),
               participant_->domain_id(), recorder_.path());
}

void RecorderNode::open_readers() {
  auto& p = *participant_;
  auto& r = recorder_;
  plant_trace_reader_ = std::make_unique<transport::Reader<msg::PlantTracePubSubType>>(
      p, topics::kPlantTrace, QosRole::kTrace,
      [&r, this](const msg::PlantTrace& m, const auto& info) {
        r.record_plant_trace(m, transport::wall_clock_ns(), source_ns(info));
        trace_watermark_.on_trace(source_ns(info));
      });
  plant_stats_reader_ = std::make_unique<transport::Reader<msg::LoopStatsPubSubType>>(
      p, topics::kPlantStats, QosRole::kStatus, [&r](const msg::LoopStats& m, const auto& info) {
        r.record<msg::LoopStatsPubSubType>(RecordedTopic::kPlantStats, m,
                                           transport::wall_clock_ns(), source_ns(info));
      });
  plant_info_reader_ = std::make_unique<transport::Reader<msg::PlantInfoPubSubType>>(
      p, topics::kPlantInfo, QosRole::kLatched, [&r](const msg::PlantInfo& m, const auto& info) {
        r.record_plant_info(m, transport::wall_clock_ns(), source_ns(info));
      });
  controller_info_reader_ = std::make_unique<transport::Reader<msg::ControllerInfoPubSubType>>(
      p, topics::kControllerInfo, QosRole::kLatched,
      [&r](const msg::ControllerInfo& m, const auto&) { r.record_controller_info(m); });
  status_reader_ = std::make_unique<transport::Reader<msg::ControllerStatusPubSubType>>(
      p, topics::kControllerStatus, QosRole::kStatus,
      [&r](const msg::ControllerStatus& m, const auto& info) {
        r.record<msg::ControllerStatusPubSubType>(RecordedTopic::kControllerStatus, m,
                                                  transport::wall_clock_ns(), source_ns(info));
      });
  controller_trace_reader_ = std::make_unique<transport::Reader<msg::ControllerTracePubSubType>>(
      p, topics::kControllerTrace, QosRole::kTrace,
      [&r](const msg::ControllerTrace& m, const auto& info) {
        r.record_controller_trace(m, transport::wall_clock_ns(), source_ns(info));
      });
  directive_reader_ = std::make_unique<transport::Reader<msg::SupervisorDirectivePubSubType>>(
      p, topics::kSupervisorDirective, QosRole::kLatched,
      [&r](const msg::SupervisorDirective& m, const auto& info) {
        r.record<msg::SupervisorDirectivePubSubType>(RecordedTopic::kSupervisorDirective, m,
                                                     transport::wall_clock_ns(), source_ns(info));
      });
  state_reader_ = std::make_unique<transport::Reader<msg::SupervisorStatePubSubType>>(
      p, topics::kSupervisorState, QosRole::kLatched,
      [&r](const msg::SupervisorState& m, const auto& info) {
        r.record<msg::SupervisorStatePubSubType>(RecordedTopic::kSupervisorState, m,
                                                 transport::wall_clock_ns(), source_ns(info));
      });
  event_reader_ = std::make_unique<transport::Reader<msg::SupervisorEventPubSubType>>(
      p, topics::kSupervisorEvent, QosRole::kEvent,
      [&r](const msg::SupervisorEvent& m, const auto& info) {
        r.record<msg::SupervisorEventPubSubType>(RecordedTopic::kSupervisorEvent, m,
                                                 transport::wall_clock_ns(), source_ns(info));
      });
  request_reader_ = std::make_unique<transport::Reader<msg::SupervisorRequestPubSubType>>(
      p, topics::kSupervisorRequest, QosRole::kRequest,
      [&r](const msg::SupervisorRequest& m, const auto& info) {
        r.record<msg::SupervisorRequestPubSubType>(RecordedTopic::kSupervisorRequest, m,
                                                   transport::wall_clock_ns(), source_ns(info));
      });
}

RecorderNode::~RecorderNode() {
  try {
    shutdown();
  } catch (const std::exception& e) {
    spdlog::error("maglev-recorder shutdown: {}", e.what());
  }
}

void RecorderNode::on_control(const msg::RecorderControl& control) {
  std::lock_guard lock(mutex_);
  if (shut_down_ || control.control_seq() <= applied_control_seq_) return;
  const bool first = applied_control_seq_ == 0;
  applied_control_seq_ = control.control_seq();
  try {
    if (!control.record()) {
      if (recorder_.recording()) {
        last_summary_ = recorder_.stop();
        spdlog::info("control {}: recording stopped ({})", control.control_seq(),
                     last_summary_.path);
      }
    } else if (!recorder_.recording() || (control.new_file() && !first)) {
      const auto path = recorder_.start();
      spdlog::info("control {}: recording to {}", control.control_seq(), path);
    }
  } catch (const std::exception& e) {
    spdlog::error("control {}: {}", control.control_seq(), e.what());
    ++failures_;
    failed_path_.clear();
    error_ = e.what();
  }
  publish_status();
}

void RecorderNode::on_failure(const std::string& path, const std::string& error) {
  {
    std::lock_guard lock(failures_mutex_);
    pending_failures_.emplace_back(path, error);
  }
  {
    std::lock_guard lock(wake_mutex_);
    status_due_ = true;
  }
  wake_.notify_all();
}

void RecorderNode::publish_status() {
  const auto progress = recorder_.progress();
  msg::RecorderStatus s;
  s.heartbeat(++heartbeat_);
  s.applied_control_seq(applied_control_seq_);
  s.failures(failures_);
  s.messages(progress.messages);
  s.queue_dropped(progress.queue_dropped);
  s.started_wall_ns(options_.started_wall_ns);
  s.pid(static_cast<std::uint32_t>(getpid()));
  s.origin(options_.origin.substr(0, msg::MAX_ORIGIN_LENGTH));
  s.recording_path(cut(recorder_.path()));
  s.failed_path(cut(failed_path_));
  s.error(cut(error_));
  if (!status_writer_->write(s)) spdlog::error("recorder/status: write refused");
}

void RecorderNode::status_loop() {
  const auto period = std::chrono::duration<double>(options_.status_period_s);
  for (;;) {
    {
      std::unique_lock lock(wake_mutex_);
      wake_.wait_for(lock, period, [this] { return stop_status_ || status_due_; });
      if (stop_status_) return;
      status_due_ = false;
    }
    std::vector<std::pair<std::string, std::string>> failures;
    {
      std::lock_guard lock(failures_mutex_);
      failures.swap(pending_failures_);
    }
    std::lock_guard lock(mutex_);
    for (auto& [path, error] : failures) {
      ++failures_;
      failed_path_ = std::move(path);
      error_ = std::move(error);
    }
    publish_status();
  }
}

RecordingSummary RecorderNode::shutdown() {
  {
    std::lock_guard lock(mutex_);
    if (shut_down_) return last_summary_;
    shut_down_ = true;  // on_control ignores whatever still comes
  }
  wait_for_trace_past(trace_watermark_, transport::wall_clock_ns());
  {
    std::lock_guard lock(wake_mutex_);
    stop_status_ = true;
  }
  wake_.notify_all();
  if (status_thread_.joinable()) status_thread_.join();
  // Without mutex_: deleting a reader waits for its running callback, which may wait for it.
  control_reader_.reset();
  request_reader_.reset();
  event_reader_.reset();
  state_reader_.reset();
  directive_reader_.reset();
  controller_trace_reader_.reset();
  status_reader_.reset();
  plant_info_reader_.reset();
  controller_info_reader_.reset();
  plant_stats_reader_.reset();
  plant_trace_reader_.reset();
  std::lock_guard lock(mutex_);
  const std::string path = recorder_.path();
  const auto summary = recorder_.stop();
  if (!summary.path.empty()) last_summary_ = summary;
  if (!path.empty()) {
    ++failures_;
    failed_path_ = path;
    error_ = "maglev-recorder stopped";
  }
  publish_status();
  status_writer_->wait_for_acknowledgments(std::chrono::milliseconds(500));
  return last_summary_;
}

}  // namespace maglev::supervisor
