// The plant's per-tick logic against the nonlinear ball, with controllers hosted in the
// test and their commands posted to the mailbox as the DDS listener would: levitation,
// exact switching, hold then guarded landing, NaN rejection, supervisor loss.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "core/ball/ball_designs.h"
#include "core/ball/ball_plant.h"
#include "plant_server/plant_loop.h"
#include "tests/plant_server/ball_loop.h"

namespace maglev::plant_server {
namespace {

using testing::BallLoop;
using testing::kPd;
using testing::kServo;

TEST(PlantLoop, RestsDeEnergisedUntilToldOtherwise) {
  BallLoop h;
  h.run_for(0.2);
  EXPECT_EQ(h.last.mode, PlantMode::kOff);
  EXPECT_EQ(h.last.signals.applied_voltage_v[0], 0.0);
  EXPECT_NEAR(h.gap(), h.ball.support_gap_m, 1e-12);
  EXPECT_TRUE(h.last.flags & tick_flags::kLanded);
  EXPECT_FALSE(h.last.flags & tick_flags::kEnergised);
}

TEST(PlantLoop, LevitatesUnderTheActiveControllerAndHolds) {
  BallLoop h;
  h.send(PlantMode::kArmed, kServo);
  h.run_for(0.05);
  EXPECT_EQ(h.last.active_key, kServo);
  h.send(PlantMode::kLevitate, kServo);
  h.run_for(1.5);  // 1.4 mm at 4 mm/s = 0.35 s ramp, then settle
  EXPECT_EQ(h.last.mode, PlantMode::kLevitate);
  EXPECT_NEAR(h.gap(), h.ball.operating_gap_m, 0.01 * h.ball.operating_gap_m);
  EXPECT_EQ(h.loop->guard_engagements(), 0u);
  EXPECT_NEAR(h.last.signals.reference_m[0], h.ball.operating_gap_m, 1e-12);
}

TEST(PlantLoop, SwitchHappensExactlyAtTheAnnouncedSeq) {
  BallLoop h;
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
  h.run_for(1.0);
  EXPECT_NEAR(h.gap(), h.ball.operating_gap_m, 0.01 * h.ball.operating_gap_m);
}

TEST(PlantLoop, MissingCommandsAreHeldThenTheGuardLandsAndDeEnergises) {
  BallLoop h;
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
  h.run_for(0.01);
  EXPECT_EQ(h.last.mode, PlantMode::kOff);
}

TEST(PlantLoop, GuardedLandingIsGentle) {
  BallLoop h;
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
  BallLoop h;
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
  BallLoop h;
  h.levitate(kServo, 1.0);
  h.supervisor_alive = false;
  h.tick();
  EXPECT_EQ(h.last.mode, PlantMode::kFallback);
  h.run_for(1.0);
  EXPECT_EQ(h.last.mode, PlantMode::kOff);
}

TEST(PlantLoop, LandDirectiveLandsAndReportsOff) {
  BallLoop h;
  h.levitate(kServo, 1.0);
  h.send(PlantMode::kLand, kServo);
  h.run_for(1.0);
  EXPECT_EQ(h.last.mode, PlantMode::kOff);
  EXPECT_TRUE(h.last.flags & tick_flags::kLanded);
  EXPECT_EQ(h.loop->guard_engagements(), 0u);
}

// Levitates, lets the supervisor's heartbeat stop until the guard has landed the ball, then brings
// the supervisor back.
void land_on_the_lost_heartbeat_and_resume(BallLoop& h) {
  h.levitate(kServo, 1.0);
  h.supervisor_alive = false;
  h.run_for(1.5);
  ASSERT_EQ(h.last.mode, PlantMode::kOff);
  h.supervisor_alive = true;
}

void expect_stays_off(BallLoop& h, int ticks) {
  for (int i = 0; i < ticks; ++i) {
    h.tick();
    ASSERT_EQ(h.last.mode, PlantMode::kOff) << "at tick " << i;
    ASSERT_FALSE(h.last.flags & tick_flags::kEnergised) << "at tick " << i;
  }
}

// The fault matrix found it: a supervisor SIGSTOPped for 5 s resumes, trips and sends LAND to a
// plant its guard had already landed, which energised the coils again to "land" a landed ball.
TEST(PlantLoop, ALandDirectiveToALandedPlantLeavesItDeEnergised) {
  BallLoop h;
  ASSERT_NO_FATAL_FAILURE(land_on_the_lost_heartbeat_and_resume(h));
  h.send(PlantMode::kLand, kServo);
  ASSERT_NO_FATAL_FAILURE(expect_stays_off(h, 5000));
}

// The fault matrix found it too: the supervisor resumed from a 5 s stop re-sent LEVITATE (its
// controllers' liveness had changed) before it noticed the landing, and the landed ball was
// lifted again. After a guard landing only a re-arm (OFF or ARMED first) flies again.
TEST(PlantLoop, AfterAGuardLandingALevitateDirectiveFliesOnlyOnceReArmed) {
  BallLoop h;
  ASSERT_NO_FATAL_FAILURE(land_on_the_lost_heartbeat_and_resume(h));
  h.send(PlantMode::kLevitate, kServo);
  ASSERT_NO_FATAL_FAILURE(expect_stays_off(h, 5000));
  EXPECT_EQ(h.loop->levitate_refused_after_guard(), 1u);
  h.send(PlantMode::kLand, kServo);  // a LAND neither flies nor re-arms
  h.tick();
  h.send(PlantMode::kLevitate, kServo);
  h.tick();
  EXPECT_EQ(h.last.mode, PlantMode::kOff);
  EXPECT_EQ(h.loop->levitate_refused_after_guard(), 2u);
  h.levitate(kServo, 1.0);  // ARMED, then LEVITATE: flies
  EXPECT_EQ(h.last.mode, PlantMode::kLevitate);
  EXPECT_TRUE(h.last.flags & tick_flags::kEnergised);
  EXPECT_EQ(h.loop->levitate_refused_after_guard(), 2u);
}

TEST(PlantLoop, EstopCutsTheDriveAtOnce) {
  BallLoop h;
  h.levitate(kServo, 1.0);
  h.send(PlantMode::kEstop, kServo);
  h.tick();
  EXPECT_EQ(h.last.mode, PlantMode::kEstop);
  EXPECT_EQ(h.last.signals.applied_voltage_v[0], 0.0);
}

TEST(PlantLoop, WithoutSafetyControllerTheFallbackRampsTheVoltageDown) {
  BallLoop h({.with_fallback = false});
  h.levitate(kPd, 1.0);
  h.pd_alive = false;
  h.run_for(0.5);
  EXPECT_EQ(h.last.mode, PlantMode::kOff);
  EXPECT_EQ(h.last.signals.applied_voltage_v[0], 0.0);
}

}  // namespace
}  // namespace maglev::plant_server
