// A single-writer value shared with readers (among them the 10 kHz loop) without locks.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace maglev::transport {

/// Sequence lock around a trivially copyable value, stored as relaxed atomic 64-bit words so
/// that a read overlapping a write is not a data race under the C++ memory model (a plain copy
/// of `T` would be, even though the version check throws the torn copy away). One writer at a
/// time: the writer never waits; a reader copies the words and keeps the copy only if the
/// version was even and unchanged around it (fences as in Boehm, "Can seqlocks get along with
/// programming language memory models?", 2012). The 10 kHz loop uses try_load(): a write in
/// progress at the instant of reading means the value is not there yet, never a spin on a
/// thread that may be preempted; non-real-time readers use load(), which retries.
template <class T>
class Seqlock {
  static_assert(std::is_trivially_copyable_v<T>, "a seqlock copies T word by word");
  static constexpr std::size_t kWords =
      (sizeof(T) + sizeof(std::uint64_t) - 1) / sizeof(std::uint64_t);
  using Words = std::array<std::uint64_t, kWords>;

 public:
  /// Holds a value-initialised T at version 0, so load() before any store() yields T{}.
  Seqlock() noexcept {
    const T empty{};
    Words words{};
    std::memcpy(words.data(), &empty, sizeof(T));
    for (std::size_t i = 0; i < kWords; ++i) words_[i].store(words[i], std::memory_order_relaxed);
  }
  Seqlock(const Seqlock&) = delete;
  Seqlock& operator=(const Seqlock&) = delete;

  /// Writer side (one writer at a time). In memory shared between processes a writer may die
  /// mid-write and leave the version odd: readers then see "not there yet" until the next
  /// writer, which starts from the next even version so that parity means what it says again.
  void store(const T& value) noexcept {
    Words words{};
    std::memcpy(words.data(), &value, sizeof(T));
    std::uint64_t version = version_.load(std::memory_order_relaxed);
    version += version & 1u;
    version_.store(version + 1, std::memory_order_relaxed);  // odd: a write is in progress
    std::atomic_thread_fence(std::memory_order_release);
    for (std::size_t i = 0; i < kWords; ++i) words_[i].store(words[i], std::memory_order_relaxed);
    version_.store(version + 2, std::memory_order_release);
  }

  /// One attempt: copies the newest value into `out` and returns true, or returns false (and
  /// leaves `out` alone) when a write overlapped. `version`, if given, receives the value's
  /// version (0: never stored; even otherwise).
  bool try_load(T& out, std::uint64_t* version = nullptr) const noexcept {
    const std::uint64_t before = version_.load(std::memory_order_acquire);
    if ((before & 1u) != 0) return false;
    Words words;
    for (std::size_t i = 0; i < kWords; ++i) words[i] = words_[i].load(std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_acquire);
    if (version_.load(std::memory_order_relaxed) != before) return false;
    std::memcpy(static_cast<void*>(&out), words.data(), sizeof(T));
    if (version != nullptr) *version = before;
    return true;
  }

  /// Copies the newest value, retrying while writes overlap; returns its version (0: never
  /// stored, `out` then holds a value-initialised T). For readers that may wait a little.
  std::uint64_t load(T& out) const noexcept {
    std::uint64_t version = 0;
    while (!try_load(out, &version)) {
    }
    return version;
  }

  /// Number of completed stores so far times two (0: never stored).
  std::uint64_t version() const noexcept {
    return version_.load(std::memory_order_acquire) & ~std::uint64_t{1};
  }

 private:
  std::atomic<std::uint64_t> version_{0};
  std::array<std::atomic<std::uint64_t>, kWords> words_;
};

}  // namespace maglev::transport
