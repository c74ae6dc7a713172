// The host follows PROTOCOL.md: track before step every tick, ACTIVE only when the plant names
// its key, seq gaps counted, and no non-finite voltage ever leaves it.
#include <gtest/gtest.h>

#include "controller_node/status_report.h"
#include "host_test_util.h"
#include "transport/wire_types.h"

namespace maglev::controller_node {
namespace {

using testing::FakeController;
using testing::sample_at;

struct FakeHost {
  FakeHost() {
    auto owned = std::make_unique<FakeController>();
    law = owned.get();
    host = std::make_unique<ControllerHost>(std::move(owned), "fake", &testing::fixed_clock_5us);
  }
  FakeController* law;
  std::unique_ptr<ControllerHost> host;
};

TEST(ControllerHost, ActiveOnlyWhenThePlantNamesItsKey) {
  FakeHost f;
  const std::uint32_t own = transport::controller_key("fake");
  ASSERT_EQ(f.host->key(), own);

  const wire::VoltageCommand* c = f.host->on_sample(sample_at(1, 1.6e-3, own), 0);
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(f.host->state(), HostState::kActive);
  EXPECT_EQ(c->flags(), wire::COMMAND_FLAG_ACTIVE | wire::COMMAND_FLAG_TRACKING);
  EXPECT_EQ(c->controller_key(), own);
  EXPECT_EQ(c->sample_seq(), 1u);
  EXPECT_EQ(c->channel_count(), 1u);
  EXPECT_DOUBLE_EQ(c->voltage_v()[0], 1.0);

  c = f.host->on_sample(sample_at(2, 1.6e-3, transport::controller_key("servo")), 0);
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(f.host->state(), HostState::kStandby);
  EXPECT_EQ(c->flags(), wire::COMMAND_FLAG_TRACKING);  // standby still answers, in shadow

  c = f.host->on_sample(sample_at(3, 1.6e-3, 0), 0);  // no active controller
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(f.host->state(), HostState::kStandby);
}

TEST(ControllerHost, TracksTheAppliedVoltageBeforeEveryStep) {
  FakeHost f;
  for (std::uint64_t k = 1; k <= 5; ++k) {
    f.host->on_sample(sample_at(k, 1.6e-3, 0, 2.0 * static_cast<double>(k)), 0);
    EXPECT_TRUE(f.law->tracked_before_step) << "tick " << k;
    EXPECT_DOUBLE_EQ(f.law->last_tracked_applied_v, 2.0 * static_cast<double>(k));
    EXPECT_EQ(f.law->last_step_seq, k);
  }
  EXPECT_EQ(f.law->tracks, 5);
  EXPECT_EQ(f.law->steps, 5);
  EXPECT_TRUE(f.host->tracking());
}

TEST(ControllerHost, CountsSeqGapsDuplicatesAndRestarts) {
  FakeHost f;
  for (std::uint64_t k : {1, 2, 3, 7, 8, 20})
    ASSERT_NE(f.host->on_sample(sample_at(k), 0), nullptr);
  EXPECT_EQ(f.host->counters().samples_skipped, 3u + 11u);
  EXPECT_EQ(f.host->counters().last_sample_seq, 20u);
  EXPECT_EQ(f.host->take_events() & kEventSeqGap, kEventSeqGap);

  // The same sample twice is not answered twice: the plant must get one command per sample.
  EXPECT_EQ(f.host->on_sample(sample_at(20), 0), nullptr);
  EXPECT_EQ(f.host->counters().samples_duplicate, 1u);
  EXPECT_EQ(f.host->counters().samples_skipped, 14u);

  // The plant restarted at seq 0: the law forgets its history, gaps are not counted.
  const int resets = f.law->resets;
  EXPECT_NE(f.host->on_sample(sample_at(0), 0), nullptr);
  EXPECT_EQ(f.law->resets, resets + 1);
  EXPECT_EQ(f.host->counters().plant_restarts, 1u);
  EXPECT_EQ(f.host->counters().samples_skipped, 14u);
  EXPECT_EQ(f.host->counters().commands_sent, 7u);
  EXPECT_EQ(f.host->counters().samples_received, 8u);
}

TEST(ControllerHost, NonFiniteInputIsRejectedWithoutTouchingTheLaw) {
  FakeHost f;
  ASSERT_NE(f.host->on_sample(sample_at(1), 0), nullptr);
  EXPECT_TRUE(f.host->shadow_ok());
  for (double bad : {std::nan(""), std::numeric_limits<double>::infinity()}) {
    const int steps = f.law->steps;
    wire::PlantSample s = sample_at(f.host->counters().last_sample_seq + 1);
    s.gap_m()[0] = bad;
    EXPECT_EQ(f.host->on_sample(s, 0), nullptr);
    EXPECT_FALSE(f.host->shadow_ok());
    EXPECT_EQ(f.host->state(), HostState::kFault);
    EXPECT_EQ(f.law->steps, steps);  // NaN never reaches the law's state
  }
  wire::PlantSample s = sample_at(4);
  s.applied_voltage_v()[0] = std::nan("");
  EXPECT_EQ(f.host->on_sample(s, 0), nullptr);
  EXPECT_EQ(f.host->counters().samples_rejected, 3u);
  EXPECT_NE(f.host->take_events() & kEventInputNotFinite, 0u);
  // Recovers on the next good sample.
  ASSERT_NE(f.host->on_sample(sample_at(5), 0), nullptr);
  EXPECT_TRUE(f.host->shadow_ok());
  EXPECT_EQ(f.host->state(), HostState::kStandby);
}

TEST(ControllerHost, NonFiniteOutputIsNeverEmitted) {
  FakeHost f;
  ASSERT_NE(f.host->on_sample(sample_at(1), 0), nullptr);
  const double good_v = f.host->last_command().voltage_v()[0];
  for (double bad : {std::nan(""), std::numeric_limits<double>::infinity(),
                     -std::numeric_limits<double>::infinity()}) {
    f.law->output_v = bad;
    const int resets = f.law->resets;
    EXPECT_EQ(f.host->on_sample(sample_at(f.host->counters().last_sample_seq + 1), 0), nullptr);
    EXPECT_FALSE(f.host->shadow_ok());
    EXPECT_EQ(f.host->state(), HostState::kFault);
    EXPECT_EQ(f.law->resets, resets + 1);  // restarted from the plant's state next tick
    EXPECT_TRUE(std::isfinite(f.host->last_command().voltage_v()[0]));
    EXPECT_DOUBLE_EQ(f.host->last_command().voltage_v()[0], good_v);
  }
  EXPECT_EQ(f.host->counters().commands_withheld, 3u);
  EXPECT_NE(f.host->take_events() & kEventOutputNotFinite, 0u);

  // Out of range is clamped to the controller's limits, which is still a valid command.
  f.law->output_v = 1000.0;
  const wire::VoltageCommand* c = f.host->on_sample(sample_at(10), 0);
  ASSERT_NE(c, nullptr);
  EXPECT_DOUBLE_EQ(c->voltage_v()[0], 30.0);
  EXPECT_TRUE(f.host->shadow_ok());
  EXPECT_EQ(f.host->counters().commands_clamped, 1u);
}

TEST(ControllerHost, RealControllersNeverEmitNonFiniteOnGarbageInput) {
  for (const char* file : {"ball_pd.yaml", "ball_servo.yaml"}) {
    ControllerHost host(testing::shipped_controller(file), "c");
    std::uint64_t k = 1;
    for (double gap : {1.6e-3, std::nan(""), 1e300, -1e300, 1.6e-3, std::nan(""), 1.5e-3}) {
      const wire::VoltageCommand* c = host.on_sample(sample_at(k++, gap), 0);
      if (c != nullptr) {
        EXPECT_TRUE(std::isfinite(c->voltage_v()[0])) << file << " gap " << gap;
        EXPECT_LE(std::abs(c->voltage_v()[0]), 30.0);
      } else {
        EXPECT_FALSE(host.shadow_ok());
      }
    }
  }
}

TEST(ControllerHost, WrongChannelCountIsAFault) {
  FakeHost f;
  wire::PlantSample s = sample_at(1);
  s.channel_count(4);
  EXPECT_EQ(f.host->on_sample(s, 0), nullptr);
  EXPECT_EQ(f.host->state(), HostState::kFault);
  EXPECT_NE(f.host->take_events() & kEventChannelMismatch, 0u);
}

TEST(ControllerHost, CollectGivesTheLatestStateAndComputeWindows) {
  FakeHost f;
  HostSnapshot snapshot;
  EXPECT_FALSE(f.host->collect(snapshot));  // no window yet; this asks the loop for one
  EXPECT_FALSE(snapshot.shadow_ok);         // nothing answered yet
  EXPECT_EQ(snapshot.counters.commands_sent, 0u);
  const std::uint32_t own = f.host->key();
  for (std::uint64_t k = 1; k <= 10; ++k) f.host->on_sample(sample_at(k, 1.6e-3, own), 4000);
  // The window swapped at the first sample after the request: it holds that one command.
  ASSERT_TRUE(f.host->collect(snapshot));
  EXPECT_EQ(snapshot.compute_samples, 1u);
  EXPECT_NEAR(snapshot.compute_p50_ns, 1000.0, 20.0);  // fixed clock 5000 − received 4000
  // The state is the one after the latest sample, even though no sample follows.
  EXPECT_EQ(snapshot.counters.commands_sent, 10u);
  EXPECT_EQ(snapshot.counters.last_sample_seq, 10u);
  EXPECT_EQ(snapshot.state, HostState::kActive);
  EXPECT_TRUE(snapshot.shadow_ok);
  EXPECT_TRUE(snapshot.tracking);

  f.host->on_sample(sample_at(11, 1.6e-3, own), 4000);
  ASSERT_TRUE(f.host->collect(snapshot));
  EXPECT_EQ(snapshot.compute_samples, 10u);  // samples 2 … 11: the window since the swap
  EXPECT_NEAR(snapshot.compute_max_ns, 1000.0, 1e-9);
  EXPECT_EQ(snapshot.counters.commands_sent, 11u);
  EXPECT_FALSE(f.host->collect(snapshot));  // no sample since: compute fields kept
  EXPECT_EQ(snapshot.compute_samples, 10u);

  wire::ControllerStatus status;
  fill_status(*f.host, "a fake law", snapshot, status);
  EXPECT_EQ(std::string(status.controller_id()), "fake");
  EXPECT_EQ(std::string(status.kind()), "fake");
  EXPECT_EQ(status.controller_key(), own);
  EXPECT_EQ(status.state(), wire::CONTROLLER_STATE_ACTIVE);
  EXPECT_TRUE(status.tracking());
  EXPECT_TRUE(status.shadow_ok());
  EXPECT_EQ(status.last_sample_seq(), 11u);
  EXPECT_EQ(status.commands_sent(), 11u);
  EXPECT_DOUBLE_EQ(status.last_voltage_v()[0], 1.0);
  EXPECT_DOUBLE_EQ(status.voltage_min_v(), -30.0);
  EXPECT_DOUBLE_EQ(status.voltage_max_v(), 30.0);
  EXPECT_EQ(std::string(status.description()), "a fake law");
}

}  // namespace
}  // namespace maglev::controller_node
