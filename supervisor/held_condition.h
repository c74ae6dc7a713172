// "Condition true for longer than d", the shape of every duration-based trip.
#pragma once

#include <cstdint>
#include <optional>

namespace maglev::supervisor {

/// Tracks how long a condition has held without interruption, in plant time. A trip
/// that fired on a single bad sample would trip on every sensor glitch; requiring the
/// condition for a duration is the usual debounce, and measuring it in the plant's
/// t_ns (not wall time) makes lockstep runs trip after the same simulated interval as
/// real-time ones.
class HeldCondition {
 public:
  explicit HeldCondition(double duration_s = 0.0)
      : duration_ns_(static_cast<std::int64_t>(duration_s * 1e9)) {}

  /// Feeds one observation at plant time `t_ns`; true when the condition has now held
  /// for strictly longer than the duration.
  bool update(bool condition, std::int64_t t_ns) {
    if (!condition) {
      since_ns_.reset();
      return false;
    }
    if (!since_ns_) since_ns_ = t_ns;
    return t_ns - *since_ns_ > duration_ns_ || (duration_ns_ == 0);
  }
  void reset() { since_ns_.reset(); }
  /// How long the condition has held [s] (0 when it does not hold).
  double held_s(std::int64_t t_ns) const {
    return since_ns_ ? static_cast<double>(t_ns - *since_ns_) * 1e-9 : 0.0;
  }

 private:
  std::int64_t duration_ns_;
  std::optional<std::int64_t> since_ns_;
};

}  // namespace maglev::supervisor
