// What happens when an exception escapes one of a process's threads that is not its own.
#pragma once

#include <atomic>
#include <chrono>
#include <csignal>
#include <functional>

namespace maglev::transport {

/// What a process does when one of its Fast DDS threads dies.
struct ThreadGuardOptions {
  /// Names the process in the log line, e.g. "plant_server".
  const char* process = "maglev";
  /// What the lost thread means for this process, finishing the log line.
  const char* consequence = "the process exits";
  /// How long to let the process's own logic act on the lost deliveries before stopping it.
  std::chrono::milliseconds grace{0};
  /// Raised after `grace`: the process's stop request. Null: SIGTERM to the process itself
  /// (for processes that sigwait on it).
  std::atomic<bool>* stop = nullptr;
  /// Raised at once when a thread died. Tearing down DDS afterwards would join the parked
  /// thread, which never ends: a process that sees it raised leaves with _Exit.
  std::atomic<bool>* failed = nullptr;
};

/// Makes an exception that escapes one of the process's other threads — in practice a Fast DDS
/// thread: Fast DDS 2.9 throws boost::interprocess "owner died" from its own receive threads
/// when a peer died holding a lock in shared memory they share, where nothing can catch it —
/// cost that thread instead of the process. std::terminate is replaced by a handler that, on any
/// thread but the installing one, logs one line naming the exception and the consequence, raises
/// `failed`, waits `grace`, requests a stop and parks the thread for good. Whatever that thread
/// did is lost, which to a plant is a missed command or heartbeat, never a dead guard: its loop
/// holds, then its guard lands the object (DESIGN.md "Safety"). On the installing thread itself
/// (the plant's loop, a process's main thread) the handler aborts as before. Call once, before
/// the DDS participant exists.
void install_thread_guard(const ThreadGuardOptions& options);

/// Blocks SIGINT and SIGTERM in the calling thread, so every thread created afterwards (Fast
/// DDS's included) inherits the mask and the process takes them synchronously with
/// wait_for_stop_signal(). Call before the participant exists.
sigset_t block_stop_signals();

/// Waits for one of `signals` (blocked by block_stop_signals) and returns it. If by then
/// `failed` (ThreadGuardOptions::failed) is raised, a DDS thread died: logs that and leaves at
/// once with _Exit(exit_code), without tearing DDS down (that would join the parked thread,
/// which never ends). While it waits, `every_10_s` (if set) runs on the calling thread every
/// 10 s: housekeeping for a main thread that has nothing else to do.
int wait_for_stop_signal(const sigset_t& signals, const std::atomic<bool>& failed,
                         const char* process, int exit_code = 3,
                         const std::function<void()>& every_10_s = {});

}  // namespace maglev::transport
