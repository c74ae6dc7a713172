// The browser's picture of a 10 kHz stream: per display bucket min and max, so a one-tick spike
// survives any zoom, every tick in exactly one bucket, and buckets on the plant-time grid.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "dashboard/gateway/display_decimator.h"

namespace maglev::dashboard {
namespace {

constexpr double kTs = 1e-4;  // 10 kHz

TEST(DisplayDecimator, AOneTickSpikeSurvivesAThousandTicksPerBucket) {
  DisplayDecimator d(2, 0.1);  // 1000 ticks per bucket
  for (std::uint64_t k = 0; k < 5000; ++k) {
    const float gap = k == 2345 ? 2.5e-3f : 1.6e-3f;  // one tick off, in the third bucket
    const float volts = static_cast<float>(std::sin(static_cast<double>(k) * 0.01));
    const float values[] = {gap, volts};
    d.add(k, static_cast<double>(k) * kTs, values);
  }
  const auto buckets = d.take(true);
  ASSERT_EQ(buckets.size(), 5u);
  EXPECT_FLOAT_EQ(buckets[2].max[0], 2.5e-3f);
  EXPECT_FLOAT_EQ(buckets[2].min[0], 1.6e-3f);
  for (std::size_t b : {0u, 1u, 3u, 4u}) EXPECT_FLOAT_EQ(buckets[b].max[0], 1.6e-3f) << b;
  // The sine's extremes, whichever bucket they fall in.
  float hi = -2, lo = 2;
  for (const auto& b : buckets) {
    hi = std::max(hi, b.max[1]);
    lo = std::min(lo, b.min[1]);
  }
  EXPECT_NEAR(hi, 1.0f, 1e-4f);
  EXPECT_NEAR(lo, -1.0f, 1e-4f);
}

TEST(DisplayDecimator, EveryTickIsInExactlyOneBucketOnThePlantTimeGrid) {
  DisplayDecimator d(1, 0.0137);  // not a multiple of the period
  std::uint64_t k = 0;
  std::vector<Bucket> all;
  for (int frame = 0; frame < 40; ++frame) {
    for (int i = 0; i < 333; ++i, ++k) {  // a frame's worth of ticks, ~33 ms at 10 kHz
      const float v[] = {static_cast<float>(k)};
      d.add(k, static_cast<double>(k) * kTs, v);
    }
    auto taken = d.take();
    all.insert(all.end(), taken.begin(), taken.end());
  }
  auto rest = d.take(true);
  all.insert(all.end(), rest.begin(), rest.end());
  ASSERT_FALSE(all.empty());
  EXPECT_EQ(all.front().first_seq, 0u);
  EXPECT_EQ(all.back().last_seq, k - 1);
  for (std::size_t i = 0; i < all.size(); ++i) {
    const auto& b = all[i];
    EXPECT_NEAR(std::fmod(b.t0_s + 1e-12, 0.0137), 0.0, 1e-9) << "bucket " << i << " off the grid";
    EXPECT_FLOAT_EQ(b.min[0], static_cast<float>(b.first_seq));
    EXPECT_FLOAT_EQ(b.max[0], static_cast<float>(b.last_seq));
    EXPECT_FLOAT_EQ(b.last[0], static_cast<float>(b.last_seq));
    if (i > 0) {
      EXPECT_EQ(b.first_seq, all[i - 1].last_seq + 1) << "a tick lost or doubled";
    }
  }
  EXPECT_EQ(d.ticks(), k);
}

TEST(DisplayDecimator, AChannelTheRigDoesNotHaveStaysEmpty) {
  DisplayDecimator d(2, 0.01);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::uint64_t k = 0; k < 300; ++k) {
    const float v[] = {1.0f, nan};
    d.add(k, static_cast<double>(k) * kTs, v);
  }
  for (const auto& b : d.take(true)) {
    EXPECT_FLOAT_EQ(b.min[0], 1.0f);
    EXPECT_TRUE(std::isnan(b.min[1]) && std::isnan(b.max[1]) && std::isnan(b.last[1]));
  }
}

TEST(DisplayDecimator, ARestartedPlantStartsNewBuckets) {
  DisplayDecimator d(1, 0.01);
  for (std::uint64_t k = 0; k < 250; ++k) {
    const float v[] = {5.0f};
    d.add(k, static_cast<double>(k) * kTs, v);
  }
  for (std::uint64_t k = 0; k < 50; ++k) {  // plant time from 0 again
    const float v[] = {7.0f};
    d.add(k, static_cast<double>(k) * kTs, v);
  }
  const auto b = d.take(true);
  ASSERT_EQ(b.size(), 4u);
  EXPECT_FLOAT_EQ(b[2].max[0], 5.0f) << "values of the old run mixed into the new bucket";
  EXPECT_DOUBLE_EQ(b[3].t0_s, 0.0);
  EXPECT_FLOAT_EQ(b[3].min[0], 7.0f);
}

TEST(DisplayDecimator, ABucketWidthThatIsNoTimeIsRefused) {
  EXPECT_THROW(DisplayDecimator(1, 0.0), std::invalid_argument);
  EXPECT_THROW(DisplayDecimator(1, -1.0), std::invalid_argument);
  EXPECT_THROW(DisplayDecimator(1, std::numeric_limits<double>::infinity()), std::invalid_argument);
}

}  // namespace
}  // namespace maglev::dashboard
