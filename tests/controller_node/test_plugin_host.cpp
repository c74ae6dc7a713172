// The host holds a plugin's law to the 10 kHz rules: a law that throws, overruns its compute
// budget or (with the allocation probe) allocates is put in FAULT for good and answers no more;
// one that returns NaN has that command withheld; one that never returns is reported stuck by
// the status side. And a crash while loading is reported from a child process.
#include <gtest/gtest.h>

#include <atomic>
#include <csignal>
#include <cstdlib>
#include <thread>

#include "config/controller_registry.h"
#include "controller_node/controller_host.h"
#include "controller_node/isolated_load.h"
#include "tests/config/config_test_util.h"
#include "tests/controller_node/host_test_util.h"
#include "tools/alloc_check/thread_allocations.h"
#include "transport/loop_clock.h"

namespace maglev::controller_node {
namespace {

using config::testing::TempDir;
using testing::sample_at;

const AllocationProbe kProbe{&alloc::arm, &alloc::disarm, &alloc::thread_allocations};

std::unique_ptr<core::Controller> plugin_law(const TempDir& dir, const std::string& fault,
                                             double* budget_s = nullptr) {
  const std::string yaml =
      "id: plugged\ntype: plugin\nlibrary: " + std::string(MAGLEV_TEST_PLUGIN_DIR) +
      "/maglev_controller_test_pd.so\n"
      "rig: " +
      config::testing::shipped_rig().string() +
      "\nsample_period_s: 1.0e-4\n"
      "limits: {voltage_min_v: -30, voltage_max_v: 30}\n"
      "design:\n"
      "  kp_a_per_m: 738.6\n"
      "  kd_a_s_per_m: 4.758\n"
      "  derivative_filter_s: 3.333e-4\n"
      "  current_loop_bandwidth_rad_s: 1500\n" +
      (fault.empty() ? "" : "  fault: " + fault + "\n");
  const config::ControllerConfig c = config::load_controller(dir.write("c.yaml", yaml));
  if (budget_s != nullptr) *budget_s = c.compute_budget_s;
  return config::make_controller(c, config::load_design_rig(c));
}

/// Feeds samples 1..count; returns how many were answered.
int feed(ControllerHost& host, int count, std::uint64_t first_seq = 1) {
  int answered = 0;
  for (int k = 0; k < count; ++k) {
    const std::uint64_t seq = first_seq + static_cast<std::uint64_t>(k);
    if (host.on_sample(sample_at(seq, 1.6e-3, host.key()), transport::monotonic_ns()) != nullptr) {
      ++answered;
    }
  }
  return answered;
}

TEST(PluginHost, ALawThatThrowsFaultsForGoodAndNamesTheException) {
  TempDir dir;
  ControllerHost host(plugin_law(dir, "{kind: throw, after_steps: 20}"), "plugged");
  EXPECT_EQ(feed(host, 100), 20);  // answers until it throws, then never again
  EXPECT_EQ(host.state(), HostState::kFault);
  EXPECT_EQ(host.latched_fault(), LatchedFault::kThrew);
  EXPECT_EQ(host.counters().samples_received, 100u);  // it still follows the plant's seq
  EXPECT_NE(host.take_events() & kEventLawThrew, 0u);
  HostSnapshot snapshot;
  host.collect(snapshot);
  EXPECT_EQ(snapshot.state, HostState::kFault);
  EXPECT_FALSE(snapshot.shadow_ok);
  EXPECT_EQ(snapshot.latched_fault, LatchedFault::kThrew);
  EXPECT_NE(snapshot.fault_detail.find("deliberate fault at step 21"), std::string::npos)
      << snapshot.fault_detail;
}

TEST(PluginHost, ANanIsWithheldEveryTime) {
  TempDir dir;
  ControllerHost host(plugin_law(dir, "{kind: nan, after_steps: 10}"), "plugged");
  EXPECT_EQ(feed(host, 50), 10);
  EXPECT_EQ(host.counters().commands_withheld, 40u);
  EXPECT_EQ(host.state(), HostState::kFault);
  EXPECT_EQ(host.latched_fault(), LatchedFault::kNone);  // reset each time, as built-in laws are
}

TEST(PluginHost, TenStepsInARowOverBudgetFault) {
  TempDir dir;
  double budget_s = 0.0;
  auto law = plugin_law(dir, "{kind: overrun, after_steps: 5, overrun_s: 3.0e-4}", &budget_s);
  HostOptions options;
  options.compute_budget_ns = static_cast<std::int64_t>(budget_s * 1e9);
  ControllerHost host(std::move(law), "plugged", nullptr, options);
  // 5 good steps, then 9 late ones still answered, the 10th late one faults.
  EXPECT_EQ(feed(host, 40), 14);
  EXPECT_EQ(host.latched_fault(), LatchedFault::kOverBudget);
  EXPECT_GE(host.counters().steps_over_budget, 10u);  // a preempted good step may add one
  HostSnapshot snapshot;
  host.collect(snapshot);
  EXPECT_NE(snapshot.fault_detail.find("10 steps in a row over the compute budget of 100.0 us"),
            std::string::npos)
      << snapshot.fault_detail;
}

TEST(PluginHost, AnAllocatingLawFaultsUnderTheProbeOnly) {
  TempDir dir;
  HostOptions checked;
  checked.allocation_probe = &kProbe;
  ControllerHost host(plugin_law(dir, "{kind: allocate, after_steps: 30}"), "plugged", nullptr,
                      checked);
  EXPECT_EQ(feed(host, 100), 30);
  EXPECT_EQ(host.latched_fault(), LatchedFault::kAllocated);
  EXPECT_GE(host.counters().law_allocations, 1u);
  // Without the probe the same law runs on (the check is a debug mode).
  ControllerHost unchecked(plugin_law(dir, "{kind: allocate, after_steps: 30}"), "plugged");
  EXPECT_EQ(feed(unchecked, 100), 100);
}

TEST(PluginHost, GoodLawsPassTheAllocationProbe) {
  // The probe sees no allocation in the plugin's PD nor in the shipped laws: what a user's law
  // is held to, the built-in ones meet.
  TempDir dir;
  HostOptions checked;
  checked.allocation_probe = &kProbe;
  for (auto* make :
       {+[](const TempDir& d) { return plugin_law(d, ""); },
        +[](const TempDir&) { return testing::shipped_controller("ball_pd.yaml"); },
        +[](const TempDir&) { return testing::shipped_controller("ball_servo.yaml"); }}) {
    ControllerHost host(make(dir), "checked", nullptr, checked);
    EXPECT_EQ(feed(host, 2000), 2000) << host.controller().kind();
    EXPECT_EQ(host.latched_fault(), LatchedFault::kNone) << host.controller().kind();
  }
}

std::atomic<std::int64_t> g_fake_now_ns{0};
std::int64_t fake_clock() { return g_fake_now_ns.load(); }

/// A law that blocks in step() until released: the status thread must see it stuck.
class BlockingLaw final : public core::Controller {
 public:
  std::string_view kind() const override { return "blocking"; }
  int channel_count() const override { return 1; }
  double sample_period_s() const override { return 1e-4; }
  const core::VoltageLimits& voltage_limits() const override { return limits_; }
  void reset() override {}
  void track(const core::PlantSignals&) override {}
  void step(const core::PlantSignals&, std::span<double> voltage_v) override {
    entered.store(true);
    while (!release.load()) std::this_thread::yield();
    voltage_v[0] = 0.0;
  }
  std::atomic<bool> entered{false}, release{false};

 private:
  core::VoltageLimits limits_{-30.0, 30.0};
};

TEST(PluginHost, AStepThatDoesNotReturnIsReportedStuck) {
  auto owned = std::make_unique<BlockingLaw>();
  BlockingLaw& law = *owned;
  g_fake_now_ns = 1'000'000'000;
  ControllerHost host(std::move(owned), "blocking", &fake_clock);
  std::thread loop([&] { host.on_sample(sample_at(1), fake_clock()); });
  while (!law.entered.load()) std::this_thread::yield();
  HostSnapshot snapshot;
  host.collect(snapshot);
  EXPECT_EQ(snapshot.stuck_for_ns, 0);  // just started
  g_fake_now_ns += 250'000'000;         // 250 ms later, still inside step()
  host.collect(snapshot);
  EXPECT_EQ(snapshot.state, HostState::kFault);
  EXPECT_EQ(snapshot.stuck_for_ns, 250'000'000);
  EXPECT_NE(host.take_events() & kEventLawStuck, 0u);
  law.release = true;
  loop.join();
  host.collect(snapshot);
  EXPECT_EQ(snapshot.stuck_for_ns, 0);
}

TEST(IsolatedLoad, ACrashIsReportedWithItsSignal) {
  const auto crash = crash_of_isolated_load([] { std::raise(SIGSEGV); });
  ASSERT_TRUE(crash.has_value());
  EXPECT_NE(crash->find("SIGSEGV (signal 11)"), std::string::npos) << *crash;
}

TEST(IsolatedLoad, AThrownErrorIsLeftToTheCaller) {
  EXPECT_FALSE(crash_of_isolated_load([] { throw std::runtime_error("bad file"); }).has_value());
  EXPECT_FALSE(crash_of_isolated_load([] {}).has_value());
}

TEST(IsolatedLoad, AHangAndAnExitAreReported) {
  const auto hang =
      crash_of_isolated_load([] { std::this_thread::sleep_for(std::chrono::seconds(30)); }, 0.3);
  ASSERT_TRUE(hang.has_value());
  EXPECT_NE(hang->find("did not finish within"), std::string::npos) << *hang;
  const auto exited = crash_of_isolated_load([] { std::exit(3); });
  ASSERT_TRUE(exited.has_value());
  EXPECT_NE(exited->find("status 3"), std::string::npos) << *exited;
}

}  // namespace
}  // namespace maglev::controller_node
