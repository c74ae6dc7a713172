// Noticing that this process did not run for a while, and when to re-announce its endpoints.
#pragma once

#include <array>
#include <cstddef>

namespace maglev::transport {

/// Tells a process that it was stopped or starved (SIGSTOP, a debugger, a host that did not
/// schedule it) from the gaps between the wake-ups of a thread that sleeps a short period, and
/// when to re-announce its DDS endpoints afterwards. Why re-announce: peers drop a participant
/// whose lease ran out, while the stopped process, reading their queued announcements before its
/// own lease check runs, keeps them; their re-discovery of its endpoints then rests on one
/// initial ACKNACK beating a heartbeat in Fast DDS 2.9 (WriterProxy::perform_initial_ack_nack),
/// and a peer that loses that race never matches them again: its endpoint-discovery reader waits
/// forever for announcements the process's writer counts as acknowledged. A re-announcement
/// replaces every one of them with a new one (EDPSimple removes the same instance's old change),
/// so the waiting reader learns the old ones are gone and takes the new ones (all of them: a
/// disposal of an endpoint deleted earlier would stay behind, and the project's processes delete
/// theirs only at exit). Two of them, 1 s
/// and 3 s after the resume (defaults), cover a peer that re-discovers late. Pure logic on a
/// monotonic time in seconds, so tests drive it without stopping anything.
class StallWatch {
 public:
  struct Options {
    /// A gap between wake-ups longer than this is a stall [s]; half the 2 s participant lease
    /// (deploy/profiles), so every stall a peer could have dropped us for is seen.
    double stall_s = 1.0;
    /// When to re-announce, after the wake-up that saw the stall [s].
    std::array<double, 2> reannounce_after_s{1.0, 3.0};
  };

  StallWatch() = default;
  explicit StallWatch(Options options) : options_(options) {}

  /// Records a wake-up at `now_s`; returns the stall that ended with it [s], or 0. A new stall
  /// restarts the re-announcement schedule.
  double observe(double now_s) {
    double stall_s = 0.0;
    if (seen_ && now_s - last_s_ > options_.stall_s) {
      stall_s = now_s - last_s_;
      for (std::size_t i = 0; i < due_s_.size(); ++i) {
        due_s_[i] = now_s + options_.reannounce_after_s[i];
      }
      next_ = 0;
      ++stalls_;
    }
    seen_ = true;
    last_s_ = now_s;
    return stall_s;
  }

  /// True once for each scheduled re-announcement that is due at `now_s`.
  bool reannounce_due(double now_s) {
    if (stalls_ == 0 || next_ >= due_s_.size() || now_s < due_s_[next_]) return false;
    ++next_;
    return true;
  }

  /// Stalls seen so far.
  std::size_t stalls() const { return stalls_; }

 private:
  Options options_;
  bool seen_ = false;
  double last_s_ = 0.0;
  std::array<double, 2> due_s_{};
  std::size_t next_ = 0;
  std::size_t stalls_ = 0;
};

}  // namespace maglev::transport
