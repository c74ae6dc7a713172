// The rig emulator's fault injection: each reply gets at most one fault, at the configured
// rates, a corruption flips exactly one bit, and a seed reproduces the run.
#include <gtest/gtest.h>

#include <array>
#include <bit>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "plant_server/rig_emulator/reply_faults.h"

namespace maglev::plant_server {
namespace {

constexpr int kReplies = 100000;

// Within 5 standard deviations of a binomial count: fails by chance less than once in 10^6 runs,
// and the seed is fixed anyway.
void expect_rate(std::uint64_t count, double rate) {
  const double mean = rate * kReplies;
  const double sigma = std::sqrt(kReplies * rate * (1.0 - rate));
  EXPECT_NEAR(static_cast<double>(count), mean, 5.0 * sigma + 1.0) << "rate " << rate;
}

TEST(ReplyFaults, EachReplyGetsAtMostOneFaultAtTheConfiguredRates) {
  ReplyFaults faults({.drop = 0.01, .corrupt = 0.02, .duplicate = 0.03, .delay_us = 0, .seed = 7});
  std::uint64_t sent = 0;
  for (int i = 0; i < kReplies; ++i) {
    std::array<std::uint8_t, 40> reply{};
    const int copies = faults.apply(reply);
    ASSERT_GE(copies, 0);
    ASSERT_LE(copies, 2);
    sent += static_cast<std::uint64_t>(copies);
  }
  const ReplyFaultCounters& c = faults.counters();
  EXPECT_EQ(c.replies, static_cast<std::uint64_t>(kReplies));
  expect_rate(c.dropped, 0.01);
  expect_rate(c.corrupted, 0.02);
  expect_rate(c.duplicated, 0.03);
  EXPECT_EQ(c.delayed, 0u);
  // A dropped reply is sent 0 times, a duplicated one twice, all others once.
  EXPECT_EQ(sent, c.replies - c.dropped + c.duplicated);
}

TEST(ReplyFaults, ACorruptionFlipsExactlyOneBit) {
  ReplyFaults faults({.drop = 0, .corrupt = 1.0, .duplicate = 0, .delay_us = 0, .seed = 3});
  for (int i = 0; i < 1000; ++i) {
    std::array<std::uint8_t, 24> reply{};
    reply.fill(0xA5);
    ASSERT_EQ(faults.apply(reply), 1);
    int flipped = 0;
    for (std::uint8_t b : reply) flipped += std::popcount(static_cast<unsigned>(b ^ 0xA5u));
    ASSERT_EQ(flipped, 1);
  }
}

TEST(ReplyFaults, TheSeedReproducesTheRunAndDelaysAreCounted) {
  auto run = [](std::uint64_t seed) {
    ReplyFaults faults(
        {.drop = 0.2, .corrupt = 0.2, .duplicate = 0.2, .delay_us = 50, .seed = seed});
    std::vector<int> copies;
    for (int i = 0; i < 500; ++i) {
      std::array<std::uint8_t, 16> reply{};
      copies.push_back(faults.apply(reply));
    }
    EXPECT_EQ(faults.delay_ns(), 50000);
    EXPECT_EQ(faults.counters().delayed, faults.counters().replies - faults.counters().dropped);
    return copies;
  };
  EXPECT_EQ(run(11), run(11));
  EXPECT_NE(run(11), run(12));
}

TEST(ReplyFaults, ImpossibleRatesAreRefused) {
  EXPECT_THROW(ReplyFaults({.drop = 0.6, .corrupt = 0.6}), std::invalid_argument);
  EXPECT_THROW(ReplyFaults({.drop = -0.1}), std::invalid_argument);
  EXPECT_THROW(ReplyFaults({.delay_us = -1}), std::invalid_argument);
}

}  // namespace
}  // namespace maglev::plant_server
