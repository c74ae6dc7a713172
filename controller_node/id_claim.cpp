#include "controller_node/id_claim.h"

#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>

namespace maglev::controller_node {
namespace {

std::string seconds_ago(std::int64_t since_ns, std::int64_t now_ns) {
  char text[48];
  std::snprintf(text, sizeof text, "%.1f s ago", static_cast<double>(now_ns - since_ns) * 1e-9);
  return text;
}

std::int64_t to_ns(double s) { return static_cast<std::int64_t>(s * 1e9); }

}  // namespace

IdClaim::IdClaim(std::string id, std::string origin, std::int64_t started_wall_ns, double listen_s,
                 double lost_after_s)
    : id_(std::move(id)),
      origin_(std::move(origin)),
      listen_ns_(to_ns(listen_s)),
      lost_after_ns_(to_ns(lost_after_s)),
      claim_since_ns_(started_wall_ns),
      listen_until_ns_(started_wall_ns + listen_ns_),
      last_turn_ns_(started_wall_ns) {}

std::optional<std::int64_t> IdClaim::on_publish(std::int64_t now) {
  std::lock_guard lock(mutex_);
  if (lapsed(now)) {
    // Silent past the lost timeout: the rig has counted this process lost, and whoever took
    // the id over since holds the older claim. Listen again before claiming anew.
    answering_.store(false, std::memory_order_release);
    claim_since_ns_ = now;
    listen_until_ns_ = now + listen_ns_;
  }
  last_turn_ns_.store(now, std::memory_order_release);
  if (now < listen_until_ns_) return std::nullopt;
  answering_.store(true, std::memory_order_release);
  return claim_since_ns_;
}

bool IdClaim::may_answer(std::int64_t now) const {
  return answering_.load(std::memory_order_acquire) && !lapsed(now);
}

std::int64_t IdClaim::claim_since_wall_ns() const {
  std::lock_guard lock(mutex_);
  return claim_since_ns_;
}

std::optional<std::string> IdClaim::on_status(const wire::ControllerStatus& status,
                                              std::int64_t now) {
  if (status.controller_id().to_string() != id_) return std::nullopt;
  const std::string other = status.origin().to_string();
  if (other.empty() || other == origin_) return std::nullopt;
  std::lock_guard lock(mutex_);
  const std::int64_t mine = lapsed(now) ? now : claim_since_ns_;
  const std::int64_t theirs = status.claim_since_wall_ns();
  const bool older = theirs < mine || (theirs == mine && other < origin_);
  if (!older) return std::nullopt;  // the other process yields
  answering_.store(false, std::memory_order_release);
  return "controller id '" + id_ + "' is already in use by the process at " + other + " (claimed " +
         seconds_ago(theirs, now) + "); this process at " + origin_ + " (claimed " +
         seconds_ago(mine, now) + ") yields";
}

std::string process_origin() {
  std::array<char, 256> host{};
  if (::gethostname(host.data(), host.size() - 1) != 0) host[0] = '\0';
  std::string origin = std::string(host.data()) + ":" + std::to_string(::getpid());
  if (origin.size() > wire::MAX_ORIGIN_LENGTH) {
    origin = origin.substr(origin.size() - wire::MAX_ORIGIN_LENGTH);  // keep the pid
  }
  return origin;
}

std::int64_t wall_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace maglev::controller_node
