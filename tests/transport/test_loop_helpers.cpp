// Loop helpers: the SPSC ring never loses or reorders, the histogram's percentiles
// match exact order statistics within its resolution.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <thread>
#include <vector>

#include "transport/latency_histogram.h"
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
