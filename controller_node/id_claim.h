// Which process may answer for a controller id: the rule two controller_nodes with the same id
// apply to each other, so a second one started by mistake never drives the coils.
#pragma once

#include <atomic>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>

#include "transport/wire_types.h"

namespace maglev::controller_node {

namespace wire = ::maglev::msg;

/// This process's claim on its controller id, published in every ControllerStatus as `origin`
/// ("host:pid") and `claim_since_wall_ns` (the wall time from which it has held the id without
/// a silence longer than `lost_after_s`, the supervisor's default "controller lost" timeout).
/// A status of the same id from another origin is a duplicate, and the younger claim yields.
/// A process first listens for `listen_s`, silent (no status, no command): one started while
/// the id is held hears the holder's status and yields before it ever answers. A process whose
/// status thread was silent past the lost timeout (SIGSTOP, a hung host) has lost its claim: the
/// rig counted it lost and may have replaced it; it goes silent and listens again, then claims
/// anew, younger than any replacement, so it yields to one. Both sides decide alike from the
/// same two messages, so exactly one keeps the id. The status thread calls on_publish, a DDS
/// listener thread on_status (both under a mutex); the sample path calls may_answer, lock-free.
class IdClaim {
 public:
  IdClaim(std::string id, std::string origin, std::int64_t started_wall_ns, double listen_s = 1.0,
          double lost_after_s = 0.5);

  /// The status thread, once per period: the claim to publish, or nullopt while listening.
  std::optional<std::int64_t> on_publish(std::int64_t now_wall_ns);
  /// A status seen on controller/status. Returns why this process must yield, if it must.
  std::optional<std::string> on_status(const wire::ControllerStatus& status,
                                       std::int64_t now_wall_ns);
  /// The sample path: whether this process may answer now (claimed, and its status thread not
  /// silent past the lost timeout, i.e. not just back from a stop the status thread has yet to
  /// notice).
  bool may_answer(std::int64_t now_wall_ns) const;
  /// The claim as it stands (for the last status of a process that yields).
  std::int64_t claim_since_wall_ns() const;

  const std::string& id() const { return id_; }
  const std::string& origin() const { return origin_; }

 private:
  bool lapsed(std::int64_t now_wall_ns) const {
    return now_wall_ns - last_turn_ns_.load(std::memory_order_acquire) > lost_after_ns_;
  }

  const std::string id_;
  const std::string origin_;
  const std::int64_t listen_ns_;
  const std::int64_t lost_after_ns_;
  mutable std::mutex mutex_;
  std::int64_t claim_since_ns_;
  std::int64_t listen_until_ns_;
  std::atomic<std::int64_t> last_turn_ns_;  // the status thread's last on_publish
  std::atomic<bool> answering_{false};
};

/// "host:pid" of this process, cut to the wire's bound.
std::string process_origin();

/// The wall clock [ns since the epoch]: claims are compared across hosts.
std::int64_t wall_now_ns();

}  // namespace maglev::controller_node
