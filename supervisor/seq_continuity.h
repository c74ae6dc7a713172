// Counting lost plant ticks across plant/trace batches.
#pragma once

#include <cstdint>
#include <optional>

namespace maglev::supervisor {

/// Follows the plant's tick counter through the lossless trace and counts what is
/// missing, so that a recording states its own completeness instead of losing samples
/// silently. A gap is any discontinuity (next seq != last + 1); `missing` sums the
/// ticks skipped by forward gaps; `dropped_before` sums what the plant itself reported
/// as not enqueued (PlantTrace.dropped_before). A backwards jump (plant restarted)
/// counts as a gap but not as missing ticks.
class SeqContinuity {
 public:
  void observe_batch(std::uint64_t dropped_before) { dropped_before_ += dropped_before; }

  void observe(std::uint64_t seq) {
    if (!first_) {
      first_ = seq;
    } else if (seq != last_ + 1) {
      ++gaps_;
      if (seq > last_ + 1) missing_ += seq - last_ - 1;
    }
    last_ = seq;
    ++samples_;
  }

  std::optional<std::uint64_t> first() const { return first_; }
  std::uint64_t last() const { return last_; }
  std::uint64_t samples() const { return samples_; }
  std::uint64_t gaps() const { return gaps_; }
  std::uint64_t missing() const { return missing_; }
  std::uint64_t dropped_before() const { return dropped_before_; }

 private:
  std::optional<std::uint64_t> first_;
  std::uint64_t last_ = 0;
  std::uint64_t samples_ = 0;
  std::uint64_t gaps_ = 0;
  std::uint64_t missing_ = 0;
  std::uint64_t dropped_before_ = 0;
};

}  // namespace maglev::supervisor
