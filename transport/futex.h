// Futex wait and wake on a 32-bit atomic, private to a process or in shared memory.
#pragma once

#include <atomic>
#include <cstdint>

namespace maglev::transport {

static_assert(sizeof(std::atomic<std::uint32_t>) == 4 &&
                  std::atomic<std::uint32_t>::is_always_lock_free,
              "a futex word is a plain 32-bit integer");

/// Sleeps while `*word == expected`, at most `timeout_ns` (< 0: no limit). Returns at once if
/// the word already differs; may return spuriously, so callers re-check their condition. Not
/// FUTEX_PRIVATE: the word may live in memory mapped by several processes (transport/
/// loop_channel.h), where the kernel keys it by file and offset. Holds no lock: a waker that dies
/// leaves nothing behind but a word that never changes, i.e. a timeout.
void futex_wait(std::atomic<std::uint32_t>& word, std::uint32_t expected, std::int64_t timeout_ns);

/// Wakes up to `count` waiters on `word` (one system call, ~0.7 us on this VM with none waiting).
void futex_wake(std::atomic<std::uint32_t>& word, int count);

/// As futex_wait and futex_wake, for waiters of a class: a wake with `bits` reaches only the
/// waiters whose `bits` share a bit with it (FUTEX_WAIT_BITSET / FUTEX_WAKE_BITSET).
void futex_wait_bits(std::atomic<std::uint32_t>& word, std::uint32_t expected,
                     std::int64_t timeout_ns, std::uint32_t bits);
void futex_wake_bits(std::atomic<std::uint32_t>& word, int count, std::uint32_t bits);

}  // namespace maglev::transport
