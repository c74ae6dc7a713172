// The supervisor process end to end over real DDS (shared memory): a synthetic plant
// and controller, the ctl client's arm request, the directive the plant receives, and
// the recording left behind.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <memory>
#include <mutex>
#include <thread>

#include "supervisor/recorder_node.h"
#include "supervisor/supervisor_ctl.h"
#include "supervisor/supervisor_node.h"
#include "tests/common/test_domain.h"
#include "transport/dds_reader.h"
#include "transport/dds_writer.h"
#include "transport/loop_clock.h"
#include "transport/mcap/mcap_reader.h"

namespace maglev::supervisor {
namespace {

using namespace std::chrono_literals;
using transport::QosRole;
namespace topics = transport::topics;

transport::ParticipantConfig participant(const std::string& name) {
  transport::ParticipantConfig c;
  c.domain_id = test_support::process_test_domain();  // per test binary, as test_transport
  c.rig = "node_test";
  c.name = name;
  return c;
}

TEST(SupervisorNode, ArmsOverDdsAndRecordsThePlantTrace) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("maglev_sup_node_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  SupervisorConfig config;
  config.rig = "node_test";
  config.default_controller = "pd";
  config.recordings_dir = dir.string();

  transport::Participant plant(participant("fake_plant"));
  transport::Writer<msg::PlantInfoPubSubType> info_writer(plant, topics::kPlantInfo,
                                                          QosRole::kLatched);
  transport::Writer<msg::PlantTracePubSubType> trace_writer(plant, topics::kPlantTrace,
                                                            QosRole::kTrace);
  transport::Writer<msg::ControllerStatusPubSubType> status_writer(plant, topics::kControllerStatus,
                                                                   QosRole::kStatus);
  std::atomic<std::uint32_t> directive_mode{99};
  std::atomic<std::uint32_t> directive_key{0};
  transport::Reader<msg::SupervisorDirectivePubSubType> directives(
      plant, topics::kSupervisorDirective, QosRole::kLatched,
      [&](const msg::SupervisorDirective& d, const auto&) {
        directive_key = d.active_controller_key();
        directive_mode = d.plant_mode();
      });
  msg::PlantInfo info;
  info.rig("node_test");
  info.channel_count(1);
  info.operating_gap_m(8e-3);
  info.gap_max_m(16e-3);
  info.current_max_a(2.0);
  info.rig_yaml("model: ball\n");
  info_writer.write(info);

  SupervisorNode node(config, participant("supervisor"), "test");
  ASSERT_TRUE(trace_writer.wait_for_readers(1, 5s));
  ASSERT_TRUE(status_writer.wait_for_readers(1, 5s));

  std::atomic<bool> stop{false};
  std::thread rig([&] {  // 100 ticks per 10 ms, OFF and landed; "pd" reporting at 10 Hz
    std::uint64_t seq = 0;
    for (int i = 0; !stop; ++i) {
      msg::PlantTrace trace;
      trace.first_seq(seq);
      trace.samples().resize(100);
      for (auto& s : trace.samples()) {
        s.seq(seq);
        s.t_ns(static_cast<std::int64_t>(seq++) * 100'000);
        s.channel_count(1);
        s.plant_mode(msg::PLANT_MODE_OFF);
        s.flags(msg::SAMPLE_FLAG_LANDED);
      }
      trace_writer.write(trace);
      if (i % 10 == 0) {
        msg::ControllerStatus status;
        status.controller_id("pd");
        status.controller_key(transport::controller_key("pd"));
        status.tracking(true);
        status.shadow_ok(true);
        status.channel_count(1);
        status_writer.write(status);
      }
      std::this_thread::sleep_for(10ms);
    }
  });
  std::this_thread::sleep_for(300ms);

  CtlCommand arm;
  arm.command = "arm";
  arm.participant = participant("ctl");
  EXPECT_EQ(run_ctl(arm), 0);
  const auto deadline = std::chrono::steady_clock::now() + 3s;
  while (directive_mode != msg::PLANT_MODE_ARMED && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(5ms);
  }
  EXPECT_EQ(directive_mode.load(), msg::PLANT_MODE_ARMED);
  EXPECT_EQ(directive_key.load(), transport::controller_key("pd"));

  CtlCommand wait_armed;
  wait_armed.command = "wait";
  wait_armed.argument = "ARMED";
  wait_armed.timeout_s = 2.0;
  wait_armed.participant = participant("ctl");
  EXPECT_EQ(run_ctl(wait_armed), 0);

  stop = true;
  rig.join();
  const auto path = node.shutdown(1.0);
  EXPECT_EQ(directive_mode.load(), msg::PLANT_MODE_OFF);  // an armed plant is de-energised at exit
  ASSERT_FALSE(path.empty());
  mcap::Reader reader(path);
  std::map<std::string, int> counts;
  reader.for_each_message(
      [&](const mcap::Channel& c, const mcap::MessageView&) { ++counts[c.topic]; });
  EXPECT_GT(counts["plant/trace"], 10);
  EXPECT_GE(counts["controller/status"], 1);
  EXPECT_GE(counts["supervisor/request"], 1);
  EXPECT_GE(counts["supervisor/event"], 2);
  EXPECT_GE(counts["plant/info"], 1);
  bool gapless = false;
  for (const auto& m : reader.metadata()) {
    if (m.name == "recording_summary") gapless = m.metadata.at("plant_seq_gaps") == "0";
  }
  EXPECT_TRUE(gapless);
  std::filesystem::remove_all(dir);
}

/// Polls `done` every 5 ms for up to `timeout`.
template <class Predicate>
bool eventually(Predicate done, std::chrono::milliseconds timeout = 5s) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(5ms);
  }
  return true;
}

// `recorder: process`: the supervisor joins the file a running recorder process already writes,
// start/stop-recording requests reach that process through recorder/control, the supervisor's
// state names the file the recorder reports, and the supervisor's exit leaves it recording.
TEST(SupervisorNode, WithARecorderProcessRequestsReachItAndTheStateNamesItsFile) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("maglev_rec_node_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  SupervisorConfig config;
  config.rig = "node_test";
  config.default_controller = "pd";
  config.recordings_dir = dir.string();
  config.recorder = RecorderPlacement::kProcess;

  transport::Participant observer(participant("observer"));
  std::mutex mutex;
  std::string state_path, recorder_path;
  transport::Reader<msg::SupervisorStatePubSubType> states(
      observer, topics::kSupervisorState, QosRole::kLatched,
      [&](const msg::SupervisorState& m, const auto&) {
        std::lock_guard lock(mutex);
        state_path = m.recording_path().to_string();
      });
  transport::Reader<msg::RecorderStatusPubSubType> recorder_statuses(
      observer, topics::kRecorderStatus, QosRole::kLatched,
      [&](const msg::RecorderStatus& m, const auto&) {
        std::lock_guard lock(mutex);
        recorder_path = m.recording_path().to_string();
      });
  const auto paths = [&] {
    std::lock_guard lock(mutex);
    return std::make_pair(state_path, recorder_path);
  };

  RecorderNodeOptions options;
  options.recording.directory = dir.string();
  options.recording.rig = "node_test";
  options.origin = "test:1";
  RecorderNode recorder(options, participant("maglev-recorder"));
  ASSERT_TRUE(eventually([&] { return !paths().second.empty(); })) << "no recorder/status";
  const std::string first = paths().second;

  auto supervisor = std::make_unique<SupervisorNode>(config, participant("supervisor"), "test");
  ASSERT_TRUE(eventually([&] { return paths().first == first; }))
      << "the supervisor names '" << paths().first << "', the recorder writes " << first;

  CtlCommand request;
  request.participant = participant("ctl");
  request.command = "stop-recording";
  EXPECT_EQ(run_ctl(request), 0);
  ASSERT_TRUE(eventually([&] { return paths().first.empty() && paths().second.empty(); }))
      << "still recording: " << paths().first;
  EXPECT_FALSE(mcap::Reader(first).recovered()) << "stopped without its footer";

  request.command = "start-recording";
  EXPECT_EQ(run_ctl(request), 0);
  ASSERT_TRUE(
      eventually([&] { return !paths().first.empty() && paths().first == paths().second; }));
  const std::string second = paths().second;
  EXPECT_NE(second, first);

  supervisor->shutdown(0.0);
  supervisor.reset();
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(paths().second, second) << "the supervisor's exit stopped the recorder";
  const auto summary = recorder.shutdown();
  EXPECT_EQ(summary.path, second);
  mcap::Reader closed(second);
  EXPECT_FALSE(closed.recovered());
  std::map<std::string, int> counts;
  closed.for_each_message(
      [&](const mcap::Channel& c, const mcap::MessageView&) { ++counts[c.topic]; });
  EXPECT_GE(counts["supervisor/state"], 1);  // the supervisor's, read over DDS
  EXPECT_GE(counts["supervisor/event"], 1);  // "recording to <file>", after it opened
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace maglev::supervisor
