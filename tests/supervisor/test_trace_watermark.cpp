// A stopping recorder waits for the plant's batches to pass the stop, so it records what other
// readers already saw, and never waits long on a plant that has gone quiet.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "supervisor/trace_watermark.h"

namespace maglev::supervisor {
namespace {

using namespace std::chrono_literals;

TEST(TraceWatermark, ABatchAlreadyPastTheStopEndsTheWaitAtOnce) {
  TraceWatermark w;
  w.on_trace(2'000);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_TRUE(w.wait_past(1'500, 5000ms, 5000ms));
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 1000ms);
}

TEST(TraceWatermark, WaitsForTheBatchPublishedAfterTheStop) {
  TraceWatermark w;
  w.on_trace(1'000);
  // Batches before the stop, then the first one after it: the wait must see that one.
  std::thread plant([&] {
    for (std::int64_t t = 1'100; t <= 1'600; t += 100) {
      std::this_thread::sleep_for(5ms);
      w.on_trace(t);
    }
  });
  EXPECT_TRUE(w.wait_past(1'550, 5000ms, 2000ms));
  plant.join();
}

TEST(TraceWatermark, AQuietPlantEndsTheWaitAfterTheQuietBoundNotTheTimeout) {
  TraceWatermark w;
  w.on_trace(1'000);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(w.wait_past(2'000, 10000ms, 50ms));
  const auto waited = std::chrono::steady_clock::now() - t0;
  EXPECT_GE(waited, 50ms);
  EXPECT_LT(waited, 5000ms);
}

TEST(TraceWatermark, APlantThatKeepsPublishingOldStampsEndsAtTheTimeout) {
  TraceWatermark w;
  std::atomic<bool> done{false};
  std::thread plant([&] {
    while (!done) {
      w.on_trace(1'000);  // a clock far behind the recorder's
      std::this_thread::sleep_for(2ms);
    }
  });
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(w.wait_past(2'000, 200ms, 100ms));
  const auto waited = std::chrono::steady_clock::now() - t0;
  done = true;
  plant.join();
  EXPECT_GE(waited, 200ms);
  EXPECT_LT(waited, 5000ms);
}

}  // namespace
}  // namespace maglev::supervisor
