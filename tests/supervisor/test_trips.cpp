// Every trip fires on its condition (and not before its duration), names its cause and
// subject, latches, and drives the rig to a safe state.
#include <gtest/gtest.h>

#include <array>

#include "state_machine_fixture.h"

namespace maglev::supervisor::test {
namespace {

PlantOutput levitating(double gap_m = kOperatingGapM, double reference_m = kOperatingGapM) {
  return PlantOutput{msg::PLANT_MODE_LEVITATE, msg::SAMPLE_FLAG_ENERGISED, gap_m, reference_m, 0.9};
}

class TripTest : public StateMachineTest {
 protected:
  void expect_tripped_to_landing(std::uint32_t cause, const std::string& subject) {
    EXPECT_TRUE(has_trip(cause, subject))
        << "trip " << cause << " on " << subject << " not latched";
    EXPECT_EQ(sm_->state(), msg::SUPERVISOR_STATE_LANDING);
    const auto* trip = last_event(msg::EVENT_TRIP);
    ASSERT_NE(trip, nullptr);
    EXPECT_EQ(trip->trip_cause(), cause);
    EXPECT_EQ(trip->subject().to_string(), subject);
    bool via_tripped = false;
    for (const auto& e : events_of(msg::EVENT_STATE_CHANGE)) {
      via_tripped = via_tripped || e.text().to_string().rfind("LEVITATING -> TRIPPED", 0) == 0;
    }
    EXPECT_TRUE(via_tripped);
  }

  /// Feeds `ticks` samples of a four-channel rig levitating with these per-channel
  /// currents and gap errors (reference at the operating gap).
  void run_four_channels(int ticks, const std::array<double, 4>& currents_a,
                         const std::array<double, 4>& gap_errors_m) {
    for (int i = 0; i < ticks; ++i) {
      auto s = next_sample(levitating());
      s.channel_count(4);
      for (std::size_t c = 0; c < 4; ++c) {
        s.reference_m()[c] = kOperatingGapM;
        s.gap_m()[c] = kOperatingGapM + gap_errors_m[c];
        s.coil_current_a()[c] = currents_a[c];
      }
      feed(s);
    }
  }
};

TEST_F(TripTest, GapOutOfBandTripsOnlyAfterItsDuration) {
  bring_to_levitating();
  // 3 mm off (band 2 mm) for 40 ms (< 50 ms): no trip; the condition then clears.
  run_ticks(400, levitating(kOperatingGapM + 3e-3));
  run_ticks(10, levitating());
  EXPECT_TRUE(sm_->latched_trips().empty());
  EXPECT_EQ(sm_->state(), msg::SUPERVISOR_STATE_LEVITATING);
  // Held for longer than 50 ms: trip.
  run_ticks(600, levitating(kOperatingGapM + 3e-3));
  expect_tripped_to_landing(msg::TRIP_GAP_OUT_OF_BAND, "channel 0");
  EXPECT_EQ(sm_->directive().plant_mode(), msg::PLANT_MODE_LAND);
  // Latched: still there after the gap recovers and the plant lands.
  run_ticks(100, levitating());
  run_ticks(10, PlantOutput{});
  EXPECT_EQ(sm_->state(), msg::SUPERVISOR_STATE_IDLE);
  EXPECT_TRUE(has_trip(msg::TRIP_GAP_OUT_OF_BAND, "channel 0"));
}

TEST_F(TripTest, GapBandIsNotEvaluatedWhileTheReferenceRamps) {
  auto config = test_config();
  config.reference_rate_m_s = 1e-3;
  reset_machine(config);
  bring_to_levitating();  // its samples have the reference at the target: ramp finished
  EXPECT_EQ(request(msg::REQUEST_STEP, {}, -2e-3).kind(), msg::EVENT_OPERATOR_ACTION);
  // Reference still ramping (not at the new target), gap far from it: no trip.
  run_ticks(1000, levitating(kOperatingGapM + 2e-3, kOperatingGapM - 1e-3));
  EXPECT_TRUE(sm_->latched_trips().empty());
  // Ramp done (reference at target), gap still off: trips.
  run_ticks(1000, levitating(kOperatingGapM + 2e-3, kOperatingGapM - 2e-3));
  EXPECT_TRUE(has_trip(msg::TRIP_GAP_OUT_OF_BAND, "channel 0"));
}

TEST_F(TripTest, OverCurrentTripsAfterItsDuration) {
  bring_to_levitating();
  auto hot = levitating();
  hot.current_a = 2.5;  // > 2.0 A (PlantInfo.current_max_a, no limit in the config)
  run_ticks(150, hot);  // 15 ms < 20 ms
  EXPECT_TRUE(sm_->latched_trips().empty());
  run_ticks(100, hot);
  expect_tripped_to_landing(msg::TRIP_OVER_CURRENT, "channel 0");
}

TEST_F(TripTest, OverCurrentLimitFromTheConfigWins) {
  auto config = test_config();
  config.trips.over_current_a = 1.0;
  reset_machine(config);
  bring_to_levitating();
  auto warm = levitating();
  warm.current_a = -1.5;  // the magnitude counts
  run_ticks(300, warm);
  EXPECT_TRUE(has_trip(msg::TRIP_OVER_CURRENT, "channel 0"));
}

TEST_F(TripTest, SaturationTripsWhenClampedForLongerThanItsDuration) {
  bring_to_levitating();
  auto clamped = levitating();
  clamped.flags |= msg::SAMPLE_FLAG_CLAMPED;
  run_ticks(1500, clamped);  // 150 ms < 200 ms
  run_ticks(1, levitating());
  EXPECT_TRUE(sm_->latched_trips().empty());
  run_ticks(2500, clamped);
  expect_tripped_to_landing(msg::TRIP_SATURATION, "plant");
}

TEST_F(TripTest, DeadlineMissRateOverTheWindowTrips) {
  bring_to_levitating();
  msg::LoopStats stats;
  stats.window_first_seq(1);
  stats.window_last_seq(1000);
  stats.deadline_misses_window(10);  // exactly 1 %: not over
  sm_->on_loop_stats(stats, wall_ns_);
  EXPECT_TRUE(sm_->latched_trips().empty());
  stats.deadline_misses_window(25);  // 2.5 %
  sm_->on_loop_stats(stats, wall_ns_);
  run_ticks(1);
  expect_tripped_to_landing(msg::TRIP_DEADLINE_MISS_RATE, "plant");
  EXPECT_NE(sm_->latched_trips()[0].detail().to_string().find("25 deadline misses in 1000 ticks"),
            std::string::npos);
}

TEST_F(TripTest, ControllerLostByStatusTimeoutNamesTheActiveController) {
  bring_to_levitating();
  alive_ = {"servo"};  // pd stops reporting
  run_ticks(3500);     // 0.35 s: the last status is < 0.5 s old
  EXPECT_TRUE(sm_->latched_trips().empty());
  run_ticks(3000);
  expect_tripped_to_landing(msg::TRIP_CONTROLLER_LOST, "pd");
  EXPECT_NE(sm_->latched_trips()[0].detail().to_string().find("no controller/status"),
            std::string::npos);
  EXPECT_EQ(sm_->directive().plant_mode(), msg::PLANT_MODE_LAND);
}

TEST_F(TripTest, ControllerLostWhenThePlantReportsFallback) {
  bring_to_levitating();
  const auto directive_seq = sm_->directive().directive_seq();
  run_ticks(5, PlantOutput{msg::PLANT_MODE_FALLBACK,
                           msg::SAMPLE_FLAG_ENERGISED | msg::SAMPLE_FLAG_GUARD_ACTIVE,
                           kOperatingGapM, kOperatingGapM, 0.9});
  expect_tripped_to_landing(msg::TRIP_CONTROLLER_LOST, "pd");
  EXPECT_NE(sm_->latched_trips()[0].detail().to_string().find("FALLBACK"), std::string::npos);
  // The plant's guard lands the object itself: no LAND that would hand the coils back.
  EXPECT_EQ(sm_->directive().directive_seq(), directive_seq);
  run_ticks(10, PlantOutput{});
  EXPECT_EQ(sm_->state(), msg::SUPERVISOR_STATE_IDLE);
}

TEST_F(TripTest, ControllerLostWhenThePlantReportsGuardActive) {
  bring_to_levitating();
  run_ticks(1, PlantOutput{msg::PLANT_MODE_LEVITATE,
                           msg::SAMPLE_FLAG_ENERGISED | msg::SAMPLE_FLAG_GUARD_ACTIVE,
                           kOperatingGapM, kOperatingGapM, 0.9});
  EXPECT_TRUE(has_trip(msg::TRIP_CONTROLLER_LOST, "pd"));
  EXPECT_NE(sm_->latched_trips()[0].detail().to_string().find("GUARD_ACTIVE"), std::string::npos);
}

TEST_F(TripTest, PlantStaleTripsWhenNotIdle) {
  bring_to_idle();
  run_wall(1.0);  // IDLE: a quiet plant is no trip
  EXPECT_TRUE(sm_->latched_trips().empty());
  bring_to_levitating();
  run_wall(0.4);
  EXPECT_TRUE(sm_->latched_trips().empty());
  run_wall(0.2);
  expect_tripped_to_landing(msg::TRIP_PLANT_STALE, "plant");
}

// A supervisor stopped for 5 s (SIGSTOP, a starved host) resumes with its input queued: a
// controller's status and plant samples run before its timer. It names itself, not the plant or a
// controller, and lands; a shorter pause than the plant-stale timeout is no trip.
TEST_F(TripTest, ASupervisorThatRanNothingForLongerThanThePlantStaleTimeoutNamesItself) {
  bring_to_levitating();
  wall_ns_ += 400'000'000;  // 0.4 s: within the 0.5 s the plant may stay silent
  run_ticks(100);
  EXPECT_TRUE(sm_->latched_trips().empty());
  wall_ns_ += 5'000'000'000;
  status("servo");
  expect_tripped_to_landing(msg::TRIP_SUPERVISOR_STALLED, "supervisor");
  ASSERT_EQ(sm_->latched_trips().size(), 1u);
  EXPECT_NE(sm_->latched_trips()[0].detail().to_string().find("for 5.00 s"), std::string::npos)
      << sm_->latched_trips()[0].detail().to_string();
  EXPECT_EQ(sm_->directive().plant_mode(), msg::PLANT_MODE_LAND);
}

TEST_F(TripTest, TripWhileArmedDeEnergises) {
  bring_to_armed();
  run_wall(1.0);
  EXPECT_TRUE(has_trip(msg::TRIP_PLANT_STALE, "plant"));
  EXPECT_EQ(sm_->state(), msg::SUPERVISOR_STATE_IDLE);
  EXPECT_EQ(sm_->directive().plant_mode(), msg::PLANT_MODE_OFF);
}

TEST_F(TripTest, ATripLatchesOnceAndIsAnnouncedOnce) {
  bring_to_levitating();
  auto hot = levitating();
  hot.current_a = 3.0;
  run_ticks(2000, hot);
  EXPECT_EQ(sm_->latched_trips().size(), 1u);
  EXPECT_EQ(events_of(msg::EVENT_TRIP).size(), 1u);
}

// Feeds `ticks` samples of a four-channel rig levitating with these per-channel currents
// and gap errors (reference at the operating gap).
// On a multi-channel rig a trip names the first channel over its limit, even when a later
// one is further over.
TEST_F(TripTest, OverCurrentOnSeveralChannelsNamesTheFirst) {
  bring_to_levitating();
  run_four_channels(300, {0.9, 2.5, 3.5, -2.2}, {});  // limit 2.0 A: 1, 2 and 3 over
  EXPECT_TRUE(has_trip(msg::TRIP_OVER_CURRENT, "channel 1"));
  EXPECT_EQ(sm_->latched_trips().size(), 1u);
}

TEST_F(TripTest, GapOutOfBandOnSeveralChannelsNamesTheFirst) {
  bring_to_levitating();
  run_four_channels(600, {0.9, 0.9, 0.9, 0.9}, {0.0, 0.0, 3e-3, -4e-3});  // band 2 mm
  EXPECT_TRUE(has_trip(msg::TRIP_GAP_OUT_OF_BAND, "channel 2"));
  EXPECT_EQ(sm_->latched_trips().size(), 1u);
}

// SupervisorState.latched_trips holds at most MAX_LATCHED_TRIPS; later trips are still
// announced as events. Subjects are cut to the wire's id length.
TEST_F(TripTest, LatchedTripsAreCappedAtTheWireBoundAndSubjectsCut) {
  bring_to_idle();
  const auto n = msg::MAX_LATCHED_TRIPS + 3;
  for (std::uint32_t i = 0; i < n; ++i) {
    msg::SupervisorRequest r;
    r.request_id(1000 + i);
    r.action(msg::REQUEST_ESTOP);
    r.requester("operator-console-number-" + std::to_string(100 + i) + "-of-the-lab");
    sm_->on_request(r, wall_ns_);
  }
  auto out = sm_->take_outputs();
  EXPECT_EQ(sm_->latched_trips().size(), msg::MAX_LATCHED_TRIPS);
  std::size_t trip_events = 0;
  for (const auto& e : out.events) trip_events += e.kind() == msg::EVENT_TRIP ? 1 : 0;
  EXPECT_EQ(trip_events, n);
  const auto subject = sm_->latched_trips().front().subject().to_string();
  EXPECT_EQ(subject.size(), msg::MAX_ID_LENGTH);
  EXPECT_EQ(subject, std::string("operator-console-number-100-of-the-lab").substr(0, 31));
  EXPECT_EQ(sm_->state_message(1, "").latched_trips().size(), msg::MAX_LATCHED_TRIPS);
}

// A trip is announced once per (cause, subject) until reset, also when its subject is longer
// than the wire carries and when the latched list is already full.
TEST_F(TripTest, ATripIsAnnouncedOnceEvenWithALongSubjectOrAFullList) {
  bring_to_idle();
  const auto estop = [this](const std::string& who) {
    msg::SupervisorRequest r;
    r.request_id(++request_id_);
    r.action(msg::REQUEST_ESTOP);
    r.requester(who);
    sm_->on_request(r, wall_ns_);
  };
  const std::string long_name = "operator-console-in-the-north-lab-2";  // > MAX_ID_LENGTH
  estop(long_name);
  estop(long_name);
  EXPECT_EQ(sm_->latched_trips().size(), 1u);
  for (std::uint32_t i = 1; i < msg::MAX_LATCHED_TRIPS; ++i) estop("console " + std::to_string(i));
  estop("one too many");
  estop("one too many");
  std::size_t trip_events = 0;
  for (const auto& e : sm_->take_outputs().events) trip_events += e.kind() == msg::EVENT_TRIP;
  EXPECT_EQ(trip_events, msg::MAX_LATCHED_TRIPS + 1);
  EXPECT_EQ(sm_->latched_trips().size(), msg::MAX_LATCHED_TRIPS);
}

}  // namespace
}  // namespace maglev::supervisor::test
