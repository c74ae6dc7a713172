// transport::Seqlock and its three users (the plant's directive, CommandMailbox, ControllerHost's
// published state). The concurrent cases check that no torn value is ever returned; built a
// second time with -fsanitize=thread (test_seqlock_tsan), they also prove that the hand-over is
// free of data races by the memory model, which the earlier plain-copy seqlock was not.
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <thread>

#include "controller_node/controller_host.h"
#include "plant_server/command_mailbox.h"
#include "transport/seqlock.h"

namespace maglev {
namespace {

// Every word holds the same number, so a copy mixing two stores shows as unequal words.
struct Stamped {
  std::array<std::uint64_t, 11> words{};
  std::uint32_t tail = 0;  // a size that is not a multiple of 8 bytes
  bool consistent() const {
    for (std::uint64_t w : words) {
      if (w != words[0]) return false;
    }
    return tail == static_cast<std::uint32_t>(words[0]);
  }
  static Stamped of(std::uint64_t n) {
    Stamped s;
    s.words.fill(n);
    s.tail = static_cast<std::uint32_t>(n);
    return s;
  }
};

constexpr std::uint64_t kStores = 200000;

TEST(Seqlock, BeforeAnyStoreHoldsTheDefaultValueAtVersionZero) {
  transport::Seqlock<Stamped> lock;
  Stamped out = Stamped::of(7);
  EXPECT_EQ(lock.load(out), 0u);
  EXPECT_EQ(out.words[0], 0u);
  EXPECT_TRUE(out.consistent());
  EXPECT_EQ(lock.version(), 0u);
}

TEST(Seqlock, LoadReturnsTheNewestStoreAndItsVersion) {
  transport::Seqlock<Stamped> lock;
  lock.store(Stamped::of(3));
  lock.store(Stamped::of(5));
  Stamped out;
  std::uint64_t version = 0;
  ASSERT_TRUE(lock.try_load(out, &version));
  EXPECT_EQ(version, 4u);  // two completed stores
  EXPECT_EQ(out.words[0], 5u);
  EXPECT_TRUE(out.consistent());
}

TEST(Seqlock, ConcurrentReaderNeverSeesATornValueAndSeesProgress) {
  transport::Seqlock<Stamped> lock;
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (std::uint64_t n = 1; n <= kStores; ++n) lock.store(Stamped::of(n));
    done.store(true);
  });
  std::uint64_t torn = 0, last = 0, regressions = 0, failed_attempts = 0;
  while (!done.load()) {
    Stamped out;
    if (!lock.try_load(out)) {
      ++failed_attempts;  // a write overlapped: allowed, never a torn copy
      continue;
    }
    if (!out.consistent()) ++torn;
    if (out.words[0] < last) ++regressions;
    last = out.words[0];
  }
  writer.join();
  Stamped final_value;
  lock.load(final_value);
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(regressions, 0u);
  EXPECT_EQ(final_value.words[0], kStores);
  EXPECT_EQ(lock.version(), 2 * kStores);
}

TEST(CommandMailbox, ConcurrentPostsAreReadWhole) {
  plant_server::CommandMailbox mailbox;
  constexpr std::uint32_t kKey = 42;
  std::atomic<bool> done{false};
  std::thread listener([&] {
    std::array<double, core::kMaxChannels> v{};
    for (std::uint64_t seq = 1; seq <= kStores; ++seq) {
      v.fill(static_cast<double>(seq));
      mailbox.post(kKey, seq, 3, v.data(), static_cast<std::int64_t>(seq));
    }
    done.store(true);
  });
  std::uint64_t torn = 0, reads = 0;
  while (!done.load()) {
    plant_server::ReceivedCommand c;
    if (!mailbox.read(kKey, c)) continue;
    ++reads;
    const auto seq = static_cast<double>(c.sample_seq);
    bool whole = c.controller_key == kKey && c.channel_count == 3 &&
                 c.received_ns == static_cast<std::int64_t>(c.sample_seq);
    for (int ch = 0; ch < core::kMaxChannels; ++ch) {
      whole = whole && c.voltage_v[ch] == (ch < 3 ? seq : 0.0);
    }
    if (!whole) ++torn;
  }
  listener.join();
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(mailbox.answered_seq(kKey), kStores);
  EXPECT_EQ(mailbox.answered_seq(kKey + 1), 0u);  // never posted
}

TEST(CommandMailbox, KeysBeyondItsSlotsAreCountedNotStored) {
  plant_server::CommandMailbox mailbox;
  const std::array<double, core::kMaxChannels> v{};
  for (std::uint32_t key = 1; key <= plant_server::CommandMailbox::kSlots + 3; ++key) {
    mailbox.post(key, 10, 1, v.data(), 0);
  }
  EXPECT_EQ(mailbox.overflow_count(), 3u);  // LoopStats.commands_overflow reports this
  EXPECT_EQ(mailbox.answered_seq(plant_server::CommandMailbox::kSlots), 10u);
  EXPECT_EQ(mailbox.answered_seq(plant_server::CommandMailbox::kSlots + 1), 0u);
  mailbox.post(1, 11, 1, v.data(), 0);  // a known key keeps its slot
  EXPECT_EQ(mailbox.answered_seq(1), 11u);
  EXPECT_EQ(mailbox.overflow_count(), 3u);
}

// The lockstep hand-over: the loop waits for an answer, polling first and then parked; the
// listener's post wakes it only when it is parked. A lost wake-up would show as a wait that runs
// into its (5 s) timeout, so every one of these waits must return true: answers posted during the
// poll, right at its end and long after it (the loop parked).
void ping_pong(std::int64_t poll_ns) {
  plant_server::CommandMailbox mailbox;
  const std::array<double, core::kMaxChannels> v{};
  constexpr std::uint64_t kRounds = 3000;
  std::atomic<std::uint64_t> wanted{0};
  std::thread listener([&] {
    for (std::uint64_t k = 1; k <= kRounds; ++k) {
      while (wanted.load(std::memory_order_acquire) < k) std::this_thread::yield();
      if (k % 3 == 1) std::this_thread::sleep_for(std::chrono::microseconds(200));  // parked
      if (k % 3 == 2) {
        const auto until = std::chrono::steady_clock::now() + std::chrono::nanoseconds(poll_ns);
        while (std::chrono::steady_clock::now() < until) {
        }
      }
      mailbox.post(7, k, 1, v.data(), 0);
    }
  });
  std::uint64_t timeouts = 0;
  for (std::uint64_t k = 1; k <= kRounds; ++k) {
    wanted.store(k, std::memory_order_release);
    if (!mailbox.wait_for([&] { return mailbox.answered_seq(7) >= k; }, 5'000'000'000, poll_ns))
      ++timeouts;
  }
  listener.join();
  EXPECT_EQ(timeouts, 0u);
  EXPECT_EQ(mailbox.answered_seq(7), kRounds);
}

TEST(CommandMailbox, LockstepWaitSeesEveryAnswerWhenParked) { ping_pong(0); }
TEST(CommandMailbox, LockstepWaitSeesEveryAnswerWhenPollingFirst) { ping_pong(20'000); }

TEST(CommandMailbox, LockstepWaitWithoutAnAnswerTimesOut) {
  plant_server::CommandMailbox mailbox;
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(mailbox.wait_for([&] { return mailbox.answered_seq(7) >= 1; }, 20'000'000, 5'000));
  EXPECT_GE(std::chrono::steady_clock::now() - start, std::chrono::milliseconds(20));
}

// A law whose output is the sample's seq on every channel: the published voltage and counters
// can then be checked against each other.
class SeqEcho final : public core::Controller {
 public:
  std::string_view kind() const override { return "seq_echo"; }
  int channel_count() const override { return 2; }
  double sample_period_s() const override { return 1e-4; }
  const core::VoltageLimits& voltage_limits() const override { return limits_; }
  void reset() override {}
  void step(const core::PlantSignals& s, std::span<double> voltage_v) override {
    for (double& v : voltage_v) v = static_cast<double>(s.seq);
  }
  void track(const core::PlantSignals&) override {}

 private:
  core::VoltageLimits limits_{-1e9, 1e9};
};

TEST(ControllerHost, StatusThreadReadsAConsistentSnapshotWhileTheLoopRuns) {
  controller_node::ControllerHost host(std::make_unique<SeqEcho>(), "echo");
  constexpr std::uint64_t kSamples = 50000;
  std::atomic<bool> done{false};
  std::thread loop([&] {
    msg::PlantSample sample;
    sample.channel_count(2);
    for (std::uint64_t k = 0; k < kSamples; ++k) {
      sample.seq(k);
      host.on_sample(sample, 0);
    }
    done.store(true);
  });
  std::uint64_t inconsistent = 0, snapshots = 0;
  while (!done.load()) {
    controller_node::HostSnapshot snapshot;
    host.collect(snapshot);
    ++snapshots;
    const auto& c = snapshot.counters;
    if (c.samples_received == 0) continue;
    // One sample, one command, answered with its own seq: all of it from the same tick.
    const bool same_tick = c.commands_sent == c.samples_received &&
                           c.last_sample_seq + 1 == c.samples_received &&
                           snapshot.last_voltage_v[0] == static_cast<double>(c.last_sample_seq) &&
                           snapshot.last_voltage_v[1] == static_cast<double>(c.last_sample_seq);
    if (!same_tick) ++inconsistent;
  }
  loop.join();
  controller_node::HostSnapshot last;
  host.collect(last);
  EXPECT_EQ(inconsistent, 0u) << "of " << snapshots << " snapshots";
  EXPECT_EQ(last.counters.samples_received, kSamples);
  EXPECT_EQ(last.counters.last_sample_seq, kSamples - 1);
}

}  // namespace
}  // namespace maglev
