// Allocation-free latency histogram for loop timing (round trip, lateness, compute).
#pragma once

#include <array>
#include <bit>
#include <cstdint>

namespace maglev::transport {

/// Log-linear histogram of non-negative durations in nanoseconds: 64 sub-buckets per
/// power of two (relative resolution better than 1.6 %), range 0 .. 2^40 ns. record()
/// is a few instructions and never allocates, so the loop can call it every tick;
/// percentiles are read by the stats thread from a copy.
class LatencyHistogram {
 public:
  void record(std::int64_t value_ns) {
    const std::uint64_t v = value_ns < 0 ? 0 : static_cast<std::uint64_t>(value_ns);
    ++counts_[bucket(v)];
    ++count_;
    if (v > max_ns_) max_ns_ = v;
  }
  void reset() { *this = LatencyHistogram{}; }
  std::uint64_t count() const { return count_; }
  double max_ns() const { return static_cast<double>(max_ns_); }

  /// Value at quantile q in [0,1] (upper edge of the bucket holding it); 0 when empty.
  double percentile_ns(double q) const {
    if (count_ == 0) return 0.0;
    const auto rank = static_cast<std::uint64_t>(q * static_cast<double>(count_ - 1)) + 1;
    std::uint64_t seen = 0;
    for (std::size_t i = 0; i < counts_.size(); ++i) {
      seen += counts_[i];
      if (seen >= rank) {
        const double upper = static_cast<double>(bucket_upper(i));
        return upper < static_cast<double>(max_ns_) ? upper : static_cast<double>(max_ns_);
      }
    }
    return static_cast<double>(max_ns_);
  }

 private:
  static constexpr int kSubBits = 6;
  static constexpr std::size_t kSub = 1u << kSubBits;
  static constexpr int kMaxExp = 40;
  static constexpr std::size_t kBuckets = kSub + (kMaxExp - kSubBits) * kSub + 1;

  static std::size_t bucket(std::uint64_t v) {
    if (v < kSub) return static_cast<std::size_t>(v);
    int exp = 63 - std::countl_zero(v);  // v in [2^exp, 2^(exp+1))
    if (exp >= kMaxExp) return kBuckets - 1;
    const std::uint64_t sub = (v >> (exp - kSubBits)) & (kSub - 1);
    return kSub + static_cast<std::size_t>(exp - kSubBits) * kSub + static_cast<std::size_t>(sub);
  }
  static std::uint64_t bucket_upper(std::size_t index) {
    if (index < kSub) return index;
    const std::size_t rel = index - kSub;
    const int exp = static_cast<int>(rel / kSub) + kSubBits;
    const std::uint64_t sub = rel % kSub;
    return ((kSub + sub + 1) << (exp - kSubBits)) - 1;
  }

  std::array<std::uint32_t, kBuckets> counts_{};
  std::uint64_t count_ = 0;
  std::uint64_t max_ns_ = 0;
};

}  // namespace maglev::transport
