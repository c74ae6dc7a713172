#include "transport/thread_guard.h"

#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <thread>

namespace maglev::transport {

namespace {

ThreadGuardOptions g_options;
bool g_installed = false;
std::thread::id g_own_thread;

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
  if (!g_installed || std::this_thread::get_id() == g_own_thread) {
    std::fprintf(stderr, "%s: fatal on its own thread: %s\n", g_options.process, what);
    std::abort();
  }
  std::fprintf(stderr, "%s: a DDS thread died (%s); its deliveries are lost from now on: %s\n",
               g_options.process, what, g_options.consequence);
  std::fflush(stderr);
  if (g_options.failed != nullptr) g_options.failed->store(true);
  // The lost deliveries reach the process as missing commands, heartbeats or statuses, so its
  // own logic acts first, as designed; only then is a stop requested outright.
  std::this_thread::sleep_for(g_options.grace);
  if (g_options.stop != nullptr) {
    g_options.stop->store(true);
  } else {
    ::kill(::getpid(), SIGTERM);
  }
  for (;;) ::pause();  // parked: a handler must not return, and this thread's work is gone anyway
}

}  // namespace

void install_thread_guard(const ThreadGuardOptions& options) {
  g_options = options;
  g_own_thread = std::this_thread::get_id();
  g_installed = true;
  std::set_terminate(&on_terminate);
}

sigset_t block_stop_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  return set;
}

int wait_for_stop_signal(const sigset_t& signals, const std::atomic<bool>& failed,
                         const char* process, int exit_code,
                         const std::function<void()>& every_10_s) {
  int signal = 0;
  if (every_10_s) {
    const timespec period{10, 0};
    while ((signal = sigtimedwait(&signals, nullptr, &period)) < 0) {
      if (errno == EAGAIN) every_10_s();  // else EINTR: wait again
    }
  } else {
    sigwait(&signals, &signal);
  }
  if (failed.load()) {
    std::fprintf(stderr, "%s: a DDS thread died; exiting without tearing DDS down\n", process);
    std::fflush(stderr);
    std::_Exit(exit_code);
  }
  return signal;
}

}  // namespace maglev::transport
