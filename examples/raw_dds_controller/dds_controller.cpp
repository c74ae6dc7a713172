#include "dds_controller.h"

#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/PublisherQos.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/SubscriberQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <stdexcept>

#include "dds_qos.h"

namespace raw_dds {

namespace msg = maglev::msg;
namespace dds = eprosima::fastdds::dds;

namespace {

constexpr const char* kKind = "pd";
constexpr const char* kType = "raw_dds_pd";
constexpr const char* kDescription =
    "PD written on Fast DDS alone (examples/raw_dds_controller), poles -50+/-30j";

std::string host_and_pid() {
  std::array<char, 256> host{};
  if (::gethostname(host.data(), host.size() - 1) != 0) host[0] = '\0';
  std::string origin = std::string(host.data()) + ":" + std::to_string(::getpid());
  // string<63> on the wire: keep the pid, which tells two processes of one host apart.
  return origin.size() > 63 ? origin.substr(origin.size() - 63) : origin;
}

template <class T>
T* created(T* entity, const std::string& what) {
  if (entity == nullptr) throw std::runtime_error("Fast DDS refused to create " + what);
  return entity;
}

// The parameters this process runs, as YAML: what every recording keeps of it.
std::string parameters_text(const BallPdLaw& law, const BallPdParameters& p) {
  char text[1024];
  std::snprintf(text, sizeof text,
                "# examples/raw_dds_controller: its law's parameters (not a project config)\n"
                "type: %s\n"
                "sample_period_s: %g\n"
                "kp_a_per_m: %g\n"
                "kd_a_s_per_m: %g\n"
                "derivative_filter_s: %g\n"
                "current_loop_gain_v_per_a: %.6g\n"
                "equilibrium_current_per_gap_a_per_m: %.6g\n"
                "gap_offset_m: %.6g\n"
                "takeover_fade_s: %g\n"
                "voltage_min_v: %g\n"
                "voltage_max_v: %g\n",
                kType, p.sample_period_s, p.kp_a_per_m, p.kd_a_s_per_m, p.derivative_filter_s,
                law.current_loop_gain_v_per_a(), law.equilibrium_current_per_gap_a_per_m(),
                law.gap_offset_m(), p.takeover_fade_s, p.voltage_min_v, p.voltage_max_v);
  return text;
}

}  // namespace

std::int64_t wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

DdsController::DdsController(const ControllerOptions& options)
    : options_(options),
      answerer_(options.id, BallPdParameters{}),
      origin_(host_and_pid()),
      claim_since_wall_ns_(wall_ns()),
      listen_until_mono_ns_(monotonic_ns() +
                            static_cast<std::int64_t>(options.claim_listen_s * 1e9)) {
  auto* factory = dds::DomainParticipantFactory::get_instance();
  participant_ = created(factory->create_participant(
                             options.domain, participant_qos("raw_dds_controller/" + options.id,
                                                             options.interface, options.identity)),
                         "the participant on domain " + std::to_string(options.domain));

  // Registered under the IDL's qualified names ("maglev::msg::PlantSample", ...), which is
  // what the generated type supports call themselves.
  dds::TypeSupport sample_type(new msg::PlantSamplePubSubType());
  dds::TypeSupport command_type(new msg::VoltageCommandPubSubType());
  dds::TypeSupport status_type(new msg::ControllerStatusPubSubType());
  dds::TypeSupport info_type(new msg::ControllerInfoPubSubType());
  for (dds::TypeSupport* type : {&sample_type, &command_type, &status_type, &info_type}) {
    if (type->register_type(participant_) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("could not register type " + type->get_type_name());
    }
  }
  auto topic = [&](const char* name, const dds::TypeSupport& type) {
    return created(participant_->create_topic(name, type.get_type_name(), dds::TOPIC_QOS_DEFAULT),
                   std::string("topic ") + name);
  };
  dds::Topic* sample_topic = topic("plant/sample", sample_type);
  dds::Topic* command_topic = topic("controller/command", command_type);
  dds::Topic* status_topic = topic("controller/status", status_type);
  dds::Topic* info_topic = topic("controller/info", info_type);

  const std::string partition = "rig/" + options.rig;
  dds::PublisherQos publisher_qos = dds::PUBLISHER_QOS_DEFAULT;
  publisher_qos.partition().push_back(partition.c_str());
  dds::SubscriberQos subscriber_qos = dds::SUBSCRIBER_QOS_DEFAULT;
  subscriber_qos.partition().push_back(partition.c_str());
  dds::Publisher* publisher =
      created(participant_->create_publisher(publisher_qos), "the publisher of " + partition);
  dds::Subscriber* subscriber =
      created(participant_->create_subscriber(subscriber_qos), "the subscriber of " + partition);

  command_writer_ =
      created(publisher->create_datawriter(command_topic, command_writer_qos(), &writer_log_),
              "the controller/command writer");
  status_writer_ =
      created(publisher->create_datawriter(status_topic, status_writer_qos(), &writer_log_),
              "the controller/status writer");
  info_writer_ = created(publisher->create_datawriter(info_topic, info_writer_qos(), &writer_log_),
                         "the controller/info writer");
  write_info();
  status_reader_ =
      created(subscriber->create_datareader(status_topic, status_reader_qos(), &status_listener_),
              "the controller/status reader");
  // Last: from here on samples arrive and are answered.
  sample_reader_ =
      created(subscriber->create_datareader(sample_topic, sample_reader_qos(), &sample_listener_),
              "the plant/sample reader");
}

DdsController::~DdsController() {
  stop_answering();
  // No listener may run into entities being deleted.
  if (sample_reader_ != nullptr) sample_reader_->set_listener(nullptr);
  if (status_reader_ != nullptr) status_reader_->set_listener(nullptr);
  if (participant_ == nullptr) return;
  participant_->delete_contained_entities();
  dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

void DdsController::write_info() {
  msg::ControllerInfo info;
  info.controller_key(answerer_.key());
  info.controller_id(options_.id);
  info.type(kType);
  info.description(kDescription);
  info.config_path("(compiled in: examples/raw_dds_controller/ball_pd_law.h)");
  info.config_yaml(parameters_text(answerer_.law(), BallPdParameters{}));
  if (!info_writer_->write(&info)) ++write_failures_;
}

void DdsController::SampleListener::on_data_available(dds::DataReader* reader) {
  dds::SampleInfo info;
  while (reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data) continue;
    // While the claim listens the law still tracks, so that it tracks when it starts answering.
    if (!controller.answerer_.answer(sample, monotonic_ns(), command)) continue;
    if (!controller.answering_.load(std::memory_order_relaxed)) continue;
    if (controller.command_writer_->write(&command)) {
      controller.answerer_.sent();
      controller.commands_written_.fetch_add(1, std::memory_order_relaxed);
    } else {
      ++controller.write_failures_;
    }
  }
}

void DdsController::StatusListener::on_data_available(dds::DataReader* reader) {
  dds::SampleInfo info;
  while (reader->take_next_sample(&status, &info) == ReturnCode_t::RETCODE_OK) {
    if (info.valid_data) controller.on_status(status);
  }
}

void DdsController::on_status(const msg::ControllerStatus& status) {
  if (status.controller_id().to_string() != options_.id) return;
  const std::string other = status.origin().to_string();
  if (other.empty() || other == origin_) return;
  // PROTOCOL.md: the older claim keeps the id (on a tie, the smaller origin).
  const std::int64_t theirs = status.claim_since_wall_ns();
  if (!(theirs < claim_since_wall_ns_ || (theirs == claim_since_wall_ns_ && other < origin_))) {
    return;
  }
  std::lock_guard lock(yield_mutex_);
  answering_.store(false);
  if (!yield_reason_) {
    yield_reason_ = "controller id '" + options_.id + "' is held by the process at " + other +
                    " with an older claim; this one (" + origin_ + ") yields";
  }
}

std::optional<std::string> DdsController::yield_reason() const {
  std::lock_guard lock(yield_mutex_);
  return yield_reason_;
}

void DdsController::publish_status() {
  const AnswerFigures f = answerer_.take_figures();
  if (monotonic_ns() < listen_until_mono_ns_ || stopping_.load()) return;
  {
    std::lock_guard lock(yield_mutex_);  // a yield and the start of answering exclude each other
    if (yield_reason_) return;
    answering_.store(true);
  }
  // A status puts this key in a lockstep plant's wait list: not before an answer went out, or
  // the plant would wait for one that cannot come yet.
  if (commands_written_.load() == 0) return;
  msg::ControllerStatus& s = status_;
  s.controller_id(options_.id);
  s.controller_key(answerer_.key());
  s.kind(kKind);
  s.state(f.state);
  s.tracking(f.tracking);
  s.shadow_ok(f.shadow_ok);
  s.last_sample_seq(f.last_sample_seq);
  s.commands_sent(f.commands_sent);
  s.samples_skipped(f.samples_skipped);
  s.last_voltage_v().fill(0.0);
  s.last_voltage_v()[0] = f.last_voltage_v;
  s.channel_count(1);
  s.compute_p50_ns(f.compute_p50_ns);
  s.compute_p99_ns(f.compute_p99_ns);
  s.compute_max_ns(f.compute_max_ns);
  s.voltage_min_v(answerer_.law().voltage_min_v());
  s.voltage_max_v(answerer_.law().voltage_max_v());
  s.description(kDescription);
  s.origin(origin_);
  s.claim_since_wall_ns(claim_since_wall_ns_);
  if (!status_writer_->write(&s)) ++write_failures_;
}

}  // namespace raw_dds
