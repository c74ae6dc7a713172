// A recording that fails (full disk, write error) is never silent: an event naming the
// recorder, the error latched in SupervisorState until reset, and with recording_required
// a "recording failed" trip that lands the rig; the recorder itself reports the failure of
// a write on its own thread.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <mutex>

#include "state_machine_fixture.h"
#include "supervisor/recorder.h"

namespace maglev::supervisor::test {
namespace {

namespace fs = std::filesystem;

PlantOutput levitating() {
  return PlantOutput{msg::PLANT_MODE_LEVITATE, msg::SAMPLE_FLAG_ENERGISED, kOperatingGapM,
                     kOperatingGapM, 0.9};
}

class RecordingFailureTest : public StateMachineTest {
 protected:
  void require_recording() {
    auto config = test_config();
    config.recording_required = true;
    reset_machine(config);
  }
  void fail_recording() {
    sm_->on_recording_failed("recordings/ball-x.mcap", "No space left on device", wall_ns_);
    run_ticks(1, levitating());  // collects the outputs
  }
};

TEST_F(RecordingFailureTest, WithoutRecordingRequiredTheRigFliesOnAndTheErrorIsLatched) {
  sm_->on_recording_started("recordings/ball-x.mcap", wall_ns_);
  bring_to_levitating();
  fail_recording();
  const auto* event = last_event(msg::EVENT_RECORDING_FAILED);
  ASSERT_NE(event, nullptr);
  EXPECT_EQ(event->subject().to_string(), "recorder");
  EXPECT_NE(event->text().to_string().find("No space left on device"), std::string::npos);
  EXPECT_NE(event->text().to_string().find("unrecorded"), std::string::npos);
  EXPECT_EQ(sm_->state(), msg::SUPERVISOR_STATE_LEVITATING);
  EXPECT_TRUE(sm_->latched_trips().empty());
  EXPECT_FALSE(sm_->recording());
  EXPECT_EQ(sm_->state_message(1, "").recording_error().to_string(), "No space left on device");

  run_ticks(2000, levitating());  // still latched while flying
  EXPECT_EQ(sm_->state_message(2, "").recording_error().to_string(), "No space left on device");
  EXPECT_EQ(request(msg::REQUEST_LAND).kind(), msg::EVENT_OPERATOR_ACTION);
  run_ticks(10, PlantOutput{});
  ASSERT_EQ(sm_->state(), msg::SUPERVISOR_STATE_IDLE);
  EXPECT_EQ(request(msg::REQUEST_RESET).kind(), msg::EVENT_OPERATOR_ACTION);
  EXPECT_EQ(sm_->state_message(3, "").recording_error().size(), 0u);
}

TEST_F(RecordingFailureTest, WithRecordingRequiredAFailureTripsNamingTheRecorderAndLands) {
  require_recording();
  sm_->on_recording_started("recordings/ball-x.mcap", wall_ns_);
  bring_to_levitating();
  fail_recording();
  EXPECT_TRUE(has_trip(msg::TRIP_RECORDING_FAILED, "recorder"));
  const auto* trip = last_event(msg::EVENT_TRIP);
  ASSERT_NE(trip, nullptr);
  EXPECT_EQ(trip->trip_cause(), msg::TRIP_RECORDING_FAILED);
  EXPECT_EQ(sm_->state(), msg::SUPERVISOR_STATE_LANDING);
  EXPECT_EQ(sm_->directive().plant_mode(), msg::PLANT_MODE_LAND);
  EXPECT_EQ(sm_->state_message(1, "").recording_error().to_string(), "No space left on device");
}

TEST_F(RecordingFailureTest, WithRecordingRequiredArmIsRefusedWhileNothingIsRecorded) {
  require_recording();
  bring_to_idle();
  auto reply = request(msg::REQUEST_ARM);
  EXPECT_EQ(reply.kind(), msg::EVENT_REQUEST_REJECTED);
  EXPECT_NE(reply.text().to_string().find("recording_required"), std::string::npos)
      << reply.text().to_string();
  EXPECT_EQ(sm_->state(), msg::SUPERVISOR_STATE_IDLE);

  // A failed start latches a "recording failed" trip (IDLE: nothing to land), so ARM says so
  // until a reset; a reset with a recording running again clears the way.
  sm_->on_recording_failed("", "cannot open 'recordings/x.mcap': No space left on device",
                           wall_ns_);
  EXPECT_TRUE(has_trip(msg::TRIP_RECORDING_FAILED, "recorder"));
  reply = request(msg::REQUEST_ARM);
  EXPECT_EQ(reply.kind(), msg::EVENT_REQUEST_REJECTED);
  EXPECT_NE(reply.text().to_string().find("recording failed"), std::string::npos)
      << reply.text().to_string();
  EXPECT_EQ(request(msg::REQUEST_RESET).kind(), msg::EVENT_OPERATOR_ACTION);
  sm_->on_recording_started("recordings/ball-y.mcap", wall_ns_);
  EXPECT_EQ(request(msg::REQUEST_ARM).kind(), msg::EVENT_OPERATOR_ACTION);
}

TEST_F(RecordingFailureTest, WithRecordingRequiredStoppingTheRecordingInFlightIsRefused) {
  require_recording();
  sm_->on_recording_started("recordings/ball-x.mcap", wall_ns_);
  bring_to_levitating();
  const auto reply = request(msg::REQUEST_STOP_RECORDING);
  EXPECT_EQ(reply.kind(), msg::EVENT_REQUEST_REJECTED);
  EXPECT_NE(reply.text().to_string().find("land"), std::string::npos) << reply.text().to_string();
  EXPECT_EQ(sm_->take_outputs().recording, Outputs::Recording::kNone);
}

// The recorder on a file that cannot grow (RLIMIT_FSIZE stands in for a full disk, without
// root): the write fails on the recording thread, on_failure names the file and the error,
// nothing more is queued, and what reached the file stays on disk.
TEST(RecorderFailure, AWriteThatFailsIsReportedOnceAndStopsTheRecording) {
  const fs::path dir =
      fs::temp_directory_path() / ("maglev_recorder_failure_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  std::mutex mutex;
  std::vector<std::pair<std::string, std::string>> failures;
  RecorderOptions o;
  o.directory = dir.string();
  o.on_failure = [&](const std::string& path, const std::string& error) {
    std::lock_guard lock(mutex);
    failures.emplace_back(path, error);
  };
  std::signal(SIGXFSZ, SIG_IGN);  // a write past the limit fails with EFBIG instead of killing
  rlimit old{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
  std::string path;
  {
    Recorder recorder(o);
    path = recorder.start();
    rlimit small = old;
    small.rlim_cur = static_cast<rlim_t>(fs::file_size(path) + 64 * 1024);
    ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
    msg::PlantTrace trace;
    trace.samples().resize(100);
    for (std::uint64_t batch = 0; batch < 2000 && recorder.recording(); ++batch) {
      for (std::size_t i = 0; i < trace.samples().size(); ++i) {
        trace.samples()[i].seq(batch * 100 + i);
        trace.samples()[i].gap_m()[0] = 1e-3 * static_cast<double>((batch * 7919 + i) % 1000);
      }
      recorder.record_plant_trace(trace, static_cast<std::int64_t>(batch), 0);
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    for (int i = 0; i < 200 && recorder.recording(); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ::setrlimit(RLIMIT_FSIZE, &old);
    EXPECT_FALSE(recorder.recording());
    EXPECT_TRUE(recorder.path().empty());
    EXPECT_TRUE(recorder.stop().path.empty());  // nothing open any more
  }
  std::signal(SIGXFSZ, SIG_DFL);
  {
    std::lock_guard lock(mutex);
    ASSERT_EQ(failures.size(), 1u);
    EXPECT_EQ(failures[0].first, path);
    EXPECT_NE(failures[0].second.find("File too large"), std::string::npos) << failures[0].second;
  }
  EXPECT_GT(fs::file_size(path), 0u);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace maglev::supervisor::test
