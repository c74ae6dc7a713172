#include "plant_server/dds_thread_guard.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <thread>

namespace maglev::plant_server {

namespace {

std::atomic<bool>* g_land = nullptr;
std::atomic<bool>* g_failed = nullptr;
std::thread::id g_loop_thread;
// Longer than the loop takes to notice missing commands and engage its guard (hold_ticks, in
// lockstep up to hold_ticks lockstep timeouts: 50 x 50 ms for the shipped rigs).
constexpr std::chrono::seconds kGracePeriod{5};

/// The escaped exception's message, as far as it can be told.
const char* what_escaped() {
  try {
    if (const std::exception_ptr e = std::current_exception()) std::rethrow_exception(e);
  } catch (const std::exception& e) {
    return e.what();
  } catch (...) {
    return "an exception that is not a std::exception";
  }
  return "no exception (std::terminate called directly)";
}

[[noreturn]] void on_terminate() {
  const char* what = what_escaped();
  if (std::this_thread::get_id() == g_loop_thread || g_land == nullptr) {
    std::fprintf(stderr, "plant_server: fatal on the loop thread: %s\n", what);
    std::abort();
  }
  std::fprintf(stderr,
               "plant_server: a DDS thread died (%s); its deliveries are lost from now on: the "
               "loop holds and its guard lands the object, then the process exits\n",
               what);
  std::fflush(stderr);
  g_failed->store(true);
  // The lost deliveries reach the loop as missing commands or heartbeats, so its own
  // hold-then-guard logic acts first, as designed; only then is a landing requested outright
  // (in case the dead thread delivered nothing the loop waits for), after which run() returns.
  std::this_thread::sleep_for(kGracePeriod);
  g_land->store(true);
  for (;;) ::pause();  // parked: a handler must not return, and this thread's work is gone anyway
}

}  // namespace

void install_dds_thread_guard(std::atomic<bool>& land, std::atomic<bool>& failed) {
  g_land = &land;
  g_failed = &failed;
  g_loop_thread = std::this_thread::get_id();
  std::set_terminate(&on_terminate);
}

}  // namespace maglev::plant_server
