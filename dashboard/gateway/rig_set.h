// The rigs one gateway serves: each one's LiveFeed and where its browsers' messages go.
#pragma once

#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "dashboard/gateway/live_feed.h"

namespace maglev::dashboard {

/// One rig of a gateway: its name, its LiveFeed, and its GatewayNode's handler of its browsers'
/// messages (requests go to that rig's supervisor only, on its DDS partition).
struct LiveRig {
  using OnMessage = std::function<void(const LiveFeed::Client&, const std::string&)>;
  /// Ticks wait 0.1 s for the controllers' commands of them (LiveFeed): controller/trace
  /// batches come every 10 ms, a little after or before the plant's of the same ticks.
  explicit LiveRig(std::string rig_name) : name(std::move(rig_name)), feed(name, 0.1) {}
  const std::string name;
  LiveFeed feed;
  /// Set before the rig joins a RigSet and never after: the web thread calls it without a lock.
  OnMessage on_message;
};

/// The rigs a gateway serves, in the order they were added (the first is the default of
/// `/ws` without `?rig=`), shared by the web thread and whoever adds rigs (main at start; with
/// --all-rigs a thread adding each rig discovery finds). Rigs are never removed: a rig whose
/// processes went away keeps its last state, as a one-rig gateway does. Thread-safe; the rigs
/// are shared_ptrs so a browser's session keeps its rig's feed alive.
class RigSet {
 public:
  /// Adds `rig` unless one of its name is there already; returns whether it was added.
  bool add(std::shared_ptr<LiveRig> rig);
  /// The rig `name`, or for an empty name the default (the first); null if there is none.
  std::shared_ptr<LiveRig> find(std::string_view name) const;
  bool contains(std::string_view name) const;
  std::vector<std::shared_ptr<LiveRig>> all() const;
  std::vector<std::string> names() const;
  /// Browsers connected to all rigs together.
  std::size_t clients() const;
  /// Plot frames dropped for slow browsers, over every rig's connected clients.
  std::uint64_t frames_dropped() const;
  /// Controllers' commands that came too late to be plotted, over all rigs (LiveFeed).
  std::uint64_t commands_unplotted() const;

  /// `GET /api/rigs`: {"rigs":[{"name","plant_info":<its latest plant_info message or null>,
  /// "state":<its latest state message or null>,"clients":N}…]}.
  std::string rigs_json() const;
  /// The 404 text for `/ws?rig=NAME` of a rig not served: names it and the rigs that are.
  std::string unknown_rig_text(std::string_view name) const;

  /// A rig name the gateway accepts: 1..64 of [A-Za-z0-9._-]. Nothing that a URL would escape,
  /// and none of Fast DDS's partition wildcards (`*`, `?`, `[`): "rig/*" would match every rig.
  static bool valid_name(std::string_view name);
  /// The rig of DDS partition "rig/NAME" (ParticipantConfig), if NAME is valid_name().
  static std::optional<std::string> rig_of_partition(std::string_view partition);

 private:
  mutable std::mutex mutex_;
  std::vector<std::shared_ptr<LiveRig>> rigs_;
};

}  // namespace maglev::dashboard
