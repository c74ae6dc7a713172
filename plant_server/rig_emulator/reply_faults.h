// The rig emulator's seeded fault injection on the replies it sends.
#pragma once

#include <cstdint>
#include <random>
#include <span>

namespace maglev::plant_server {

/// Fault rates of the emulated board's replies (each a probability per reply).
struct ReplyFaultRates {
  double drop = 0.0;       ///< the reply is not sent
  double corrupt = 0.0;    ///< one bit of the reply is flipped
  double duplicate = 0.0;  ///< the reply is sent twice
  double delay_us = 0.0;   ///< every sent reply waits this long first [us]
  std::uint64_t seed = 1;
};

/// What was injected so far; every fault maps to exactly one host counter (RIG_PROTOCOL.md).
struct ReplyFaultCounters {
  std::uint64_t replies = 0, dropped = 0, corrupted = 0, duplicated = 0, delayed = 0;
};

/// Decides the fate of each reply to a COMMAND frame: one uniform draw per reply picks at most
/// one fault (drop, corrupt, duplicate), so the host's accounting stays exact, and the draws
/// come from a seeded generator, so a run is reproducible. SYNC replies are not passed here:
/// the handshake, and with it the accounting, stays deterministic.
class ReplyFaults {
 public:
  /// std::invalid_argument when a rate is outside [0, 1] or the rates add up to more than 1.
  explicit ReplyFaults(const ReplyFaultRates& rates);

  /// Applies this reply's fault to `reply` in place (a corruption) and returns how many copies
  /// to send (0, 1 or 2).
  int apply(std::span<std::uint8_t> reply);
  /// Delay before sending a reply [ns] (0: none).
  std::int64_t delay_ns() const { return delay_ns_; }

  const ReplyFaultRates& rates() const { return rates_; }
  const ReplyFaultCounters& counters() const { return counters_; }

 private:
  ReplyFaultRates rates_;
  std::int64_t delay_ns_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  ReplyFaultCounters counters_;
};

}  // namespace maglev::plant_server
