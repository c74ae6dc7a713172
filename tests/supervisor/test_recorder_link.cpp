// RecorderLink: what a recorder process's status means for the supervisor's state machine.
#include <gtest/gtest.h>

#include "supervisor/recorder_link.h"

namespace maglev::supervisor {
namespace {

using Kind = RecorderLink::Change::Kind;
constexpr std::int64_t kSecond = 1'000'000'000;

msg::RecorderStatus status(const std::string& origin, const std::string& path,
                           std::uint64_t failures = 0, const std::string& failed_path = {},
                           const std::string& error = {}) {
  msg::RecorderStatus s;
  s.origin(origin);
  s.recording_path(path);
  s.failures(failures);
  s.failed_path(failed_path);
  s.error(error);
  return s;
}

TEST(RecorderLink, ControlsAreNewerEachTimeAndSaySo) {
  RecorderLink link(1.0, 5000);
  const auto join = link.join();
  const auto fresh = link.start_new_file();
  const auto stop = link.stop();
  EXPECT_EQ(join.control_seq(), 5000u);
  EXPECT_TRUE(join.record());
  EXPECT_FALSE(join.new_file());
  EXPECT_GT(fresh.control_seq(), join.control_seq());
  EXPECT_TRUE(fresh.record());
  EXPECT_TRUE(fresh.new_file());
  EXPECT_GT(stop.control_seq(), fresh.control_seq());
  EXPECT_FALSE(stop.record());
}

TEST(RecorderLink, NothingIsReportedBeforeARecorderIsHeard) {
  RecorderLink link(1.0, 1);
  EXPECT_TRUE(link.on_timer(100 * kSecond).empty());
  EXPECT_TRUE(link.path().empty());
}

TEST(RecorderLink, AFileIsStartedOnceAndANewOneAgain) {
  RecorderLink link(1.0, 1);
  auto c = link.on_status(status("h:1", "a.mcap"), 0);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].kind, Kind::kStarted);
  EXPECT_EQ(c[0].path, "a.mcap");
  EXPECT_TRUE(link.on_status(status("h:1", "a.mcap"), kSecond / 5).empty());  // a heartbeat
  c = link.on_status(status("h:1", "b.mcap"), 2 * kSecond / 5);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].kind, Kind::kStarted);
  EXPECT_EQ(link.path(), "b.mcap");
}

TEST(RecorderLink, AClosedFileIsStoppedOnRequestAndFailedOtherwise) {
  RecorderLink asked(1.0, 1);
  asked.on_status(status("h:1", "a.mcap"), 0);
  asked.stop();
  auto c = asked.on_status(status("h:1", ""), 1);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].kind, Kind::kStopped);
  EXPECT_EQ(c[0].path, "a.mcap");

  RecorderLink unasked(1.0, 1);
  unasked.on_status(status("h:1", "a.mcap"), 0);
  c = unasked.on_status(status("h:1", ""), 1);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].kind, Kind::kFailed);
  EXPECT_EQ(c[0].path, "a.mcap");
}

TEST(RecorderLink, EachFailureIsReportedOnceWithItsError) {
  RecorderLink link(1.0, 1);
  link.on_status(status("h:1", "a.mcap"), 0);
  auto c = link.on_status(status("h:1", "", 1, "a.mcap", "No space left on device"), 1);
  ASSERT_EQ(c.size(), 1u);  // the failure, not a second "closed unasked"
  EXPECT_EQ(c[0].kind, Kind::kFailed);
  EXPECT_EQ(c[0].path, "a.mcap");
  EXPECT_EQ(c[0].error, "No space left on device");
  EXPECT_TRUE(link.on_status(status("h:1", "", 1, "a.mcap", "No space left on device"), 2).empty());
  // Recording again after a start-recording request.
  c = link.on_status(status("h:1", "b.mcap", 1, "a.mcap", "No space left on device"), 3);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].kind, Kind::kStarted);
}

TEST(RecorderLink, ARecorderSilentForTheTimeoutIsLostOnceAndAnotherOneIsFollowedThen) {
  RecorderLink link(1.0, 1);
  link.on_status(status("h:1", "a.mcap"), 0);
  EXPECT_TRUE(link.on_timer(kSecond - 1).empty());
  auto c = link.on_timer(kSecond);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].kind, Kind::kFailed);
  EXPECT_EQ(c[0].path, "a.mcap");
  EXPECT_NE(c[0].error.find("recorder h:1 lost"), std::string::npos) << c[0].error;
  EXPECT_TRUE(link.on_timer(5 * kSecond).empty());  // once
  EXPECT_TRUE(link.path().empty());
  c = link.on_status(status("h:2", "b.mcap"), 6 * kSecond);  // a restarted recorder
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].kind, Kind::kStarted);
  EXPECT_EQ(link.origin(), "h:2");
}

TEST(RecorderLink, ASecondRecorderIsIgnoredWhileTheFirstLives) {
  RecorderLink link(1.0, 1);
  link.on_status(status("h:1", "a.mcap"), 0);
  EXPECT_TRUE(link.on_status(status("h:2", "b.mcap"), 1).empty());
  EXPECT_EQ(link.ignored_statuses(), 1u);
  EXPECT_EQ(link.path(), "a.mcap");
  // Its heartbeats do not keep the first one alive.
  link.on_status(status("h:2", "b.mcap"), kSecond);
  EXPECT_EQ(link.on_timer(kSecond).size(), 1u);
}

}  // namespace
}  // namespace maglev::supervisor
