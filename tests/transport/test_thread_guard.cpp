// An exception escaping a thread other than the installing one (Fast DDS 2.9 throws
// boost::interprocess "owner died" from its receive threads when a peer was SIGKILLed holding a
// lock in shared memory they share) costs that thread, not the process: the process goes on (a
// plant's guard lands the object on the missing commands), and a stop is requested after the
// grace period, by flag or by SIGTERM.
#include <gtest/gtest.h>
#include <signal.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>

#include "transport/thread_guard.h"

namespace maglev::transport {
namespace {

using std::chrono::steady_clock;

void throw_from_another_thread() {
  std::thread dds_thread([] {
    throw std::runtime_error(
        "Interprocess mutex timeout when locking. Possible deadlock: owner "
        "died without unlocking?");
  });
  dds_thread.detach();  // it is parked for good once the handler has run
}

bool wait_for(const std::atomic<bool>& flag, std::chrono::seconds timeout) {
  const auto deadline = steady_clock::now() + timeout;
  while (!flag.load() && steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return flag.load();
}

TEST(ThreadGuard, AnExceptionEscapingAnotherThreadRaisesTheStopAfterTheGraceAndTheProcessGoesOn) {
  std::atomic<bool> stop{false}, failed{false};
  install_thread_guard({.process = "test",
                        .consequence = "the loop holds",
                        .grace = std::chrono::milliseconds(1500),
                        .stop = &stop,
                        .failed = &failed});
  const auto thrown = steady_clock::now();
  throw_from_another_thread();
  ASSERT_TRUE(wait_for(failed, std::chrono::seconds(20)));
  // The process's own logic acts first; the stop request follows after the grace period.
  EXPECT_FALSE(stop.load());
  ASSERT_TRUE(wait_for(stop, std::chrono::seconds(20)));
  EXPECT_GE(steady_clock::now() - thrown, std::chrono::milliseconds(1500));
  // This thread (the loop's) still runs.
  volatile int work = 0;
  for (int i = 0; i < 1000; ++i) work = work + i;
  EXPECT_EQ(work, 499500);
}

TEST(ThreadGuard, WithoutAStopFlagTheProcessGetsSigterm) {
  sigset_t term;
  sigemptyset(&term);
  sigaddset(&term, SIGTERM);
  ASSERT_EQ(pthread_sigmask(SIG_BLOCK, &term, nullptr), 0);  // the threads below inherit it
  std::atomic<bool> failed{false};
  install_thread_guard({.process = "test", .consequence = "the process exits", .failed = &failed});
  throw_from_another_thread();
  const timespec timeout{20, 0};
  EXPECT_EQ(sigtimedwait(&term, nullptr, &timeout), SIGTERM);
  EXPECT_TRUE(failed.load());
}

}  // namespace
}  // namespace maglev::transport
