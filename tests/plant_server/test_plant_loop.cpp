// The plant's per-tick logic against the nonlinear ball, with controllers hosted in the
// test and their commands posted to the mailbox as the DDS listener would: levitation,
// exact switching, hold then guarded landing, NaN rejection, supervisor loss.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "core/ball/ball_designs.h"
#include "core/ball/ball_plant.h"
#include "plant_server/plant_loop.h"

namespace maglev::plant_server {
namespace {

constexpr std::uint32_t kPd = 101;
constexpr std::uint32_t kServo = 202;

struct Harness {
  core::BallParameters ball;
  std::unique_ptr<SimulatedRig> rig;
  std::unique_ptr<PlantLoop> loop;
  CommandMailbox mailbox;
  Directive directive;
  std::unique_ptr<core::Controller> pd, servo;
  bool pd_alive = true, servo_alive = true;
  bool pd_nan = false;
  bool supervisor_alive = true;
  std::uint64_t k = 0;
  TickRecord last;

  explicit Harness(bool with_fallback = true) {
    rig = std::make_unique<SimulatedRig>(std::make_unique<core::BallPlant>(ball));
    LoopSettings settings;
    settings.guard.hold_ticks = 50;
    settings.support_gap_m.fill(ball.support_gap_m);
    std::unique_ptr<core::Controller> fallback;
    if (with_fallback) fallback = std::make_unique<core::PdController>(core::design_ball_pd(ball));
    loop = std::make_unique<PlantLoop>(*rig, std::move(fallback), settings);
    pd = std::make_unique<core::PdController>(core::design_ball_pd(ball));
    servo = std::make_unique<core::ServoStateFeedbackController>(core::design_ball_servo(ball));
  }

  void answer(core::Controller& c, std::uint32_t key, const core::PlantSignals& s, bool nan) {
    std::array<double, 1> v{};
    c.track(s);
    c.step(s, v);
    if (nan) v[0] = std::nan("");
    mailbox.post(key, s.seq, 1, v.data(), static_cast<std::int64_t>(s.seq));
  }

  const TickRecord& tick() {
    last = loop->prepare(k, directive, mailbox, supervisor_alive, false);
    if (pd_alive) answer(*pd, kPd, last.signals, pd_nan);
    if (servo_alive) answer(*servo, kServo, last.signals, false);
    loop->apply();
    ++k;
    return last;
  }
  void run(double seconds) {
    for (int i = 0; i < static_cast<int>(seconds / 1e-4); ++i) tick();
  }
  void send(PlantMode mode, std::uint32_t active, std::uint64_t switch_at = 0) {
    directive.directive_seq += 1;
    directive.mode = mode;
    directive.active_key = active;
    directive.switch_at_seq = switch_at;
    directive.reference_target_m.fill(ball.operating_gap_m);
    directive.reference_rate_m_s = 0.004;
  }
  double gap() const { return last.signals.gap_m[0]; }
  /// Arms with `key` active, levitates, and lets it rise and settle for `seconds`.
  void levitate(std::uint32_t key, double seconds) {
    send(PlantMode::kArmed, key);
    run(0.01);
    send(PlantMode::kLevitate, key);
    run(seconds);
  }
};

TEST(PlantLoop, RestsDeEnergisedUntilToldOtherwise) {
  Harness h;
  h.run(0.2);
  EXPECT_EQ(h.last.mode, PlantMode::kOff);
  EXPECT_EQ(h.last.signals.applied_voltage_v[0], 0.0);
  EXPECT_NEAR(h.gap(), h.ball.support_gap_m, 1e-12);
  EXPECT_TRUE(h.last.flags & tick_flags::kLanded);
  EXPECT_FALSE(h.last.flags & tick_flags::kEnergised);
}

TEST(PlantLoop, LevitatesUnderTheActiveControllerAndHolds) {
  Harness h;
  h.send(PlantMode::kArmed, kServo);
  h.run(0.05);
  EXPECT_EQ(h.last.active_key, kServo);
  h.send(PlantMode::kLevitate, kServo);
  h.run(1.5);  // 1.4 mm at 4 mm/s = 0.35 s ramp, then settle
  EXPECT_EQ(h.last.mode, PlantMode::kLevitate);
  EXPECT_NEAR(h.gap(), h.ball.operating_gap_m, 0.01 * h.ball.operating_gap_m);
  EXPECT_EQ(h.loop->guard_engagements(), 0u);
  EXPECT_NEAR(h.last.signals.reference_m[0], h.ball.operating_gap_m, 1e-12);
}

TEST(PlantLoop, SwitchHappensExactlyAtTheAnnouncedSeq) {
  Harness h;
  h.levitate(kPd, 1.0);
  const std::uint64_t n = h.k + 20;
  h.send(PlantMode::kLevitate, kServo, n);
  std::uint64_t first_servo_tick = 0;
  double u_before = 0, u_at = 0;
  while (h.k < n + 10) {
    const auto& r = h.tick();
    EXPECT_FALSE(r.deadline_miss);
    if (r.active_key == kServo && first_servo_tick == 0) {
      first_servo_tick = r.signals.seq;
      u_at = r.signals.applied_voltage_v[0];
    }
    if (r.signals.seq + 1 == n) u_before = r.signals.applied_voltage_v[0];
  }
  EXPECT_EQ(first_servo_tick, n);
  EXPECT_LT(std::abs(u_at - u_before), 0.01 * 60.0) << "bump at the switch";
  h.run(1.0);
  EXPECT_NEAR(h.gap(), h.ball.operating_gap_m, 0.01 * h.ball.operating_gap_m);
}

TEST(PlantLoop, MissingCommandsAreHeldThenTheGuardLandsAndDeEnergises) {
  Harness h;
  h.levitate(kPd, 1.0);
  h.pd_alive = false;                    // the active controller dies after answering sample k-1
  EXPECT_FALSE(h.tick().deadline_miss);  // its last answer is still applied
  const double held = h.last.signals.applied_voltage_v[0];
  for (int i = 1; i < 50; ++i) {
    const auto& r = h.tick();
    ASSERT_TRUE(r.deadline_miss);
    ASSERT_TRUE(r.flags & tick_flags::kHolding);
    ASSERT_EQ(r.mode, PlantMode::kLevitate) << "guard too early at miss " << i;
    ASSERT_DOUBLE_EQ(r.signals.applied_voltage_v[0], held);
  }
  const auto& engaged = h.tick();  // 50th consecutive miss
  EXPECT_TRUE(engaged.guard_engaged);
  EXPECT_EQ(engaged.mode, PlantMode::kFallback);
  EXPECT_TRUE(engaged.flags & tick_flags::kGuardActive);
  EXPECT_EQ(h.loop->guard_engagements(), 1u);
  // The landing: reference ramps 1.4 mm at 5 mm/s, then 100 ticks on the support.
  int ticks = 0;
  while (h.last.mode != PlantMode::kOff && ticks < 20000) {
    h.tick();
    ++ticks;
    ASSERT_LE(std::abs(h.last.signals.applied_voltage_v[0]), 30.0);
  }
  EXPECT_EQ(h.last.mode, PlantMode::kOff);
  EXPECT_LT(ticks, 6000) << "landing took " << ticks << " ticks";
  EXPECT_TRUE(h.last.flags & tick_flags::kLanded);
  EXPECT_EQ(h.last.signals.applied_voltage_v[0], 0.0);
  // A stale LEVITATE directive does not re-energise; a new one does.
  h.run(0.01);
  EXPECT_EQ(h.last.mode, PlantMode::kOff);
}

TEST(PlantLoop, GuardedLandingIsGentle) {
  Harness h;
  h.levitate(kPd, 1.0);
  h.pd_alive = false;
  double max_speed = 0.0;
  double previous_gap = h.gap();
  for (int i = 0; i < 6000 && h.last.mode != PlantMode::kOff; ++i) {
    h.tick();
    max_speed = std::max(max_speed, std::abs(h.gap() - previous_gap) / 1e-4);
    previous_gap = h.gap();
  }
  EXPECT_LT(max_speed, 0.05) << "touchdown faster than 5 cm/s is a drop, not a landing";
}

TEST(PlantLoop, NonFiniteCommandsNeverReachTheCoil) {
  Harness h;
  h.levitate(kPd, 0.5);
  h.pd_nan = true;
  for (int i = 0; i < 200; ++i) {
    const auto& r = h.tick();
    ASSERT_TRUE(std::isfinite(r.signals.applied_voltage_v[0]));
  }
  EXPECT_GE(h.loop->commands_rejected_invalid(), 49u);
  EXPECT_EQ(h.last.mode, PlantMode::kFallback);
}

TEST(PlantLoop, LosingTheSupervisorWhileLevitatingLands) {
  Harness h;
  h.levitate(kServo, 1.0);
  h.supervisor_alive = false;
  h.tick();
  EXPECT_EQ(h.last.mode, PlantMode::kFallback);
  h.run(1.0);
  EXPECT_EQ(h.last.mode, PlantMode::kOff);
}

TEST(PlantLoop, LandDirectiveLandsAndReportsOff) {
  Harness h;
  h.levitate(kServo, 1.0);
  h.send(PlantMode::kLand, kServo);
  h.run(1.0);
  EXPECT_EQ(h.last.mode, PlantMode::kOff);
  EXPECT_TRUE(h.last.flags & tick_flags::kLanded);
  EXPECT_EQ(h.loop->guard_engagements(), 0u);
}

TEST(PlantLoop, EstopCutsTheDriveAtOnce) {
  Harness h;
  h.levitate(kServo, 1.0);
  h.send(PlantMode::kEstop, kServo);
  h.tick();
  EXPECT_EQ(h.last.mode, PlantMode::kEstop);
  EXPECT_EQ(h.last.signals.applied_voltage_v[0], 0.0);
}

TEST(PlantLoop, WithoutSafetyControllerTheFallbackRampsTheVoltageDown) {
  Harness h(/*with_fallback=*/false);
  h.levitate(kPd, 1.0);
  h.pd_alive = false;
  h.run(0.5);
  EXPECT_EQ(h.last.mode, PlantMode::kOff);
  EXPECT_EQ(h.last.signals.applied_voltage_v[0], 0.0);
}

}  // namespace
}  // namespace maglev::plant_server
