// The supervisor's estimate of the plant's current tick from plant/trace batches alone: exact at
// a batch, extrapolated at 1/Ts until a rate is measured, then at the measured rate (lockstep
// faster, paced slower than real time), never further than half a second past the last batch.
#include <gtest/gtest.h>

#include "supervisor/plant_seq_estimate.h"

namespace maglev::supervisor {
namespace {

constexpr std::int64_t kMs = 1'000'000;

TEST(PlantSeqEstimate, NothingKnownBeforeTheFirstBatch) {
  PlantSeqEstimate e;
  EXPECT_EQ(e.at(123 * kMs), 0u);
}

TEST(PlantSeqEstimate, ExtrapolatesAtTheNominalRateUntilOneIsMeasured) {
  PlantSeqEstimate e;
  e.set_nominal_rate(1e4);  // Ts = 100 us
  e.on_seq(1099, 1000 * kMs);
  EXPECT_EQ(e.at(1000 * kMs), 1099u);
  EXPECT_EQ(e.at(1005 * kMs), 1099u + 50u);  // 5 ms at 10 kHz
  EXPECT_EQ(e.at(990 * kMs), 1099u);         // never behind the batch
}

TEST(PlantSeqEstimate, FollowsAPlantRunningTwiceAsFastAsRealTime) {
  PlantSeqEstimate e;
  e.set_nominal_rate(1e4);
  std::uint64_t seq = 99;
  std::int64_t t = 0;
  for (int batch = 0; batch < 100; ++batch, seq += 100, t += 5 * kMs) e.on_seq(seq, t);  // 20 kHz
  const std::uint64_t last = seq - 100;
  const std::int64_t last_t = t - 5 * kMs;
  EXPECT_NEAR(static_cast<double>(e.at(last_t + 10 * kMs)), static_cast<double>(last + 200), 2.0);
}

TEST(PlantSeqEstimate, StopsExtrapolatingWhenTheTraceStops) {
  PlantSeqEstimate e;
  e.set_nominal_rate(1e4);
  e.on_seq(0, 0);
  EXPECT_EQ(e.at(10'000 * kMs), 5000u);  // capped at 0.5 s of ticks
}

TEST(PlantSeqEstimate, APlantRestartStartsOver) {
  PlantSeqEstimate e;
  e.set_nominal_rate(1e4);
  for (int i = 0; i < 10; ++i) e.on_seq(99 + 100 * i, i * 2 * kMs);  // 50 kHz lockstep
  e.on_seq(99, 1000 * kMs);                                          // seq went back: restarted
  EXPECT_EQ(e.at(1001 * kMs), 99u + 10u);                            // nominal rate again
}

}  // namespace
}  // namespace maglev::supervisor
