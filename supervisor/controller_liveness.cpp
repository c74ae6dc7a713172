#include "supervisor/controller_liveness.h"

#include <algorithm>
#include <cstdio>

namespace maglev::supervisor {

StatusVerdict ControllerLiveness::update(const msg::ControllerStatus& status,
                                         std::int64_t now_wall_ns) {
  const std::string id = status.controller_id().to_string();
  StatusVerdict verdict;
  if (id.empty()) return verdict;
  const std::string origin = status.origin().to_string();
  const auto existing = controllers_.find(id);
  if (existing != controllers_.end() && !origin.empty() && !existing->second.origin.empty() &&
      origin != existing->second.origin) {
    const auto& holder = existing->second;
    const bool holder_older =
        holder.claim_since_wall_ns < status.claim_since_wall_ns() ||
        (holder.claim_since_wall_ns == status.claim_since_wall_ns() && holder.origin < origin);
    const bool holder_alive = alive(id, now_wall_ns);
    if (holder_alive && holder_older) {
      verdict.kind = StatusVerdict::kRefusedDuplicate;
      verdict.holder_origin = holder.origin;
      verdict.other_origin = origin;
      return verdict;
    }
    verdict.kind = StatusVerdict::kTakenOver;
    verdict.other_origin = holder.origin;
    verdict.previous_lost = !holder_alive;
  }
  verdict.holder_origin = origin;
  auto& record = controllers_[id];
  record.id = id;
  record.origin = origin;
  record.claim_since_wall_ns = status.claim_since_wall_ns();
  record.key =
      status.controller_key() != 0 ? status.controller_key() : transport::controller_key(id);
  record.state = status.state();
  record.tracking = status.tracking();
  record.channel_count = status.channel_count();
  record.shadow_ok = status.shadow_ok();
  record.received_wall_ns = now_wall_ns;
  return verdict;
}

const ControllerRecord* ControllerLiveness::find(const std::string& id) const {
  const auto it = controllers_.find(id);
  return it == controllers_.end() ? nullptr : &it->second;
}

std::optional<std::int64_t> ControllerLiveness::age_ns(const std::string& id,
                                                       std::int64_t now_wall_ns) const {
  const auto* record = find(id);
  if (record == nullptr) return std::nullopt;
  return now_wall_ns - record->received_wall_ns;
}

bool ControllerLiveness::alive(const std::string& id, std::int64_t now_wall_ns) const {
  const auto age = age_ns(id, now_wall_ns);
  return age && *age <= lost_timeout_ns_;
}

std::optional<std::string> ControllerLiveness::unfit_reason(const std::string& id,
                                                            std::int64_t now_wall_ns,
                                                            bool require_tracking,
                                                            std::uint32_t plant_channels) const {
  const auto* record = find(id);
  if (record == nullptr) return "controller '" + id + "' is not alive (never heard from)";
  if (!alive(id, now_wall_ns)) {
    char age[32];
    std::snprintf(age, sizeof age, "%.2f",
                  static_cast<double>(now_wall_ns - record->received_wall_ns) * 1e-9);
    return "controller '" + id + "' is not alive (last status " + age + " s ago)";
  }
  if (record->state == msg::CONTROLLER_STATE_FAULT) return "controller '" + id + "' reports FAULT";
  if (plant_channels > 0 && record->channel_count != plant_channels) {
    // A law for another rig's channel count would drive some coils from nothing.
    return "controller '" + id + "' commands " + std::to_string(record->channel_count) +
           " channel(s), the plant has " + std::to_string(plant_channels);
  }
  if (require_tracking && !record->tracking)
    return "controller '" + id + "' is not tracking the plant";
  if (!record->shadow_ok) {
    return "controller '" + id + "' shadow command is not ok (not finite or outside its limits)";
  }
  return std::nullopt;
}

std::vector<std::uint32_t> ControllerLiveness::live_keys(std::int64_t now_wall_ns) const {
  std::vector<std::uint32_t> keys;
  for (const auto& [id, record] : controllers_) {
    if (alive(id, now_wall_ns)) keys.push_back(record.key);
  }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  if (keys.size() > msg::MAX_LOCKSTEP_WAIT_KEYS) keys.resize(msg::MAX_LOCKSTEP_WAIT_KEYS);
  return keys;
}

}  // namespace maglev::supervisor
