// A single-writer value shared with a real-time reader without locks.
#pragma once

#include <atomic>
#include <cstdint>
#include <type_traits>

namespace maglev::plant_server {

/// Seqlock around a trivially copyable value: the (non-real-time) writer never waits, the
/// 10 kHz reader copies the value and retries only if a write overlapped its copy. Used
/// for the supervisor directive, which changes a few times per experiment and is read
/// every tick.
template <class T>
class Seqlock {
  static_assert(std::is_trivially_copyable_v<T>);

 public:
  void store(const T& value) {
    const std::uint32_t v = version_.load(std::memory_order_relaxed);
    version_.store(v + 1, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_release);
    value_ = value;
    version_.store(v + 2, std::memory_order_release);
  }

  /// Copies the newest value; returns its version (0 = never stored).
  std::uint32_t load(T& out) const {
    for (;;) {
      const std::uint32_t before = version_.load(std::memory_order_acquire);
      if (before & 1u) continue;
      out = value_;
      std::atomic_thread_fence(std::memory_order_acquire);
      if (version_.load(std::memory_order_relaxed) == before) return before;
    }
  }

 private:
  std::atomic<std::uint32_t> version_{0};
  T value_{};
};

}  // namespace maglev::plant_server
