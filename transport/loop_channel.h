// The two 10 kHz topics between the processes of one host, in shared memory of the project's
// own: no lock anywhere, one futex wake-up per direction (bench/README.md).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "transport/futex.h"
#include "transport/loop_clock.h"
#include "transport/seqlock.h"

namespace maglev::transport {

/// Channels per sample, as the wire's MAX_CHANNELS (wire_types.h checks they agree).
inline constexpr int kLoopChannels = 8;

/// plant/sample as it crosses the loop channel: the fields of wire::PlantSample in a plain,
/// trivially copyable struct (the generated class is not).
struct LoopSample {
  std::uint64_t seq = 0;  ///< tick index k
  std::int64_t t_ns = 0;  ///< plant time k*Ts [ns]
  std::array<double, kLoopChannels> gap_m{};
  std::array<double, kLoopChannels> coil_current_a{};
  std::array<double, kLoopChannels> reference_m{};
  std::array<double, kLoopChannels> applied_voltage_v{};
  std::uint32_t channel_count = 0;
  std::uint32_t active_controller_key = 0;
  std::uint32_t plant_mode = 0;
  std::uint32_t flags = 0;
};

/// One controller's newest answer as the plant reads it (controller/command plus its receipt
/// time), whichever way it came: over DDS (the plant's listener posts it) or over the loop
/// channel (the controller posts it itself).
struct LoopCommand {
  std::uint32_t controller_key = 0;
  std::int32_t channel_count = 0;
  std::uint64_t sample_seq = 0;
  std::int64_t received_ns = 0;  ///< CLOCK_MONOTONIC when it was posted [ns]
  std::int64_t compute_ns = 0;   ///< the controller's sample-to-answer time [ns]
  std::uint32_t flags = 0;       ///< COMMAND_FLAG_*
  /// The posting participant's GUID prefix, as it says: the plant takes a key's commands only
  /// from the participant it bound that key to (plant_server/command_provenance.h). Over DDS
  /// the plant's listener fills it in from the writer.
  std::array<std::uint8_t, 12> origin{};
  std::array<double, kLoopChannels> voltage_v{};
};

/// The newest command of each controller key, up to kSlots keys, in memory that may be shared
/// with the controllers' processes. Each slot is a Seqlock with one writer (the controller of
/// that key, or the plant's DDS listener on its behalf), claimed by compare-and-swap on the
/// key's first command and kept for the plant's life, so a restarted controller finds its
/// slot again. Nothing here can block the reader: a writer that dies mid-write leaves its slot
/// reading "not in yet" (a missed command, which the plant's guard handles) until it is
/// written again. The plant waits for answers (lockstep, paced) on a futex doorbell that a
/// poster rings only while the plant is parked, so an answer that arrives while the plant
/// polls costs no system call.
class CommandSlots {
 public:
  static constexpr int kSlots = 16;

  /// Writer side: stores `command` in its key's slot (claimed on first use) and wakes a parked
  /// reader. False, counted, when all slots belong to other keys.
  bool post(const LoopCommand& command) noexcept {
    Slot* slot = find_or_claim(command.controller_key);
    if (slot == nullptr) {
      overflow_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    slot->command.store(command);
    // Pairs with the fence in wait_for() after parked_ is set: either the reader sees this
    // command when it re-checks, or this post sees parked_ and rings.
    std::atomic_thread_fence(std::memory_order_seq_cst);
    if (parked_.load(std::memory_order_relaxed) != 0) {
      doorbell_.fetch_add(1, std::memory_order_release);
      futex_wake(doorbell_, 1);
    }
    return true;
  }

  /// Reader side: the newest command of `key`; false if it never sent one, or if writes kept
  /// overlapping the read (bounded: never a spin on a writer that may be preempted or dead).
  bool read(std::uint32_t key, LoopCommand& out) const noexcept {
    const Slot* slot = find(key);
    if (slot == nullptr) return false;
    constexpr int kAttempts = 4;
    std::uint64_t version = 0;
    for (int attempt = 0; attempt < kAttempts; ++attempt) {
      if (slot->command.try_load(out, &version)) return version != 0;
    }
    return false;
  }

  /// Waits until `done()` holds or `timeout_ns` passes: polls for up to `poll_ns` first (no
  /// system call, no wake-up), then parks on the doorbell; `done` is re-evaluated after every
  /// ring. One waiter at a time. Returns done() at exit.
  template <class Predicate>
  bool wait_for(Predicate done, std::int64_t timeout_ns, std::int64_t poll_ns = 0) {
    const std::int64_t start_ns = monotonic_ns();
    const std::int64_t deadline_ns = start_ns + timeout_ns;
    if (poll_ns > 0) {
      const std::int64_t poll_end_ns = start_ns + (poll_ns < timeout_ns ? poll_ns : timeout_ns);
      do {
        if (done()) return true;
        cpu_relax();
      } while (monotonic_ns() < poll_end_ns);
    }
    bool ok = false;
    for (;;) {
      parked_.store(1, std::memory_order_relaxed);
      std::atomic_thread_fence(std::memory_order_seq_cst);
      const std::uint32_t bell = doorbell_.load(std::memory_order_acquire);
      if (done()) {
        ok = true;
        break;
      }
      const std::int64_t now_ns = monotonic_ns();
      if (now_ns >= deadline_ns) break;
      futex_wait(doorbell_, bell, deadline_ns - now_ns);
    }
    parked_.store(0, std::memory_order_relaxed);
    return ok;
  }

  /// Commands dropped because every slot belonged to another key.
  std::uint64_t overflow_count() const noexcept {
    return overflow_.load(std::memory_order_relaxed);
  }

 private:
  struct Slot {
    std::atomic<std::uint32_t> key{0};
    Seqlock<LoopCommand> command;
  };

  const Slot* find(std::uint32_t key) const noexcept {
    for (const Slot& slot : slots_) {
      const std::uint32_t k = slot.key.load(std::memory_order_acquire);
      if (k == key) return &slot;
      if (k == 0) return nullptr;
    }
    return nullptr;
  }
  Slot* find_or_claim(std::uint32_t key) noexcept {
    if (key == 0) return nullptr;
    for (Slot& slot : slots_) {
      std::uint32_t k = slot.key.load(std::memory_order_acquire);
      if (k == key) return &slot;
      if (k == 0) {
        // Several writers (processes, DDS listener threads) may claim at once.
        if (slot.key.compare_exchange_strong(k, key, std::memory_order_acq_rel)) return &slot;
        if (k == key) return &slot;
      }
    }
    return nullptr;
  }
  static void cpu_relax() noexcept {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#elif defined(__aarch64__)
    asm volatile("yield");
#endif
  }

  std::array<Slot, kSlots> slots_;
  std::atomic<std::uint64_t> overflow_{0};
  alignas(64) std::atomic<std::uint32_t> doorbell_{0};
  std::atomic<std::uint32_t> parked_{0};
};

/// Where a rig's loop channel lives on this host: /dev/shm/maglev-loop.d<domain>.<rig>.
/// Throws std::invalid_argument for a rig name that is not [A-Za-z0-9_-]+.
std::string loop_channel_path(int domain, const std::string& rig);

struct LoopSegment;  // the shared layout (loop_channel.cpp)

/// The plant's end of its rig's loop channel: creates the shared segment (a file in /dev/shm,
/// mode 0660, set up under a temporary name and renamed into place so no reader sees it half
/// made), publishes each sample into it and reads commands from its CommandSlots. A segment
/// left by a plant that died is replaced; one whose plant is alive is refused (two plants on
/// one rig and domain would drive each other's controllers). Unlinked at destruction.
class LoopChannelHost {
 public:
  /// Throws std::runtime_error naming the path and the reason.
  LoopChannelHost(int domain, const std::string& rig);
  ~LoopChannelHost();
  LoopChannelHost(const LoopChannelHost&) = delete;
  LoopChannelHost& operator=(const LoopChannelHost&) = delete;

  /// Loop thread: the sample, then one futex wake of the waiting controllers (none if none
  /// waits): of the active one alone unless `wake_all` (it wakes the shadows once it answered;
  /// the next publish wakes them if it did not). Never blocks, never allocates.
  void publish(const LoopSample& sample, bool wake_all = true) noexcept {
    store(sample);
    wake(wake_all);
  }
  /// publish() in two steps, so the loop can drive the coils between them: the wake-up is a
  /// system call whose cost (and, under SCHED_OTHER, the woken controller preempting the plant)
  /// should not sit between a sample and its coil update. A controller that looks between the
  /// two already sees the sample.
  void store(const LoopSample& sample) noexcept;
  void wake(bool wake_all) noexcept;
  CommandSlots& commands() noexcept;
  /// Futex wake-up system calls made by store() and wake() (none when nobody waits).
  std::uint64_t wake_calls() const noexcept { return wake_calls_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  LoopSegment* segment_ = nullptr;
  std::uint32_t stored_count_ = 0;  ///< sample_count after the last store()
  std::uint64_t wake_calls_ = 0;
  unsigned long inode_ = 0;
};

/// A controller's end of a rig's loop channel: maps the segment of a live plant on this host,
/// waits for each new sample, and posts the controller's answers into the plant's
/// CommandSlots. If the plant dies or is replaced the samples stop; plant_gone() says so and
/// the owner opens the channel anew.
class LoopChannelClient {
 public:
  /// The channel of `rig` on `domain` if a live plant serves it here; null otherwise, with the
  /// reason in `*why` (no segment, a stale one, a layout of another version).
  static std::unique_ptr<LoopChannelClient> open(int domain, const std::string& rig,
                                                 std::string* why = nullptr);
  ~LoopChannelClient();
  LoopChannelClient(const LoopChannelClient&) = delete;
  LoopChannelClient& operator=(const LoopChannelClient&) = delete;

  /// Waits up to `timeout_ns` for a sample newer than the last one this returned (skipped ones
  /// are gone: keep last 1, as on DDS) and copies it into `out`. False on timeout.
  /// `active`: whether this controller is the one whose answer the plant applies (it is woken
  /// first; the others when it has answered, see wake_shadows()).
  bool next_sample(LoopSample& out, std::int64_t timeout_ns, bool active = false) noexcept;
  /// Posts an answer into the plant's slot of command.controller_key; false if no slot is free.
  bool post(const LoopCommand& command) noexcept;
  /// The active controller, after posting its answer: wakes the shadows for the same sample
  /// (once per sample, whoever does it first).
  void wake_shadows() noexcept;
  /// The plant process that made this segment has exited, or another segment took its path.
  bool plant_gone() const;
  int plant_pid() const;
  const std::string& path() const { return path_; }

 private:
  LoopChannelClient(std::string path, LoopSegment* segment, unsigned long inode);
  std::string path_;
  LoopSegment* segment_ = nullptr;
  unsigned long inode_ = 0;
  std::uint32_t seen_count_ = 0;
};

}  // namespace maglev::transport
