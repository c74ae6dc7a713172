// The DDS side of every rig a gateway serves: a participant and a GatewayNode per rig.
#pragma once

#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "dashboard/gateway/gateway_node.h"
#include "dashboard/gateway/rig_set.h"
#include "transport/participant.h"

namespace maglev::dashboard {

/// The DDS side of every rig the gateway serves: per rig a Participant of its own in partition
/// "rig/NAME" (transport::Participant binds its one publisher and subscriber to one partition,
/// which keeps each rig's readers and request writer from ever matching another rig's peers)
/// and a GatewayNode feeding that rig's LiveRig, which it then adds to the RigSet. With
/// discover() it also serves every rig whose plant announces a plant/info writer: discovery
/// reports every remote writer with its partitions, whatever partition the watching participant
/// is in. New rigs are set up on a thread of its own, never on the Fast DDS discovery thread
/// that reported them (creating a participant from there would wait on discovery itself).
class RigFeeds {
 public:
  RigFeeds(transport::ParticipantConfig base, RigSet& rigs);
  RigFeeds(const RigFeeds&) = delete;
  RigFeeds& operator=(const RigFeeds&) = delete;
  ~RigFeeds();

  /// Serves rig `name` unless it is served already (returns false then). Throws what the
  /// participant throws.
  bool add(const std::string& name);

  /// Serves each rig discovery finds (a plant/info writer in partition "rig/NAME"), calling
  /// `on_new(NAME)` after it is added. Watches the first rig's participant, or with none one of
  /// its own.
  void discover(std::function<void(const std::string&)> on_new);

 private:
  struct Feed {
    std::unique_ptr<transport::Participant> participant;
    std::unique_ptr<GatewayNode> node;  // after the participant: destroyed before it
  };

  void add_discovered();

  const transport::ParticipantConfig base_;
  RigSet& rigs_;
  std::mutex feeds_mutex_;  // add() from main and from the adder thread
  std::vector<Feed> feeds_;
  std::unique_ptr<transport::Participant> discovery_only_;
  transport::Participant* watcher_ = nullptr;  // whose discovery discover() watches
  std::function<void(const std::string&)> on_new_;
  int watch_handle_ = -1;
  std::mutex queue_mutex_;
  std::condition_variable queue_wake_;
  std::deque<std::string> queue_;
  bool stop_ = false;
  std::thread adder_;
};

}  // namespace maglev::dashboard
