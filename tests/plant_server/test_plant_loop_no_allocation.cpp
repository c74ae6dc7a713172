// PlantLoop's 10 kHz path allocates nothing, whatever the tick does: prepare() + apply() run
// under LimitMalloc (malloc, Eigen and operator new) for the ball in every mode and branch —
// levitating on fresh commands, holding, the guard's takeover with and without a fallback
// law, a live switch, the voltage clamp and the current cut, invalid samples, a landing to
// touchdown — and, for every rig file in config/rigs/, its simulator as plant_server runs
// it (config::make_plant in a SimulatedRig) and its guard's fallback controller, alone and
// inside a PlantLoop. A new rig file is covered without touching this test.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "config/controller_config.h"
#include "config/controller_registry.h"
#include "config/rig_config.h"
#include "core/ball/ball_designs.h"
#include "core/ball/ball_plant.h"
#include "plant_server/plant_loop.h"
#include "plant_server/plant_setup.h"
#include "plant_server/rig_backend.h"
#include "tests/common/limit_malloc.h"
#include "tests/plant_server/ball_loop.h"

namespace maglev::plant_server {
namespace {

using maglev::testing::LimitMalloc;

using testing::BallLoop;
using testing::kPd;
using testing::kServo;

TEST(PlantLoopNoAllocation, ArmAndLevitateOnFreshCommands) {
  BallLoop h;
  int fresh = 0;
  {
    LimitMalloc guard;
    h.send(PlantMode::kArmed, kServo);
    h.run(100);
    h.send(PlantMode::kLevitate, kServo);
    for (int i = 0; i < 8000; ++i) fresh += h.tick().command_applied ? 1 : 0;
  }
  EXPECT_EQ(h.last.mode, PlantMode::kLevitate);
  EXPECT_GE(fresh, 7999);  // the first LEVITATE tick has no answer to an energised sample yet
  EXPECT_NEAR(h.last.signals.gap_m[0], h.ball.operating_gap_m, 0.02 * h.ball.operating_gap_m);
}

TEST(PlantLoopNoAllocation, HoldOnMissingCommands) {
  BallLoop h;
  h.levitate(kPd);
  h.pd_alive = false;
  int held = 0;
  {
    LimitMalloc guard;
    for (int i = 0; i < 40; ++i) {
      const TickRecord& r = h.tick();
      held += (r.deadline_miss && (r.flags & tick_flags::kHolding)) ? 1 : 0;
    }
  }
  EXPECT_EQ(held, 39);  // the first tick still applies the last answer
  EXPECT_EQ(h.last.mode, PlantMode::kLevitate);
}

TEST(PlantLoopNoAllocation, GuardTakesOverWithItsFallbackLawAndLands) {
  BallLoop h;
  h.levitate(kPd);
  h.pd_alive = false;
  int engaged = 0, ticks = 0;
  {
    LimitMalloc guard;
    while (h.last.mode != PlantMode::kOff && ticks < 20000) {
      engaged += h.tick().guard_engaged ? 1 : 0;
      ++ticks;
    }
  }
  EXPECT_EQ(engaged, 1);
  EXPECT_EQ(h.loop->guard_engagements(), 1u);
  EXPECT_EQ(h.last.mode, PlantMode::kOff);
  EXPECT_TRUE(h.last.flags & tick_flags::kLanded);
}

TEST(PlantLoopNoAllocation, GuardTakesOverWithoutAFallbackLawAndRampsDown) {
  BallLoop::Options options;
  options.with_fallback = false;
  BallLoop h(options);
  h.levitate(kPd);
  h.pd_alive = false;
  int ticks = 0;
  {
    LimitMalloc guard;
    ticks = h.run_until(PlantMode::kOff, 20000);
  }
  EXPECT_EQ(h.loop->guard_engagements(), 1u);
  EXPECT_EQ(h.last.mode, PlantMode::kOff);
  EXPECT_GT(ticks, 50);
}

TEST(PlantLoopNoAllocation, LiveSwitchAtTheAnnouncedSeq) {
  BallLoop h;
  h.levitate(kPd);
  const std::uint64_t n = h.k + 20;
  std::uint64_t switched_at = 0;
  {
    LimitMalloc guard;
    h.send(PlantMode::kLevitate, kServo, n);
    while (h.k < n + 200) {
      const TickRecord& r = h.tick();
      if (r.switched) switched_at = r.signals.seq;
    }
  }
  EXPECT_EQ(switched_at, n);
  EXPECT_EQ(h.last.active_key, kServo);
}

TEST(PlantLoopNoAllocation, VoltageClamp) {
  BallLoop h;
  h.levitate(kPd);
  int clamped = 0;
  {
    LimitMalloc guard;
    h.override_v = 1e3;  // far beyond the rig's +30 V
    for (int i = 0; i < 10; ++i) clamped += (h.tick().flags & tick_flags::kClamped) ? 1 : 0;
    h.override_v = -1e3;
    for (int i = 0; i < 10; ++i) clamped += (h.tick().flags & tick_flags::kClamped) ? 1 : 0;
    h.override_v = std::nan("");  // NaN: rejected, held instead
    h.pd_alive = false;
    h.servo_alive = false;
    h.tick();
    h.pd_alive = true;
    h.mailbox.post(kPd, h.k - 1, 1, &h.override_v, 0);
    h.tick();
  }
  EXPECT_GE(clamped, 19);
  EXPECT_GE(h.loop->commands_rejected_invalid(), 1u);
}

TEST(PlantLoopNoAllocation, CurrentLimitCutsTheDrive) {
  BallLoop::Options options;
  options.current_max_a = 0.2;  // below the ball's lift-off current: the cut must act
  BallLoop h(options);
  int cut = 0;
  {
    LimitMalloc guard;
    h.send(PlantMode::kArmed, kServo);
    h.run(100);
    h.send(PlantMode::kLevitate, kServo);
    for (int i = 0; i < 3000; ++i) {
      const TickRecord& r = h.tick();
      cut += ((r.flags & tick_flags::kClamped) && r.signals.applied_voltage_v[0] == 0.0) ? 1 : 0;
    }
  }
  EXPECT_GT(cut, 0);
}

TEST(PlantLoopNoAllocation, InvalidSamplesHoldThenHandToTheGuard) {
  BallLoop h;
  h.levitate(kPd);
  int invalid = 0;
  {
    LimitMalloc guard;
    h.rig->lost_reads = 5;  // a short burst: held, then fresh answers again
    for (int i = 0; i < 50; ++i) invalid += h.tick().sample_valid ? 0 : 1;
    h.rig->lost_reads = 200;  // a long one: the guard takes over, and decays without samples
    h.run(300);
  }
  EXPECT_EQ(invalid, 5);
  EXPECT_EQ(h.loop->invalid_samples(), 205u);
  EXPECT_EQ(h.loop->guard_engagements(), 1u);
}

TEST(PlantLoopNoAllocation, LandToTouchdown) {
  BallLoop h;
  h.levitate(kServo);
  int ticks = 0;
  {
    LimitMalloc guard;
    h.send(PlantMode::kLand, kServo);
    ticks = h.run_until(PlantMode::kOff, 20000);
  }
  EXPECT_EQ(h.last.mode, PlantMode::kOff);
  EXPECT_TRUE(h.last.flags & tick_flags::kLanded);
  EXPECT_EQ(h.loop->guard_engagements(), 0u);
  EXPECT_GT(ticks, 100);
}

TEST(PlantLoopNoAllocation, SupervisorLossStopAndEstop) {
  BallLoop h;
  h.levitate(kServo);
  {
    LimitMalloc guard;
    h.last = h.loop->prepare(h.k++, h.directive, h.mailbox, /*supervisor_alive=*/false, false);
    h.loop->apply();
    h.run(100);
    h.send(PlantMode::kEstop, kServo);
    h.run(10);
  }
  EXPECT_EQ(h.loop->guard_engagements(), 1u);
  EXPECT_EQ(h.last.mode, PlantMode::kEstop);
  BallLoop stop;
  stop.levitate(kServo);
  {
    LimitMalloc guard;
    stop.last = stop.loop->prepare(stop.k++, stop.directive, stop.mailbox, true,
                                   /*stop_requested=*/true);
    stop.loop->apply();
    stop.run(100);
  }
  EXPECT_EQ(stop.last.mode, PlantMode::kFallback);
}

// ---- every shipped rig ----------------------------------------------------------------------

std::vector<std::filesystem::path> shipped_rigs() {
  std::vector<std::filesystem::path> rigs;
  for (const auto& entry : std::filesystem::directory_iterator(
           std::filesystem::path(MAGLEV_SOURCE_DIR) / "config/rigs")) {
    if (entry.path().extension() == ".yaml") rigs.push_back(entry.path());
  }
  std::sort(rigs.begin(), rigs.end());
  return rigs;
}

/// One rig file: its simulator and fallback law as plant_server builds them.
class ShippedRig : public ::testing::TestWithParam<std::filesystem::path> {
 protected:
  void SetUp() override {
    rig = config::load_rig(GetParam());
    n = rig.channel_count();
    ASSERT_FALSE(rig.guard.fallback_controller.empty()) << GetParam();
    fallback_config = config::load_controller(rig.guard.fallback_controller);
  }
  std::unique_ptr<core::Controller> make_fallback() const {
    return config::make_controller(fallback_config, rig);
  }
  config::RigConfig rig;
  config::ControllerConfig fallback_config;
  int n = 0;
};

TEST_P(ShippedRig, PlantTickAllocatesNothing) {
  SimulatedRig sim(config::make_plant(rig));
  core::PlantSignals s;
  core::ChannelArray u{};
  const std::span<const double> drive(u.data(), static_cast<std::size_t>(n));
  {
    LimitMalloc guard;
    // Pulled up towards the magnet faces, released onto the support, one coil only: free
    // flight and the contact cases of every model.
    for (int k = 0; k < 600; ++k) {
      sim.read(s);
      u.fill(0.0);
      if (k < 200) std::fill_n(u.begin(), n, 0.5 * rig.limits.voltage_max_v);
      if (k >= 400) u[0] = 0.5 * rig.limits.voltage_max_v;
      sim.write(drive);
      sim.finish_tick(rig.sample_period_s);
    }
  }
  for (int c = 0; c < n; ++c) EXPECT_TRUE(std::isfinite(s.gap_m[c])) << c;
}

TEST_P(ShippedRig, FallbackControllerAllocatesNothing) {
  SimulatedRig sim(config::make_plant(rig));
  const std::unique_ptr<core::Controller> law = make_fallback();
  core::PlantSignals s;
  core::ChannelArray u{}, next{};
  const core::VoltageLimits limits{rig.limits.voltage_min_v, rig.limits.voltage_max_v};
  {
    LimitMalloc guard;
    for (int k = 0; k < 600; ++k) {
      sim.read(s);
      s.channel_count = n;
      s.seq = static_cast<std::uint64_t>(k);
      s.t_s = k * rig.sample_period_s;
      for (int c = 0; c < n; ++c) s.reference_m[c] = rig.travel[c].operating_gap_m;
      s.applied_voltage_v = u;
      law->track(s);
      law->step(s, std::span<double>(next.data(), static_cast<std::size_t>(n)));
      for (int c = 0; c < n; ++c) u[c] = limits.clamp(next[c]);
      sim.write(std::span<const double>(u.data(), static_cast<std::size_t>(n)));
      sim.finish_tick(rig.sample_period_s);
    }
  }
  for (int c = 0; c < n; ++c) EXPECT_TRUE(std::isfinite(u[c])) << c;
}

// The rig's own fallback law levitates it through the loop as the active controller (key 1),
// then goes silent: hold, the guard's takeover with the shadowed fallback, its landing.
TEST_P(ShippedRig, PlantLoopLevitatesThenTheGuardLands) {
  SimulatedRig sim(config::make_plant(rig));
  PlantLoop loop(sim, make_fallback(), loop_settings(rig));  // plant_server's own settings
  const std::unique_ptr<core::Controller> active = make_fallback();
  CommandMailbox mailbox;
  Directive directive;
  directive.directive_seq = 1;
  directive.mode = PlantMode::kArmed;
  directive.active_key = 1;
  for (int c = 0; c < n; ++c) directive.reference_target_m[c] = rig.travel[c].operating_gap_m;
  directive.reference_rate_m_s = rig.reference_rate_m_s;
  bool answering = true;
  std::uint64_t k = 0;
  core::ChannelArray v{};
  const auto tick = [&] {
    const TickRecord& r = loop.prepare(k, directive, mailbox, true, false);
    if (answering) {
      active->track(r.signals);
      active->step(r.signals, std::span<double>(v.data(), static_cast<std::size_t>(n)));
      mailbox.post(1, r.signals.seq, n, v.data(), 0);
    }
    loop.apply();
    ++k;
  };
  {
    LimitMalloc guard;
    for (int i = 0; i < 50; ++i) tick();
    directive.directive_seq = 2;
    directive.mode = PlantMode::kLevitate;
    for (int i = 0; i < 400; ++i) tick();
    answering = false;
    for (int i = 0; i < 400; ++i) tick();
  }
  EXPECT_EQ(loop.guard_engagements(), 1u);
}

INSTANTIATE_TEST_SUITE_P(ConfigRigs, ShippedRig, ::testing::ValuesIn(shipped_rigs()),
                         [](const ::testing::TestParamInfo<std::filesystem::path>& info) {
                           return info.param.stem().string();
                         });

}  // namespace
}  // namespace maglev::plant_server
