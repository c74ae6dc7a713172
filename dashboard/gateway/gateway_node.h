// The gateway's side of the rig: DDS readers into the LiveFeed, browser requests to the supervisor.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "dashboard/gateway/live_feed.h"
#include "transport/dds_reader.h"
#include "transport/dds_writer.h"
#include "transport/participant.h"
#include "transport/wire_types.h"

namespace maglev::dashboard {

/// Subscribes, through transport/, to one rig's plant/trace (every tick, reliable: what the
/// plots decimate), plant/info, plant/stats, controller/status, supervisor/state and
/// supervisor/event, and feeds them to
/// `feed` (state and events as JSON on the never-dropped channel); forwards operators'
/// requests as SupervisorRequests, named "gateway@HOST/<client>", whose answers (the
/// supervisor's events carry the request id) reach every client. The supervisor decides; the
/// gateway only asks.
class GatewayNode {
 public:
  GatewayNode(transport::Participant& participant, LiveFeed& feed);
  ~GatewayNode();
  GatewayNode(const GatewayNode&) = delete;
  GatewayNode& operator=(const GatewayNode&) = delete;

  /// A browser's request: {"type":"request","action":"levitate","value":..,"argument":..,
  /// "text":..}. Answers the client with {"type":"sent","request_id":N,...} or
  /// {"type":"refused","reason":...} (a viewer, an unknown action, a malformed message).
  void on_client_message(const LiveFeed::Client& client, const std::string& text);

  /// The action of a request name (the same names as `supervisor ctl`).
  static std::optional<std::uint32_t> action_of(const std::string& name);

 private:
  LiveFeed& feed_;
  std::string requester_prefix_;
  std::atomic<std::uint64_t> next_request_{1};
  std::unique_ptr<transport::Writer<msg::SupervisorRequestPubSubType>> request_writer_;
  std::unique_ptr<transport::Reader<msg::PlantTracePubSubType>> trace_reader_;
  std::unique_ptr<transport::Reader<msg::ControllerTracePubSubType>> command_reader_;
  std::unique_ptr<transport::Reader<msg::PlantInfoPubSubType>> info_reader_;
  std::unique_ptr<transport::Reader<msg::SupervisorStatePubSubType>> state_reader_;
  std::unique_ptr<transport::Reader<msg::SupervisorEventPubSubType>> event_reader_;
  std::unique_ptr<transport::Reader<msg::ControllerStatusPubSubType>> status_reader_;
  std::unique_ptr<transport::Reader<msg::LoopStatsPubSubType>> stats_reader_;
};

}  // namespace maglev::dashboard
