// What the supervisor knows about each controller process on the rig: its last status and
// whether it is still alive (not to be confused with config/controller_registry.h, the
// registry of controller types).
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "transport/wire_types.h"

namespace maglev::supervisor {

/// The last ControllerStatus of one controller and when it arrived (wall clock).
struct ControllerRecord {
  std::string id;
  std::uint32_t key = 0;
  std::uint32_t state = 0;  ///< CONTROLLER_STATE_*
  bool tracking = false;
  bool shadow_ok = false;
  std::uint32_t channel_count = 0;  ///< channels its law commands (ControllerStatus)
  std::int64_t received_wall_ns = 0;
  std::string origin;                    ///< "host:pid" of the process answering for the id
  std::int64_t claim_since_wall_ns = 0;  ///< since when it holds the id (sender's wall clock)
};

/// What update() made of a status.
struct StatusVerdict {
  enum Kind {
    kAccepted,          ///< the holder's own status, or the first of the id
    kTakenOver,         ///< another process now answers for the id (the holder was lost or younger)
    kRefusedDuplicate,  ///< another process with the id of a live, older holder: ignored
  } kind = kAccepted;
  std::string holder_origin;   ///< who answers for the id after this status
  std::string other_origin;    ///< kTakenOver: the previous holder; kRefused: the refused process
  bool previous_lost = false;  ///< kTakenOver: the previous holder had fallen silent
};

/// Liveness of controllers by the age of their last status. A controller is alive
/// while its newest ControllerStatus is younger than the lost timeout; statuses come
/// at ~10 Hz, so the timeout (default 0.5 s) tolerates a few lost or late ones. The
/// tracker judges by receipt time on the supervisor's own wall clock, never by the
/// sender's timestamps, so clock offsets between hosts do not matter.
class ControllerLiveness {
 public:
  explicit ControllerLiveness(double lost_timeout_s)
      : lost_timeout_ns_(static_cast<std::int64_t>(lost_timeout_s * 1e9)) {}

  /// Records a status. Of two processes with one id (their `origin`s differ) only one is the
  /// controller: the holder keeps the id while it is alive unless the other's claim is older
  /// (the rule controller_node/id_claim.h applies on their side, so both agree on the holder);
  /// a lost holder is replaced by whoever reports next. A status without origin is the holder's.
  StatusVerdict update(const msg::ControllerStatus& status, std::int64_t now_wall_ns);

  const ControllerRecord* find(const std::string& id) const;
  bool alive(const std::string& id, std::int64_t now_wall_ns) const;
  /// Age of the newest status of `id` [ns]; nullopt if never heard of.
  std::optional<std::int64_t> age_ns(const std::string& id, std::int64_t now_wall_ns) const;
  /// Why `id` may not drive the coils now, or nullopt if it may: alive, tracking (when
  /// `require_tracking`; ARM only needs a live controller with an ok shadow command,
  /// a switch also needs it tracking), its shadow command finite and within limits,
  /// not in FAULT, and, when `plant_channels` > 0 (PlantInfo heard), a law for that many
  /// channels.
  std::optional<std::string> unfit_reason(const std::string& id, std::int64_t now_wall_ns,
                                          bool require_tracking = true,
                                          std::uint32_t plant_channels = 0) const;
  /// Keys of every alive controller, sorted (at most MAX_LOCKSTEP_WAIT_KEYS, the directive's
  /// bound).
  std::vector<std::uint32_t> live_keys(std::int64_t now_wall_ns) const;
  /// The id whose key is `key` among those ever seen ("" if none).
  std::string id_of_key(std::uint32_t key) const {
    for (const auto& [id, record] : controllers_) {
      if (transport::controller_key(id) == key) return id;
    }
    return {};
  }

 private:
  std::int64_t lost_timeout_ns_;
  std::map<std::string, ControllerRecord> controllers_;
};

}  // namespace maglev::supervisor
