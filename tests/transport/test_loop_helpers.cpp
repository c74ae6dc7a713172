// Loop helpers: the SPSC ring never loses or reorders, the histogram's percentiles
// match exact order statistics within its resolution.
#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <iostream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "transport/latency_histogram.h"
#include "transport/loop_clock.h"
#include "transport/spsc_ring.h"

namespace maglev::transport {
namespace {

TEST(SpscRing, TransfersEverythingInOrderAcrossThreads) {
  static SpscRing<std::uint64_t, 1024> ring;
  constexpr std::uint64_t kCount = 2'000'000;
  std::thread producer([] {
    for (std::uint64_t i = 0; i < kCount;) {
      if (ring.push(i)) ++i;
    }
  });
  std::uint64_t expected = 0;
  std::uint64_t value = 0;
  while (expected < kCount) {
    if (ring.pop(value)) {
      ASSERT_EQ(value, expected);
      ++expected;
    }
  }
  producer.join();
  EXPECT_EQ(ring.size(), 0u);
}

TEST(SpscRing, PushFailsWhenFull) {
  SpscRing<int, 4> ring;
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(ring.push(i));
  EXPECT_FALSE(ring.push(99));
  int v = 0;
  EXPECT_TRUE(ring.pop(v));
  EXPECT_EQ(v, 0);
  EXPECT_TRUE(ring.push(4));
}

TEST(LatencyHistogram, PercentilesWithinResolution) {
  std::mt19937_64 rng(7);
  std::lognormal_distribution<double> dist(10.0, 1.0);  // ~22 us median
  LatencyHistogram h;
  std::vector<std::int64_t> values;
  for (int i = 0; i < 100000; ++i) {
    auto v = static_cast<std::int64_t>(dist(rng));
    values.push_back(v);
    h.record(v);
  }
  std::sort(values.begin(), values.end());
  for (double q : {0.5, 0.9, 0.99, 0.999}) {
    const double exact =
        static_cast<double>(values[static_cast<std::size_t>(q * (values.size() - 1))]);
    EXPECT_NEAR(h.percentile_ns(q), exact, exact * 0.035) << "q=" << q;
  }
  EXPECT_DOUBLE_EQ(h.max_ns(), static_cast<double>(values.back()));
  EXPECT_EQ(h.count(), 100000u);
}

TEST(LatencyHistogram, SmallValuesExact) {
  LatencyHistogram h;
  for (int v = 0; v < 50; ++v) h.record(v);
  EXPECT_DOUBLE_EQ(h.percentile_ns(0.0), 0.0);
  EXPECT_DOUBLE_EQ(h.percentile_ns(1.0), 49.0);
}

}  // namespace
}  // namespace maglev::transport

// --slice-us is on by default now; a controller or plant run with --sched-fifo must stay
// SCHED_FIFO (setting a slice would make the thread SCHED_OTHER).
TEST(ThreadSlice, ASchedFifoThreadKeepsItsPolicyAndPriority) {
  int policy = -1, priority = -1;
  bool permitted = true;
  std::thread t([&] {
    sched_param fifo{};
    fifo.sched_priority = 10;
    if (pthread_setschedparam(pthread_self(), SCHED_FIFO, &fifo) != 0) {
      permitted = false;
      return;
    }
    EXPECT_EQ(maglev::transport::set_thread_slice(100'000), "");
    // From the kernel: glibc's pthread_getschedparam answers from what it set itself.
    policy = sched_getscheduler(0);
    sched_param now{};
    sched_getparam(0, &now);
    priority = now.sched_priority;
  });
  t.join();
  if (!permitted) GTEST_SKIP() << "SCHED_FIFO not permitted here (needs root or CAP_SYS_NICE)";
  EXPECT_EQ(policy, SCHED_FIFO);
  EXPECT_EQ(priority, 10);
}

TEST(ThreadSlice, ASchedOtherThreadStaysSchedOtherWithItsNiceValue) {
  int policy = -1;
  std::string problem;
  std::thread t([&] {
    problem = maglev::transport::set_thread_slice(100'000);
    policy = sched_getscheduler(0);
  });
  t.join();
  EXPECT_EQ(policy, SCHED_OTHER);
  // An older kernel than 6.12 may refuse the slice (EINVAL): the process warns and goes on.
  if (!problem.empty()) std::cout << "this kernel refused the slice: " << problem << "\n";
}
