// Timing helpers for the 10 kHz loops: an absolute CLOCK_MONOTONIC schedule and the
// real-time knobs (SCHED_FIFO, mlockall, CPU affinity).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace maglev::transport {

/// CLOCK_MONOTONIC now [ns].
std::int64_t monotonic_ns();
/// CLOCK_REALTIME now [ns] (wall clock, for records people read).
std::int64_t wall_clock_ns();

/// Sleeps until the absolute CLOCK_MONOTONIC time `deadline_ns` (clock_nanosleep with
/// TIMER_ABSTIME, so a late wake-up does not shift the rest of the schedule). With
/// `spin_ns` > 0 it sleeps only until deadline − spin_ns and busy-waits the rest: on
/// machines whose timer wake-up latency is a sizeable part of the 100 us period (virtual
/// machines: 30–100 us) this is what keeps a 10 kHz loop on time, at the cost of CPU.
void sleep_until_ns(std::int64_t deadline_ns, std::int64_t spin_ns = 0);

/// Real-time settings for a loop process. Apply them on the main thread before the
/// DDS participant is created: Fast DDS 2.9 threads inherit the creator's policy.
struct RealtimeOptions {
  bool sched_fifo = false;
  int fifo_priority = 80;  // 1..99
  bool lock_memory = false;
  int cpu = -1;  // pin the calling thread to this CPU; -1 leaves affinity alone
  // Timer slack of the calling thread (and the threads it creates) [ns]. Linux's default
  // of 50 us would make every SCHED_OTHER wake-up of a 100 us loop half a period late.
  long timer_slack_ns = 1;
};

/// Applies `options` to the calling thread/process. Returns an empty string on
/// success, otherwise what could not be applied and why (e.g. missing CAP_SYS_NICE);
/// the caller decides whether that is fatal.
std::string apply_realtime(const RealtimeOptions& options);

/// Whether the calling thread currently runs under SCHED_FIFO.
bool running_sched_fifo();

/// Under SCHED_OTHER, asks the scheduler (EEVDF, Linux >= 6.12, no privilege needed) for a time
/// slice of `slice_ns` for the calling thread alone. A shorter slice than its neighbours' (the
/// kernel's default is ~3 ms) gives the thread an earlier virtual deadline, so when it wakes it
/// preempts a CPU-bound neighbour instead of queueing behind it: what a 10 kHz thread that runs
/// a few microseconds per wake-up wants. Clamped by the kernel to 0.1..100 ms. Returns an empty
/// string, or why it could not be set (an older kernel ignores it or says EINVAL). A thread that
/// is not SCHED_OTHER (SCHED_FIFO with --sched-fifo) is left as it is.
std::string set_thread_slice(std::int64_t slice_ns);

/// For the processes that receive the trace topics (supervisor, maglev-recorder): every heap
/// block of `min_bytes` or more gets a mapping of its own, returned to the system when freed.
/// A trace payload (up to ~50 KB, allocated on arrival, freed once taken) otherwise comes from
/// an allocator arena that keeps each backlog's high-water mark for the life of the process:
/// resident memory stepping up for good after every burst (the soak). Costs an mmap/munmap per
/// such block, a few hundred a second at 10 kHz.
void map_large_blocks_individually(std::size_t min_bytes = 32 * 1024);

/// Gives the pages of free heap memory back to the system (malloc_trim: every arena, also free
/// pages below the top). The smaller blocks of a backlog (DDS history entries, queued items)
/// leave free holes that a long-lived block at the arena's top keeps resident: a step in
/// resident memory after each burst that never comes back (the soak, stop 25). Takes each
/// arena's lock for a moment, so call it from a thread that is not on a loop path, every few
/// seconds (the supervisor's and maglev-recorder's main thread, every 10 s).
void return_free_heap_pages();

}  // namespace maglev::transport
