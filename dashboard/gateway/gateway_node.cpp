#include "dashboard/gateway/gateway_node.h"

#include <unistd.h>

#include <map>
#include <nlohmann/json.hpp>
#include <random>

#include "supervisor/names.h"
#include "transport/topics.h"

namespace maglev::dashboard {
namespace {

using nlohmann::json;
using transport::QosRole;
namespace topics = transport::topics;

std::string cut(const std::string& s, std::size_t n) { return s.size() <= n ? s : s.substr(0, n); }

}  // namespace

std::optional<std::uint32_t> GatewayNode::action_of(const std::string& name) {
  return supervisor::request_from_name(name);
}

GatewayNode::GatewayNode(transport::Participant& p, LiveFeed& feed) : feed_(feed) {
  char host[64] = {};
  ::gethostname(host, sizeof host - 1);
  requester_prefix_ = "gateway@" + std::string(host) + "/";
  // Request ids unique across gateways and restarts: 21 random bits above a 32-bit count, so
  // they stay below 2^53 and a browser's JSON numbers (doubles) hold them exactly; above that,
  // consecutive ids read the same in JavaScript and verdicts go to the wrong request.
  next_request_ = (std::random_device{}() & 0x1fffffull) << 32 | 1;
  request_writer_ = std::make_unique<transport::Writer<msg::SupervisorRequestPubSubType>>(
      p, topics::kSupervisorRequest, QosRole::kRequest);
  trace_reader_ = std::make_unique<transport::Reader<msg::PlantTracePubSubType>>(
      p, topics::kPlantTrace, QosRole::kTrace, [this](const msg::PlantTrace& m, const auto&) {
        std::vector<LiveTick> ticks;
        ticks.reserve(m.samples().size());
        for (const auto& s : m.samples()) {
          LiveTick t;
          t.seq = s.seq();
          t.t_s = static_cast<double>(s.t_ns()) * 1e-9;
          t.channels = std::min<std::size_t>(s.channel_count(), s.gap_m().size());
          t.gap_m = s.gap_m().data();
          t.reference_m = s.reference_m().data();
          t.coil_current_a = s.coil_current_a().data();
          t.applied_voltage_v = s.applied_voltage_v().data();
          ticks.push_back(t);
        }
        feed_.add_ticks(ticks);
      });
  // Every controller's own commands (the active one's and each shadow's), plotted beside the
  // applied voltage so a switch can be judged before it is made.
  command_reader_ = std::make_unique<transport::Reader<msg::ControllerTracePubSubType>>(
      p, topics::kControllerTrace, QosRole::kTrace,
      [this](const msg::ControllerTrace& m, const auto&) {
        std::vector<LiveCommand> commands;
        commands.reserve(m.commands().size());
        for (const auto& c : m.commands()) {
          LiveCommand lc;
          lc.sample_seq = c.sample_seq();
          lc.controller_key = c.controller_key();
          lc.channels = std::min<std::size_t>(c.channel_count(), c.voltage_v().size());
          lc.voltage_v = c.voltage_v().data();
          commands.push_back(lc);
        }
        feed_.add_commands(commands);
      });
  info_reader_ = std::make_unique<transport::Reader<msg::PlantInfoPubSubType>>(
      p, topics::kPlantInfo, QosRole::kLatched, [this](const msg::PlantInfo& m, const auto&) {
        json names = json::array();
        for (const auto& n : m.channel_names()) names.push_back(n.to_string());
        feed_.broadcast(json{{"type", "plant_info"},
                             {"rig", m.rig().to_string()},
                             {"model", m.model().to_string()},
                             {"mode", m.mode().to_string()},
                             {"channels", m.channel_count()},
                             {"channel_names", names},
                             {"sample_period_s", m.sample_period_s()},
                             {"scenario", m.scenario_name().to_string()}}
                            .dump(),
                        "plant_info");
      });
  state_reader_ = std::make_unique<transport::Reader<msg::SupervisorStatePubSubType>>(
      p, topics::kSupervisorState, QosRole::kLatched,
      [this](const msg::SupervisorState& m, const auto&) {
        json trips = json::array();
        for (const auto& t : m.latched_trips()) {
          trips.push_back({{"cause", t.cause()},
                           {"cause_name", supervisor::trip_cause_name(t.cause())},
                           {"plant_seq", t.plant_seq()},
                           {"subject", t.subject().to_string()},
                           {"detail", t.detail().to_string()}});
        }
        feed_.broadcast(json{{"type", "state"},
                             {"state", supervisor::state_name(m.state())},
                             {"heartbeat", m.heartbeat()},
                             {"active_controller", m.active_controller_id().to_string()},
                             {"plant_seq", m.last_plant_seq()},
                             {"trips", trips},
                             {"recording", m.recording_path().to_string()},
                             {"recording_error", m.recording_error().to_string()}}
                            .dump(),
                        "state");
      });
  event_reader_ = std::make_unique<transport::Reader<msg::SupervisorEventPubSubType>>(
      p, topics::kSupervisorEvent, QosRole::kEvent,
      [this](const msg::SupervisorEvent& e, const auto&) {
        feed_.broadcast(json{{"type", "event"},
                             {"event_seq", e.event_seq()},
                             {"plant_seq", e.plant_seq()},
                             {"request_id", e.request_id()},
                             {"wall_ns", e.wall_ns()},
                             {"kind", e.kind()},
                             {"trip_cause", e.trip_cause()},
                             {"subject", e.subject().to_string()},
                             {"text", e.text().to_string()}}
                            .dump());
      });
  // Each controller's newest status, and the plant's loop figures: ~10 Hz each, kept for late
  // clients.
  status_reader_ = std::make_unique<transport::Reader<msg::ControllerStatusPubSubType>>(
      p, topics::kControllerStatus, QosRole::kStatus,
      [this](const msg::ControllerStatus& s, const auto&) {
        const std::string id = s.controller_id().to_string();
        feed_.name_controller(s.controller_key(), id);
        const char* state = s.state() == msg::CONTROLLER_STATE_ACTIVE  ? "active"
                            : s.state() == msg::CONTROLLER_STATE_FAULT ? "fault"
                                                                       : "standby";
        feed_.broadcast(json{{"type", "controller"},
                             {"id", id},
                             {"kind", s.kind().to_string()},
                             {"state", state},
                             {"tracking", s.tracking()},
                             {"shadow_ok", s.shadow_ok()},
                             {"last_sample_seq", s.last_sample_seq()},
                             {"samples_skipped", s.samples_skipped()},
                             {"compute_p50_us", s.compute_p50_ns() * 1e-3},
                             {"compute_p99_us", s.compute_p99_ns() * 1e-3}}
                            .dump(),
                        "controller/" + id);
      });
  stats_reader_ = std::make_unique<transport::Reader<msg::LoopStatsPubSubType>>(
      p, topics::kPlantStats, QosRole::kStatus, [this](const msg::LoopStats& s, const auto&) {
        feed_.broadcast(json{{"type", "loop"},
                             {"ticks", s.ticks_total()},
                             {"deadline_misses", s.deadline_misses_total()},
                             {"deadline_misses_window", s.deadline_misses_window()},
                             {"round_trip_p50_us", s.round_trip_p50_ns() * 1e-3},
                             {"round_trip_p99_us", s.round_trip_p99_ns() * 1e-3},
                             {"guard_engagements", s.guard_engagements()},
                             {"trace_dropped", s.trace_dropped_total()}}
                            .dump(),
                        "loop");
      });
}

GatewayNode::~GatewayNode() {
  // Readers first: their callbacks use the feed and the writer.
  stats_reader_.reset();
  status_reader_.reset();
  event_reader_.reset();
  state_reader_.reset();
  info_reader_.reset();
  trace_reader_.reset();
  request_writer_.reset();
}

void GatewayNode::on_client_message(const LiveFeed::Client& client, const std::string& text) {
  json m;
  // The browser's own tag of a request, echoed so it can tell which of its requests an answer is.
  const auto with_ref = [&](json answer) {
    if (m.is_object() && m.contains("ref") && m["ref"].is_number_unsigned())
      answer["ref"] = m["ref"];
    return answer.dump();
  };
  const auto refuse = [&](const std::string& reason) {
    feed_.send_to(client.id, with_ref(json{{"type", "refused"}, {"reason", reason}}));
  };
  try {
    m = json::parse(text);
  } catch (const json::exception& e) {
    refuse(std::string("not JSON: ") + e.what());
    return;
  }
  if (!m.is_object() || !m.contains("type") || !m["type"].is_string()) {
    refuse("a message needs a string \"type\"");
    return;
  }
  const std::string type = m["type"];
  if (type == "view") {
    feed_.set_view(client.id, m.value("window_s", 10.0), m.value("width_px", 1000));
    return;
  }
  if (type != "request") {
    refuse("unknown message type '" + type + "'");
    return;
  }
  if (client.role != Role::kOperator) {
    refuse("a viewer may not change the rig's state (an operator token is needed)");
    return;
  }
  const std::string name = m.value("action", std::string());
  const auto action = action_of(name);
  if (!action) {
    refuse("unknown action '" + name + "'");
    return;
  }
  msg::SupervisorRequest r;
  const std::uint64_t id = next_request_++;
  r.request_id(id);
  r.action(*action);
  r.value(m.value("value", 0.0));
  r.argument(cut(m.value("argument", std::string()), msg::MAX_ID_LENGTH));
  r.text(cut(m.value("text", std::string()), msg::MAX_TEXT_LENGTH));
  r.requester(cut(requester_prefix_ + std::to_string(client.id), msg::MAX_REQUESTER_LENGTH));
  // "sent" is queued before the request goes out: the supervisor's verdict can reach this
  // gateway's event reader before write() returns, and a browser that hears the verdict before
  // the id could never match the two (a refusal after "sent" still ends the request).
  feed_.send_to(client.id, with_ref(json{{"type", "sent"}, {"request_id", id}, {"action", name}}));
  if (!request_writer_->write(r)) {
    refuse("the request could not be written to supervisor/request");
    return;
  }
}

}  // namespace maglev::dashboard
