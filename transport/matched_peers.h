// Which remote endpoints a reader or writer is matched with, by GUID.
#pragma once

#include <fastdds/rtps/common/Guid.h>
#include <fastdds/rtps/common/InstanceHandle.h>

#include <algorithm>
#include <mutex>
#include <vector>

namespace maglev::transport {

/// The GUIDs of the endpoints a DataReader or DataWriter is matched with, kept from its
/// (subscription|publication)_matched callbacks (Fast DDS 2.9 does not implement
/// get_matched_subscriptions/publications). Lets a client wait for one particular process's
/// reader rather than for any: a request written on the first match may reach only a recorder
/// that also reads the topic, and a volatile topic never repeats it to the supervisor matched
/// a moment later. Guarded by a mutex that only matching (rare, never on the 10 kHz path) takes.
class MatchedPeers {
 public:
  using Guid = eprosima::fastrtps::rtps::GUID_t;
  using GuidPrefix = eprosima::fastrtps::rtps::GuidPrefix_t;

  /// `change`: the status's current_count_change (+1 matched, -1 unmatched).
  void update(const eprosima::fastrtps::rtps::InstanceHandle_t& handle, int change) {
    const Guid guid = eprosima::fastrtps::rtps::iHandle2GUID(handle);
    std::lock_guard lock(mutex_);
    const auto at = std::find(guids_.begin(), guids_.end(), guid);
    if (change > 0 && at == guids_.end()) guids_.push_back(guid);
    if (change < 0 && at != guids_.end()) guids_.erase(at);
  }
  /// The participants (GUID prefixes) of the matched endpoints.
  std::vector<GuidPrefix> participants() const {
    std::lock_guard lock(mutex_);
    std::vector<GuidPrefix> prefixes;
    for (const auto& g : guids_) prefixes.push_back(g.guidPrefix);
    return prefixes;
  }
  bool matched_with(const GuidPrefix& participant) const {
    std::lock_guard lock(mutex_);
    return std::any_of(guids_.begin(), guids_.end(),
                       [&](const Guid& g) { return g.guidPrefix == participant; });
  }

 private:
  mutable std::mutex mutex_;
  std::vector<Guid> guids_;
};

}  // namespace maglev::transport
