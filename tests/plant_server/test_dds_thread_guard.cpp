// An exception escaping a thread other than the loop's (Fast DDS 2.9 throws boost::interprocess
// "owner died" from its listener threads when a controller is SIGKILLed holding a lock in the
// plant's shared memory) costs that thread, not the process: the loop goes on (and its guard
// lands the object on the missing commands), and a landing is requested a few seconds later.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>

#include "plant_server/dds_thread_guard.h"

namespace maglev::plant_server {
namespace {

TEST(DdsThreadGuard, AnExceptionEscapingAnotherThreadRequestsALandingAndTheProcessGoesOn) {
  std::atomic<bool> land{false}, failed{false};
  install_dds_thread_guard(land, failed);
  std::thread dds_thread([] {
    throw std::runtime_error(
        "Interprocess mutex timeout when locking. Possible deadlock: owner "
        "died without unlocking?");
  });
  dds_thread.detach();  // it is parked for good once the handler has run
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (!failed.load() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_TRUE(failed.load());
  // The loop's own hold-then-guard acts first; the landing request follows after a grace period.
  EXPECT_FALSE(land.load());
  while (!land.load() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_TRUE(land.load());
  // This thread (the loop's) still runs.
  volatile int work = 0;
  for (int i = 0; i < 1000; ++i) work = work + i;
  EXPECT_EQ(work, 499500);
}

}  // namespace
}  // namespace maglev::plant_server
