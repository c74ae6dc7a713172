// StallWatch: which wake-up gaps count as a stall of this process, and when the endpoints are
// re-announced after one (transport/stall_watch.h).
#include <gtest/gtest.h>

#include "transport/stall_watch.h"

namespace maglev::transport {
namespace {

// Wakes every 100 ms from `from_s` to `to_s`; returns how many re-announcements fell due.
int run(StallWatch& watch, double from_s, double to_s) {
  int due = 0;
  for (double t = from_s; t <= to_s + 1e-9; t += 0.1) {
    EXPECT_EQ(watch.observe(t), 0.0) << "no stall while waking every 100 ms, t = " << t;
    if (watch.reannounce_due(t)) ++due;
  }
  return due;
}

TEST(StallWatch, WakingOnTimeIsNoStallAndAnnouncesNothing) {
  StallWatch watch;
  EXPECT_EQ(run(watch, 0.0, 60.0), 0);
  EXPECT_EQ(watch.stalls(), 0u);
}

TEST(StallWatch, AFiveSecondStopIsSeenOnceAndReannouncesOneAndThreeSecondsLater) {
  StallWatch watch;
  run(watch, 0.0, 10.0);
  EXPECT_NEAR(watch.observe(15.0), 5.0, 1e-9);
  EXPECT_EQ(watch.stalls(), 1u);
  int due_at_1 = 0, due_at_3 = 0, due_elsewhere = 0;
  for (double t = 15.1; t <= 30.0 + 1e-9; t += 0.1) {
    ASSERT_EQ(watch.observe(t), 0.0);
    if (!watch.reannounce_due(t)) continue;
    if (t > 16.0 - 1e-9 && t < 16.1 + 1e-9) {
      ++due_at_1;
    } else if (t > 18.0 - 1e-9 && t < 18.1 + 1e-9) {
      ++due_at_3;
    } else {
      ++due_elsewhere;
    }
  }
  EXPECT_EQ(due_at_1, 1);
  EXPECT_EQ(due_at_3, 1);
  EXPECT_EQ(due_elsewhere, 0);
}

TEST(StallWatch, AGapUpToTheThresholdIsNoStall) {
  StallWatch watch;
  watch.observe(0.0);
  EXPECT_EQ(watch.observe(1.0), 0.0);  // exactly 1 s: a slow wake-up, not a stall
  EXPECT_GT(watch.observe(2.01), 0.0);
}

// A second stall before the schedule ran out restarts it: both re-announcements follow the
// latest resume, when the peers that dropped us re-discover us.
TEST(StallWatch, AStallDuringTheScheduleRestartsIt) {
  StallWatch watch;
  watch.observe(0.0);
  watch.observe(5.0);  // stall 1
  EXPECT_FALSE(watch.reannounce_due(5.5));
  EXPECT_TRUE(watch.reannounce_due(6.0));
  watch.observe(6.0);
  EXPECT_GT(watch.observe(9.0), 0.0);  // stall 2, before the 3 s one of stall 1 (8.0)
  EXPECT_EQ(watch.stalls(), 2u);
  EXPECT_FALSE(watch.reannounce_due(9.5));
  EXPECT_TRUE(watch.reannounce_due(10.0));
  EXPECT_FALSE(watch.reannounce_due(11.9));
  EXPECT_TRUE(watch.reannounce_due(12.0));
  EXPECT_FALSE(watch.reannounce_due(100.0));
}

// A watch thread that was itself late sees both due at once: both fire, one per call.
TEST(StallWatch, OverdueReannouncementsFireOnePerCall) {
  StallWatch watch({.stall_s = 0.5, .reannounce_after_s = {0.2, 0.4}});
  watch.observe(0.0);
  EXPECT_NEAR(watch.observe(0.6), 0.6, 1e-9);
  EXPECT_TRUE(watch.reannounce_due(2.0));
  EXPECT_TRUE(watch.reannounce_due(2.0));
  EXPECT_FALSE(watch.reannounce_due(2.0));
}

}  // namespace
}  // namespace maglev::transport
