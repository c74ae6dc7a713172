#include "supervisor/supervisor_node.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <functional>
#include <utility>

#include "supervisor/names.h"
#include "supervisor/roles.h"
#include "supervisor/wire_bounds.h"
#include "transport/loop_clock.h"

namespace maglev::supervisor {
namespace {

using transport::QosRole;
namespace topics = transport::topics;

constexpr auto kTimerPeriod = std::chrono::milliseconds(10);

std::int64_t source_ns(const eprosima::fastdds::dds::SampleInfo& info) {
  return info.source_timestamp.to_ns();
}

RecorderOptions recorder_options(
    const SupervisorConfig& config, std::string version,
    std::function<void(const std::string&, const std::string&)> on_failure) {
  RecorderOptions o;
  o.on_failure = std::move(on_failure);
  o.directory = config.recordings_dir;
  o.rig = config.rig;
  o.software_version = std::move(version);
  o.supervisor_config_path = config.source_path;
  o.supervisor_config_text = config.source_text;
  o.experiment = config.experiment;
  o.record_every_tick = config.record_every_tick;
  return o;
}

}  // namespace

template <class Input>
void SupervisorNode::step_machine(Input&& input) {
  {
    std::lock_guard lock(mutex_);
    std::forward<Input>(input)(machine_);
    publish(machine_.take_outputs());
  }
  if (!recorder_) write_recorder_controls();
}

void SupervisorNode::write_recorder_controls() {
  std::vector<msg::RecorderControl> controls;
  {
    std::lock_guard lock(mutex_);
    controls.swap(pending_controls_);
  }
  // Order between threads does not matter: the recorder applies only a control_seq higher than
  // the last, so the machine's newest decision wins whichever arrives first.
  for (const auto& c : controls) {
    if (!recorder_control_writer_->write(c)) spdlog::error("recorder/control: write refused");
  }
}

SupervisorNode::SupervisorNode(SupervisorConfig config,
                               const transport::ParticipantConfig& participant,
                               std::string software_version)
    : config_(std::move(config)),
      // Seeded from the wall clock [ms] so a restarted supervisor's directives (and recorder
      // controls) are newer than whatever its predecessor's peers applied.
      machine_(config_, static_cast<std::uint64_t>(transport::wall_clock_ns() / 1'000'000)),
      recorder_link_(config_.recorder_lost_timeout_s,
                     static_cast<std::uint64_t>(transport::wall_clock_ns() / 1'000'000)) {
  if (config_.recorder == RecorderPlacement::kSupervisor) {
    recorder_ = std::make_unique<Recorder>(
        recorder_options(config_, std::move(software_version),
                         [this](const std::string& path, const std::string& error) {
                           // The recording thread must not wait for mutex_: a stop() under mutex_
                           // waits for it. The timer hands it on.
                           std::lock_guard lock(failures_mutex_);
                           recording_failures_.push_back({path, error});
                         }));
    try {
      last_recording_path_ = recorder_->start();
      machine_.on_recording_started(last_recording_path_, transport::wall_clock_ns());
    } catch (const std::exception& e) {
      // Still supervise: the rig is safer guarded and unrecorded than unguarded. With
      // recording_required the machine refuses ARM until a recording runs.
      spdlog::error("recording: {}", e.what());
      machine_.on_recording_failed("", e.what(), transport::wall_clock_ns());
    }
  }
  participant_ = std::make_unique<transport::Participant>(participant);
  open_writers();
  if (!recorder_) open_recorder_link();
  open_plant_readers();
  open_controller_readers();
  open_request_reader();
  timer_ = std::thread([this] { timer_loop(); });
  if (recorder_) {
    spdlog::info("supervisor of rig '{}' up (domain {}), recording to {}", participant_->rig(),
                 participant_->domain_id(), last_recording_path_);
  } else {
    spdlog::info("supervisor of rig '{}' up (domain {}), recorded by maglev-recorder",
                 participant_->rig(), participant_->domain_id());
  }
}

void SupervisorNode::open_recorder_link() {
  recorder_control_writer_ = std::make_unique<transport::Writer<msg::RecorderControlPubSubType>>(
      *participant_, topics::kRecorderControl, QosRole::kLatched);
  {
    std::lock_guard lock(mutex_);
    publish_recorder_control(recorder_link_.join());
  }
  write_recorder_controls();
  recorder_status_reader_ = std::make_unique<transport::Reader<msg::RecorderStatusPubSubType>>(
      *participant_, topics::kRecorderStatus, QosRole::kLatched,
      [this](const msg::RecorderStatus& m, const auto&) {
        const auto now = transport::wall_clock_ns();
        step_machine([&](StateMachine&) {
          const std::uint64_t ignored = recorder_link_.ignored_statuses();
          apply_recorder_changes(recorder_link_.on_status(m, now), now);
          if (ignored == 0 && recorder_link_.ignored_statuses() == 1) {
            spdlog::warn("a second maglev-recorder ({}) on the rig: following {} only",
                         m.origin().to_string(), recorder_link_.origin());
          }
        });
      });
}

void SupervisorNode::publish_recorder_control(const msg::RecorderControl& control) {
  spdlog::info("recorder/control {}: {}", control.control_seq(),
               !control.record() ? "stop" : (control.new_file() ? "new file" : "record"));
  // Written once mutex_ is released (write_recorder_controls): Fast DDS delivers to a reader in
  // the same process on the writing thread, and a recorder there answers with a status whose
  // callback takes mutex_.
  pending_controls_.push_back(control);
}

void SupervisorNode::apply_recorder_changes(const std::vector<RecorderLink::Change>& changes,
                                            std::int64_t now) {
  for (const auto& c : changes) {
    switch (c.kind) {
      case RecorderLink::Change::Kind::kStarted:
        last_recording_path_ = c.path;
        machine_.on_recording_started(c.path, now);
        break;
      case RecorderLink::Change::Kind::kStopped:
        machine_.on_recording_stopped(now);
        break;
      case RecorderLink::Change::Kind::kFailed:
        spdlog::error("recording {}: {}", c.path, c.error);
        machine_.on_recording_failed(c.path, c.error, now);
        break;
    }
  }
}

std::string SupervisorNode::recording_path() const {
  return recorder_ ? recorder_->path() : recorder_link_.path();
}

void SupervisorNode::open_writers() {
  auto& p = *participant_;
  directive_writer_ = std::make_unique<transport::Writer<msg::SupervisorDirectivePubSubType>>(
      p, topics::kSupervisorDirective, QosRole::kLatched);
  state_writer_ = std::make_unique<transport::Writer<msg::SupervisorStatePubSubType>>(
      p, topics::kSupervisorState, QosRole::kLatched);
  event_writer_ = std::make_unique<transport::Writer<msg::SupervisorEventPubSubType>>(
      p, topics::kSupervisorEvent, QosRole::kEvent);
  step_machine([](StateMachine&) {});  // the initial OFF directive and state
}

void SupervisorNode::open_plant_readers() {
  auto& p = *participant_;
  plant_trace_reader_ = std::make_unique<transport::Reader<msg::PlantTracePubSubType>>(
      p, topics::kPlantTrace, QosRole::kTrace, [this](const msg::PlantTrace& m, const auto& info) {
        const auto now = transport::wall_clock_ns();
        if (recorder_) recorder_->record_plant_trace(m, now, source_ns(info));
        trace_watermark_.on_trace(source_ns(info));
        step_machine([&](StateMachine& machine) { machine.on_plant_trace(m, now); });
      });
  plant_stats_reader_ = std::make_unique<transport::Reader<msg::LoopStatsPubSubType>>(
      p, topics::kPlantStats, QosRole::kStatus, [this](const msg::LoopStats& m, const auto& info) {
        const auto now = transport::wall_clock_ns();
        record<msg::LoopStatsPubSubType>(RecordedTopic::kPlantStats, m, now, source_ns(info));
        transport::PeerOrigin refused{};
        std::copy(m.last_refused_origin().begin(), m.last_refused_origin().end(), refused.begin());
        const bool any = refused != transport::PeerOrigin{};
        const std::string name = any ? participant_->peer_name(refused) : std::string();
        const std::string who =
            any ? (name.empty() ? "" : "'" + name + "' ") + transport::origin_text(refused) : "";
        const bool is_me = any && refused == participant_->origin();
        step_machine([&](StateMachine& machine) { machine.on_loop_stats(m, now, who, is_me); });
      });
  plant_info_reader_ = std::make_unique<transport::Reader<msg::PlantInfoPubSubType>>(
      p, topics::kPlantInfo, QosRole::kLatched, [this](const msg::PlantInfo& m, const auto& info) {
        const auto now = transport::wall_clock_ns();
        spdlog::info("plant/info: rig '{}', model '{}', {} mode, {} channel(s)",
                     m.rig().to_string(), m.model().to_string(), m.mode().to_string(),
                     m.channel_count());
        if (recorder_) recorder_->record_plant_info(m, now, source_ns(info));
        step_machine([&](StateMachine& machine) { machine.on_plant_info(m, now); });
      });
}

void SupervisorNode::open_controller_readers() {
  auto& p = *participant_;
  controller_info_reader_ = std::make_unique<transport::Reader<msg::ControllerInfoPubSubType>>(
      p, topics::kControllerInfo, QosRole::kLatched,
      [this](const msg::ControllerInfo& m, const auto&) {
        if (recorder_) recorder_->record_controller_info(m);
      });
  status_reader_ = std::make_unique<transport::Reader<msg::ControllerStatusPubSubType>>(
      p, topics::kControllerStatus, QosRole::kStatus,
      [this](const msg::ControllerStatus& m, const auto& info) {
        const auto now = transport::wall_clock_ns();
        record<msg::ControllerStatusPubSubType>(RecordedTopic::kControllerStatus, m, now,
                                                source_ns(info));
        step_machine([&](StateMachine& machine) { machine.on_controller_status(m, now); });
      });
  if (!recorder_) return;  // the supervisor reads controller/trace only to record it
  controller_trace_reader_ = std::make_unique<transport::Reader<msg::ControllerTracePubSubType>>(
      p, topics::kControllerTrace, QosRole::kTrace,
      [this](const msg::ControllerTrace& m, const auto& info) {
        recorder_->record_controller_trace(m, transport::wall_clock_ns(), source_ns(info));
      });
}

void SupervisorNode::open_request_reader() {
  request_reader_ = std::make_unique<transport::Reader<msg::SupervisorRequestPubSubType>>(
      *participant_, topics::kSupervisorRequest, QosRole::kRequest,
      [this](const msg::SupervisorRequest& m, const auto& info) {
        const auto now = transport::wall_clock_ns();
        // Who asked is the participant that wrote the request (its GUID prefix; with DDS
        // Security an authenticated identity), not the name it gives: the name is kept as a
        // label after it.
        msg::SupervisorRequest r = m;
        const transport::PeerOrigin origin = transport::writer_origin(info);
        // With Security the identity is the certificate's subject and its role decides what
        // it may ask for (roles.h); an identity whose subject was not heard has no role.
        std::string role;
        std::string identity = transport::origin_text(origin);
        if (participant_->security_enabled()) {
          const std::string subject = participant_->peer_subject(origin);
          role = role_of_subject(subject);
          if (role.empty()) role = "unknown";
          if (!subject.empty()) identity = subject_for_display(subject);
        }
        const std::string said = m.requester().to_string();
        r.requester(truncated(said.empty() ? identity : identity + " '" + said + "'",
                              msg::MAX_REQUESTER_LENGTH));
        spdlog::info("request {} '{}' from {} (id {})", request_name(r.action()),
                     r.argument().to_string(), r.requester().to_string(), r.request_id());
        record<msg::SupervisorRequestPubSubType>(RecordedTopic::kSupervisorRequest, r, now,
                                                 source_ns(info));
        step_machine([&](StateMachine& machine) { machine.on_request(r, now, role); });
      });
}

SupervisorNode::~SupervisorNode() {
  try {
    shutdown(0.0);
  } catch (const std::exception& e) {
    spdlog::error("supervisor shutdown: {}", e.what());
  }
}

void SupervisorNode::publish(Outputs outputs) {
  const auto now = transport::wall_clock_ns();
  if (outputs.directive) {
    const auto& d = *outputs.directive;
    spdlog::info(
        "directive {}: plant mode {}, active '{}' from seq {}, target "
        "{:.6g} m, {} wait key(s)",
        d.directive_seq(), plant_mode_name(d.plant_mode()), d.active_controller_id().to_string(),
        d.switch_at_seq(), d.reference_target_m()[0], d.lockstep_wait_keys().size());
    if (!directive_writer_->write(d)) spdlog::error("supervisor/directive: write refused");
    record<msg::SupervisorDirectivePubSubType>(RecordedTopic::kSupervisorDirective, d, now, now);
  }
  for (const auto& e : outputs.events) {
    if (e.kind() == msg::EVENT_TRIP || e.kind() == msg::EVENT_REQUEST_REJECTED) {
      spdlog::warn("event: {}", e.text().to_string());
    } else {
      spdlog::info("event: {}", e.text().to_string());
    }
    if (!event_writer_->write(e)) spdlog::error("supervisor/event: write refused");
    record<msg::SupervisorEventPubSubType>(RecordedTopic::kSupervisorEvent, e, now, now);
  }
  if (outputs.recording != Outputs::Recording::kNone) {
    handle_recording(outputs.recording);
    publish(machine_.take_outputs());  // what the machine made of the result
  }
  if (outputs.state_changed || outputs.recording != Outputs::Recording::kNone) publish_state();
}

void SupervisorNode::handle_recording(Outputs::Recording action) {
  const auto now = transport::wall_clock_ns();
  if (!recorder_) {
    // The machine hears the outcome from recorder/status (RecorderLink).
    publish_recorder_control(action == Outputs::Recording::kStart ? recorder_link_.start_new_file()
                                                                  : recorder_link_.stop());
    return;
  }
  try {
    if (action == Outputs::Recording::kStart) {
      last_recording_path_ = recorder_->start();
      machine_.on_recording_started(last_recording_path_, now);
    } else {
      recorder_->stop();
      machine_.on_recording_stopped(now);
    }
  } catch (const std::exception& e) {
    spdlog::error("recording: {}", e.what());
    machine_.on_recording_failed(recorder_->path(), e.what(), now);
  }
}

void SupervisorNode::publish_state() {
  const auto now = transport::wall_clock_ns();
  const auto state = machine_.state_message(++heartbeat_, recording_path());
  if (!state_writer_->write(state)) spdlog::error("supervisor/state: write refused");
  record<msg::SupervisorStatePubSubType>(RecordedTopic::kSupervisorState, state, now, now);
  last_state_wall_ns_ = now;
}

void SupervisorNode::timer_loop() {
  const auto heartbeat_ns = static_cast<std::int64_t>(config_.heartbeat_period_s * 1e9);
  auto next = std::chrono::steady_clock::now();
  while (!stop_timer_.load()) {
    next += kTimerPeriod;
    {
      std::unique_lock lock(timer_mutex_);
      timer_wake_.wait_until(lock, next, [this] { return stop_timer_.load(); });
    }
    if (stop_timer_.load()) break;
    const auto now = transport::wall_clock_ns();
    {
      std::lock_guard lock(mutex_);
      for (const auto& failure : take_recording_failures()) {
        machine_.on_recording_failed(failure.path, failure.error, now);
      }
      if (!recorder_) apply_recorder_changes(recorder_link_.on_timer(now), now);
      machine_.on_timer(now);
      publish(machine_.take_outputs());
      if (now - last_state_wall_ns_ >= heartbeat_ns) publish_state();
    }
    if (!recorder_) write_recorder_controls();
  }
}

std::vector<SupervisorNode::RecordingFailure> SupervisorNode::take_recording_failures() {
  std::lock_guard lock(failures_mutex_);
  return std::exchange(recording_failures_, {});
}

std::string SupervisorNode::shutdown(double land_timeout_s) {
  if (shut_down_) return last_recording_path_;
  shut_down_ = true;
  const std::int64_t stop_ns = transport::wall_clock_ns();
  bring_to_rest(land_timeout_s);
  stop_timer();
  {
    std::lock_guard lock(mutex_);
    publish_state();  // the last word, latched for late readers
  }
  directive_writer_->wait_for_acknowledgments(std::chrono::milliseconds(500));
  if (recorder_) wait_for_trace_past(trace_watermark_, stop_ns);
  close_dds();
  // A recorder process records on: whatever the rig does next is recorded too.
  if (!recorder_) return last_recording_path_;
  const auto summary = recorder_->stop();
  if (!summary.path.empty()) last_recording_path_ = summary.path;
  return last_recording_path_;
}

void SupervisorNode::bring_to_rest(double land_timeout_s) {
  const auto now_state = [this] {
    std::lock_guard lock(mutex_);
    return machine_.state();
  };
  const auto send = [this](std::uint32_t action) {
    msg::SupervisorRequest r;
    r.action(action);
    r.requester("supervisor shutdown");
    step_machine([&](StateMachine& machine) { machine.on_request(r, transport::wall_clock_ns()); });
  };
  if (now_state() == msg::SUPERVISOR_STATE_LEVITATING) {
    spdlog::info("shutdown: landing first (up to {:.1f} s)", land_timeout_s);
    send(msg::REQUEST_LAND);
  }
  if (now_state() == msg::SUPERVISOR_STATE_LANDING) {
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(land_timeout_s);
    while (now_state() == msg::SUPERVISOR_STATE_LANDING &&
           std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (now_state() == msg::SUPERVISOR_STATE_LANDING) {
      spdlog::warn(
          "shutdown: the plant did not report landed within {:.1f} s; "
          "its guard lands it "
          "when the heartbeat stops",
          land_timeout_s);
    }
  }
  if (now_state() == msg::SUPERVISOR_STATE_ARMED) send(msg::REQUEST_DISARM);
}

void SupervisorNode::stop_timer() {
  {
    std::lock_guard lock(timer_mutex_);
    stop_timer_ = true;
  }
  timer_wake_.notify_all();
  if (timer_.joinable()) timer_.join();
}

void SupervisorNode::close_dds() {
  // Readers first, so no callback runs against a writer that is gone.
  request_reader_.reset();
  recorder_status_reader_.reset();
  controller_trace_reader_.reset();
  status_reader_.reset();
  plant_info_reader_.reset();
  controller_info_reader_.reset();
  plant_stats_reader_.reset();
  plant_trace_reader_.reset();
  event_writer_.reset();
  recorder_control_writer_.reset();
  state_writer_.reset();
  directive_writer_.reset();
  participant_.reset();
}

}  // namespace maglev::supervisor
