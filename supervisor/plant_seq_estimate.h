// The plant's current tick as the supervisor can know it without reading the 10 kHz topic.
#pragma once

#include <algorithm>
#include <cstdint>

namespace maglev::supervisor {

/// Estimates the plant's current seq from plant/trace alone: the newest seq of the latest batch
/// (a batch holds ~100 ticks, so it trails the plant by up to a batch) extrapolated by the wall
/// time since that batch arrived, at the plant's measured tick rate (lockstep runs faster than
/// real time, paced slower; until a rate is measured, 1/Ts). The supervisor used to subscribe to
/// plant/sample for this, which cost it one wake-up and ~10 µs of CPU per tick, on the cores the
/// loop needs (bench/README.md). The estimate only has to be good to the switch lead: a switch
/// announced for a tick the plant has already passed still happens at its next tick, and the
/// supervisor then says so.
class PlantSeqEstimate {
 public:
  /// Ticks per second assumed before a rate is measured (from PlantInfo's sample period).
  void set_nominal_rate(double ticks_per_s) {
    if (ticks_per_s > 0.0) nominal_rate_ = ticks_per_s;
  }

  /// The newest seq of a plant/trace batch, received at wall_ns.
  void on_seq(std::uint64_t seq, std::int64_t wall_ns) {
    if (!have_latest_ || seq < latest_seq_) {  // first batch, or the plant restarted
      anchor_seq_ = seq;
      anchor_ns_ = wall_ns;
      measured_rate_ = 0.0;
    } else if (wall_ns - anchor_ns_ >= kRateSpan_ns) {
      measured_rate_ =
          static_cast<double>(seq - anchor_seq_) * 1e9 / static_cast<double>(wall_ns - anchor_ns_);
      anchor_seq_ = seq;
      anchor_ns_ = wall_ns;
    }
    have_latest_ = true;
    latest_seq_ = seq;
    latest_ns_ = wall_ns;
  }

  /// The plant's seq at wall_ns as far as can be told (0 before any batch).
  std::uint64_t at(std::int64_t wall_ns) const {
    if (!have_latest_) return 0;
    const std::int64_t elapsed_ns =
        std::clamp<std::int64_t>(wall_ns - latest_ns_, 0, kMaxExtrapolation_ns);
    const double rate = measured_rate_ > 0.0 ? measured_rate_ : nominal_rate_;
    return latest_seq_ + static_cast<std::uint64_t>(rate * static_cast<double>(elapsed_ns) * 1e-9);
  }

 private:
  // Long enough that batch jitter (a few ms) hardly moves the rate; short enough to follow a
  // plant that changes pace.
  static constexpr std::int64_t kRateSpan_ns = 200'000'000;
  // A trace that stopped is the plant-stale trip's business, not a reason to run ahead.
  static constexpr std::int64_t kMaxExtrapolation_ns = 500'000'000;

  double nominal_rate_ = 1e4;
  double measured_rate_ = 0.0;
  bool have_latest_ = false;
  std::uint64_t latest_seq_ = 0;
  std::int64_t latest_ns_ = 0;
  std::uint64_t anchor_seq_ = 0;
  std::int64_t anchor_ns_ = 0;
};

}  // namespace maglev::supervisor
