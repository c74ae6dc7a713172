// Newest command per controller, handed from the DDS listener thread to the 10 kHz loop.
#pragma once

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>

#include "core/signals.h"
#include "transport/seqlock.h"

namespace maglev::plant_server {

/// One controller's newest command as the loop sees it.
struct ReceivedCommand {
  std::uint32_t controller_key = 0;
  std::uint64_t sample_seq = 0;
  std::int64_t received_ns = 0;  // CLOCK_MONOTONIC at receipt
  int channel_count = 0;
  core::ChannelArray voltage_v{};
};

/// Lock-free mailbox with one slot per controller key (up to kSlots controllers). The DDS
/// listener deposits every command it receives (post()); the loop reads the newest one of
/// any controller (read()) without ever waiting on the listener: each slot is a
/// transport::Seqlock, so a write never waits for a reader, and a read that keeps overlapping
/// writes gives up after a few attempts (the command is then not in yet). Slots are
/// claimed on a key's first command; commands beyond kSlots distinct keys are counted and
/// dropped. In lockstep and paced mode the loop also waits until a set of keys has answered a
/// given sample (wait_for()): it first polls the slots for a bounded time, then parks on a
/// condition variable; post() touches the mutex only while the loop is parked, so an answer
/// that arrives within the poll costs neither thread a wake-up (bench/README.md).
class CommandMailbox {
 public:
  static constexpr int kSlots = 16;

  /// Listener side. `now_ns` is the receipt time.
  void post(std::uint32_t key, std::uint64_t sample_seq, int channel_count, const double* voltage_v,
            std::int64_t now_ns) {
    Slot* slot = find_or_claim(key);
    if (slot == nullptr) {
      overflow_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    ReceivedCommand command;
    command.controller_key = key;
    command.sample_seq = sample_seq;
    command.received_ns = now_ns;
    command.channel_count = channel_count;
    for (int c = 0; c < core::kMaxChannels; ++c) {
      command.voltage_v[c] = c < channel_count ? voltage_v[c] : 0.0;
    }
    slot->command.store(command);
    // The fence pairs with the one after parked_ is set in wait_for(): either the loop sees this
    // command when it re-checks after parking, or this post sees parked_ and wakes it.
    std::atomic_thread_fence(std::memory_order_seq_cst);
    if (parked_.load(std::memory_order_relaxed)) {
      std::lock_guard lock(wait_mutex_);
      wait_cv_.notify_all();
    }
  }

  /// Loop side: the newest command of `key`; false if it never sent one (or, rarely, a write
  /// kept overlapping the read: the newest command is then not in yet).
  bool read(std::uint32_t key, ReceivedCommand& out) const {
    const Slot* slot = find(key);
    if (slot == nullptr) return false;
    // Bounded: the loop never spins on a listener thread that may have been preempted mid-write.
    constexpr int kAttempts = 4;
    std::uint64_t version = 0;
    for (int attempt = 0; attempt < kAttempts; ++attempt) {
      if (slot->command.try_load(out, &version)) return version != 0;
    }
    return false;
  }

  /// Newest sample_seq answered by `key` (0 if none).
  std::uint64_t answered_seq(std::uint32_t key) const {
    ReceivedCommand c;
    return read(key, c) ? c.sample_seq : 0;
  }

  /// Lockstep and paced: waits until `done()` holds or `timeout_ns` passes. Polls `done` for
  /// up to `poll_ns` first (no system call, no wake-up), then parks until a post; `done` is
  /// re-evaluated on every post. Returns done() at exit.
  template <class Predicate>
  bool wait_for(Predicate done, std::int64_t timeout_ns, std::int64_t poll_ns = 0) {
    const auto start = std::chrono::steady_clock::now();
    if (poll_ns > 0) {
      const auto poll_end = start + std::chrono::nanoseconds(std::min(poll_ns, timeout_ns));
      do {
        if (done()) return true;
        cpu_relax();
      } while (std::chrono::steady_clock::now() < poll_end);
    }
    std::unique_lock lock(wait_mutex_);
    parked_.store(true, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_seq_cst);
    const bool ok = wait_cv_.wait_until(lock, start + std::chrono::nanoseconds(timeout_ns), done);
    parked_.store(false, std::memory_order_relaxed);
    return ok;
  }

  std::uint64_t overflow_count() const { return overflow_.load(std::memory_order_relaxed); }

 private:
  struct Slot {
    std::atomic<std::uint32_t> key{0};
    transport::Seqlock<ReceivedCommand> command;
  };

  const Slot* find(std::uint32_t key) const {
    for (const Slot& slot : slots_) {
      const std::uint32_t k = slot.key.load(std::memory_order_acquire);
      if (k == key) return &slot;
      if (k == 0) return nullptr;
    }
    return nullptr;
  }
  Slot* find_or_claim(std::uint32_t key) {
    for (Slot& slot : slots_) {
      std::uint32_t k = slot.key.load(std::memory_order_acquire);
      if (k == key) return &slot;
      if (k == 0) {
        // Fast DDS may deliver from more than one listener thread; claim atomically.
        if (slot.key.compare_exchange_strong(k, key, std::memory_order_acq_rel)) return &slot;
        if (k == key) return &slot;
      }
    }
    return nullptr;
  }

  std::array<Slot, kSlots> slots_;
  std::atomic<std::uint64_t> overflow_{0};
  static void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#elif defined(__aarch64__)
    asm volatile("yield");
#endif
  }

  std::atomic<bool> parked_{false};
  std::mutex wait_mutex_;
  std::condition_variable wait_cv_;
};

}  // namespace maglev::plant_server
