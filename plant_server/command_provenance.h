// Who may drive this plant: which participant answers for each controller key, and which
// supervisor directs it.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <mutex>

#include "transport/seqlock.h"

namespace maglev::plant_server {

/// The plant's rule of provenance, without DDS Security: a controller key belongs to the
/// participant that first announced itself for it (its ControllerStatus, or its first command
/// over DDS), and the plant takes that key's commands from that participant only; directives and
/// heartbeats come from one supervisor, the first the plant heard. A binding passes to another
/// claimant only once its owner has been silent for the lost timeout (a killed or stopped
/// process, which the supervisor counts lost as well), or at once when discovery says the owner's
/// participant is gone. A second claimant of a live binding is refused and counted, and the last
/// refusal is kept for LoopStats, so the supervisor can say who was refused. Without Security a
/// participant's GUID prefix is what it says it is: this stops honest mistakes (a second
/// controller with the same id, a second supervisor or a test rig on the same domain and
/// partition) and makes a forger's attempts visible; Security (deploy/security) makes the prefix
/// an authenticated identity. Listener threads claim (under a mutex no loop thread waits on);
/// the loop thread checks lock-free and binds a key only if the mutex is free at that moment.
class CommandProvenance {
 public:
  using Origin = std::array<std::uint8_t, 12>;  ///< a DDS participant's GUID prefix
  static constexpr int kKeys = 16;

  enum class Verdict {
    kBound,    ///< unbound (or its owner lost): bound to this claimant now
    kOwner,    ///< the owner, as before
    kRefused,  ///< bound to another participant that is still alive: refused, counted
    kFull,     ///< more keys than the table holds: refused, counted
    kBusy,     ///< loop thread only: the table was being written; try at the next tick
    kStale,    ///< a directive not newer than the last one taken: a replay (counted) or a
               ///< duplicate of the last one (not counted); nothing is taken, nothing bound
  };
  /// What was refused last (for LoopStats).
  struct Refusal {
    Origin origin{};
    std::uint32_t key = 0;  ///< 0: a directive or heartbeat
  };

  /// `controller_lost_after_ns`: silence after which a key may pass to another participant
  /// (the supervisor's "controller lost" default, 0.5 s); `supervisor_lost_after_ns`: the same
  /// for the supervisor (the guard's supervisor timeout).
  CommandProvenance(std::int64_t controller_lost_after_ns, std::int64_t supervisor_lost_after_ns);

  /// A ControllerStatus or a DDS command of `key` from `from` (listener threads). A refused
  /// status counts as a refused claim; a refused command as a refused command.
  Verdict on_controller_status(std::uint32_t key, const Origin& from, std::int64_t now_ns);
  Verdict on_dds_command(std::uint32_t key, const Origin& from, std::int64_t now_ns);
  /// The loop thread, for a command it read from the loop channel (posted by the controller's
  /// process itself, which wrote `from`): lock-free unless the key is unbound. `sample_seq`
  /// counts one refusal per command, however often the loop reads it.
  Verdict on_loop_command(std::uint32_t key, const Origin& from, std::uint64_t sample_seq,
                          std::int64_t now_ns) noexcept;

  /// A SupervisorState (heartbeat) from `from` (listener threads).
  Verdict on_supervisor(const Origin& from, std::int64_t now_ns);
  /// A SupervisorDirective from `from` (the directive listener): the bound supervisor's (or
  /// the first, or the next once the bound one is lost), and newer than every directive taken
  /// so far. The supervisor seeds directive_seq from the wall clock, so a restarted one starts
  /// above what the plant saw, while a directive replayed from a capture, whoever sends it, is
  /// never taken again: it could otherwise overwrite a newer one before the loop read it.
  Verdict on_directive(const Origin& from, std::uint64_t directive_seq, std::int64_t now_ns);
  /// A directive or heartbeat from a participant that may not direct this plant at all (under
  /// Security, an identity whose role is not "supervisor"): counted as a refused directive.
  void refuse_directive(const Origin& from);

  /// Discovery: `who`'s participant left; its keys and its supervisor binding are released.
  void on_participant_lost(const Origin& who);

  std::uint64_t commands_refused() const {
    return commands_refused_.load(std::memory_order_relaxed);
  }
  std::uint64_t claims_refused() const { return claims_refused_.load(std::memory_order_relaxed); }
  std::uint64_t directives_refused() const {
    return directives_refused_.load(std::memory_order_relaxed);
  }
  Refusal last_refusal() const;
  /// The same for the loop thread: a few attempts, false (and `out` untouched) if a refusal
  /// was being written meanwhile.
  bool try_last_refusal(Refusal& out) const noexcept;
  /// The participant a key is bound to; false if unbound.
  bool owner_of(std::uint32_t key, Origin& out) const;
  bool supervisor(Origin& out) const;

 private:
  struct Binding {
    Origin origin{};
    bool bound = false;
  };
  struct Slot {
    std::atomic<std::uint32_t> key{0};
    transport::Seqlock<Binding> binding;  // written under mutex_, read by the loop lock-free
    std::int64_t last_heard_ns = 0;       // under mutex_
    std::uint64_t last_refused_seq = 0;   // loop thread only
  };

  Verdict claim_locked(std::uint32_t key, const Origin& from, std::int64_t now_ns);
  Verdict supervisor_locked(const Origin& from, std::int64_t now_ns);
  Slot* find(std::uint32_t key) noexcept;
  const Slot* find(std::uint32_t key) const noexcept;
  void refused(std::atomic<std::uint64_t>& counter, std::uint32_t key, const Origin& from) noexcept;

  const std::int64_t controller_lost_after_ns_;
  const std::int64_t supervisor_lost_after_ns_;
  mutable std::mutex mutex_;
  std::array<Slot, kKeys> slots_;
  Binding supervisor_;                    // under mutex_
  std::int64_t supervisor_heard_ns_ = 0;  // under mutex_
  std::uint64_t last_directive_seq_ = 0;  // under mutex_: the newest directive taken
  std::atomic<std::uint64_t> commands_refused_{0};
  std::atomic<std::uint64_t> claims_refused_{0};
  std::atomic<std::uint64_t> directives_refused_{0};
  transport::Seqlock<Refusal> last_refusal_;
  std::atomic_flag refusal_writing_ = ATOMIC_FLAG_INIT;  // last_refusal_ has one writer at a time
};

}  // namespace maglev::plant_server
