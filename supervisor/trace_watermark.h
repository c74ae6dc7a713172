// How far the plant/trace a recorder has received reaches, so that a stop records what the plant
// published before it.
#pragma once

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>

namespace maglev::supervisor {

/// The newest source timestamp [ns, the plant's wall clock] of the plant/trace batches a
/// recorder has received. Readers of one writer see its batches in order, but different readers
/// see them at different moments: when a stop request arrives, the batches the plant published
/// just before it may still be on their way to this reader while another reader (an operator's
/// dashboard, a test's observer) has them. A recorder that closed its reader at once would lose
/// the last ~10 ms that everyone else saw; instead it waits, briefly, for a batch published after
/// the stop. The wait ends early when the plant is silent (landed in lockstep without
/// controllers, killed), so a stop never hangs on a plant that is gone. The trace callback runs
/// at the batch rate (~100 Hz), not on the 10 kHz path, so a mutex here contends with nothing.
class TraceWatermark {
 public:
  /// A batch published at `source_ns` was received.
  void on_trace(std::int64_t source_ns) {
    {
      std::lock_guard lock(mutex_);
      if (source_ns > newest_ns_) newest_ns_ = source_ns;
      ++batches_;
    }
    arrived_.notify_all();
  }

  /// Waits until a batch published at or after `stop_ns` has been received, at most `timeout`,
  /// and no longer than `quiet` after the last batch that arrived (a plant that stopped
  /// publishing). True when the recording reaches past `stop_ns`.
  bool wait_past(std::int64_t stop_ns, std::chrono::milliseconds timeout,
                 std::chrono::milliseconds quiet) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    std::unique_lock lock(mutex_);
    for (;;) {
      if (newest_ns_ >= stop_ns) return true;
      const std::uint64_t seen = batches_;
      const auto until = std::min(deadline, std::chrono::steady_clock::now() + quiet);
      arrived_.wait_until(lock, until, [&] { return batches_ != seen; });
      if (newest_ns_ >= stop_ns) return true;
      if (batches_ == seen || std::chrono::steady_clock::now() >= deadline) return false;
    }
  }

 private:
  std::mutex mutex_;
  std::condition_variable arrived_;
  std::int64_t newest_ns_ = INT64_MIN;
  std::uint64_t batches_ = 0;
};

/// What a stopping recorder does with a TraceWatermark: waits up to half a second for the plant's
/// batches to pass `stop_ns`, giving up after 100 ms without any (10 batch periods at real
/// time). The plant's clock stamps the batches and this one `stop_ns`; across hosts a clock
/// offset larger than the bound only makes the wait end at the bound.
inline void wait_for_trace_past(TraceWatermark& watermark, std::int64_t stop_ns) {
  using std::chrono::milliseconds;
  if (!watermark.wait_past(stop_ns, milliseconds(500), milliseconds(100))) {
    spdlog::info("stop: no plant/trace published after the stop arrived; recorded up to the last");
  }
}

}  // namespace maglev::supervisor
