// The recorder writes an MCAP file that the maglev_mcap reader opens: omgidl schemas,
// CDR payloads as on the wire, per-channel sequences, and a summary that counts gaps.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <set>

#include "supervisor/recorder.h"
#include "transport/mcap/mcap_reader.h"

namespace maglev::supervisor {
namespace {

namespace fs = std::filesystem;

msg::PlantTrace trace_of(std::uint64_t first_seq, std::size_t n, std::uint64_t dropped_before = 0) {
  msg::PlantTrace trace;
  trace.first_seq(first_seq);
  trace.dropped_before(dropped_before);
  trace.samples().resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    auto& s = trace.samples()[i];
    s.seq(first_seq + i);
    s.t_ns(static_cast<std::int64_t>((first_seq + i) * 100'000));
    s.channel_count(1);
    s.gap_m()[0] = 8e-3 + 1e-9 * static_cast<double>(i);
  }
  return trace;
}

class RecorderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("maglev_supervisor_recorder_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  RecorderOptions options() const {
    RecorderOptions o;
    o.directory = dir_.string();
    o.rig = "ball";
    o.software_version = "0.1.0-test";
    o.supervisor_config_path = "sup.yaml";
    o.supervisor_config_text = "default_controller: pd\n";
    return o;
  }
  fs::path dir_;
};

TEST_F(RecorderTest, RecordsSchemasCdrAndASummaryThatCountsAGap) {
  std::string path;
  {
    Recorder recorder(options());
    path = recorder.start();
    EXPECT_EQ(fs::path(path).parent_path(), dir_);
    EXPECT_EQ(fs::path(path).extension(), ".mcap");
    EXPECT_EQ(fs::path(path).filename().string().rfind("ball-", 0), 0u);
    EXPECT_EQ(recorder.path(), path);

    msg::PlantInfo info;
    info.rig("ball");
    info.model("ball");
    info.rig_yaml("plant:\n  model: ball\n");
    recorder.record_plant_info(info, 1000, 900);
    recorder.record_plant_trace(trace_of(0, 100), 2000, 1900);
    recorder.record_plant_trace(trace_of(100, 100), 3000, 2900);
    recorder.record_plant_trace(trace_of(250, 100, /*dropped_before=*/50), 4000,
                                3900);  // 50 missing
    msg::SupervisorEvent event;
    event.event_seq(1);
    event.text("IDLE -> ARMED");
    recorder.record<msg::SupervisorEventPubSubType>(RecordedTopic::kSupervisorEvent, event, 5000,
                                                    5000);
    const auto summary = recorder.stop();
    EXPECT_EQ(summary.path, path);
    EXPECT_EQ(summary.plant.gaps(), 1u);
    EXPECT_FALSE(recorder.recording());
  }

  mcap::Reader reader(path);
  EXPECT_FALSE(reader.recovered());
  // The recorded topics' types, and those of the per-tick channels.
  ASSERT_EQ(reader.schemas().size(), kRecordedTopicCount + 3);
  std::set<std::string> schema_names;
  for (const auto& [id, schema] : reader.schemas()) {
    EXPECT_EQ(schema.encoding, "omgidl");
    EXPECT_EQ(std::string(schema.data.begin(), schema.data.end()), std::string(msg::kIdlText));
    schema_names.insert(schema.name);
  }
  EXPECT_TRUE(schema_names.contains("maglev::msg::PlantTrace"));
  EXPECT_TRUE(schema_names.contains("maglev::msg::SupervisorEvent"));
  std::set<std::string> topics;
  for (const auto& [id, channel] : reader.channels()) {
    EXPECT_EQ(channel.message_encoding, "cdr");
    topics.insert(channel.topic);
  }
  EXPECT_TRUE(topics.contains("plant/trace"));
  EXPECT_TRUE(topics.contains("supervisor/request"));
  EXPECT_TRUE(topics.contains("plant/sample"));  // every tick of plant/trace, one by one

  std::vector<std::uint64_t> first_seqs;
  std::vector<std::uint32_t> trace_sequences;
  std::string event_text;
  reader.for_each_message([&](const mcap::Channel& channel, const mcap::MessageView& m) {
    if (channel.topic == "plant/trace") {
      msg::PlantTrace trace;
      ASSERT_TRUE(transport::deserialize_cdr<msg::PlantTracePubSubType>(m.data.data(),
                                                                        m.data.size(), trace));
      ASSERT_EQ(trace.samples().size(), 100u);
      EXPECT_EQ(trace.samples()[7].seq(), trace.first_seq() + 7);
      EXPECT_DOUBLE_EQ(trace.samples()[7].gap_m()[0], 8e-3 + 7e-9);
      first_seqs.push_back(trace.first_seq());
      trace_sequences.push_back(m.sequence);
      EXPECT_EQ(m.log_time, 1000u * (first_seqs.size() + 1));
      EXPECT_EQ(m.publish_time, m.log_time - 100);
    } else if (channel.topic == "supervisor/event") {
      msg::SupervisorEvent e;
      ASSERT_TRUE(transport::deserialize_cdr<msg::SupervisorEventPubSubType>(m.data.data(),
                                                                             m.data.size(), e));
      event_text = e.text().to_string();
    }
  });
  EXPECT_EQ(first_seqs, (std::vector<std::uint64_t>{0, 100, 250}));
  EXPECT_EQ(trace_sequences, (std::vector<std::uint32_t>{1, 2, 3}));
  EXPECT_EQ(event_text, "IDLE -> ARMED");

  std::map<std::string, mcap::KeyValueMap> metadata;
  for (const auto& m : reader.metadata()) {
    EXPECT_FALSE(metadata.contains(m.name)) << m.name << " written twice";
    metadata[m.name] = m.metadata;
  }
  ASSERT_TRUE(metadata.contains("recording_summary"));
  const auto& summary = metadata["recording_summary"];
  EXPECT_EQ(summary.at("first_plant_seq"), "0");
  EXPECT_EQ(summary.at("last_plant_seq"), "349");
  EXPECT_EQ(summary.at("plant_samples"), "300");
  EXPECT_EQ(summary.at("plant_seq_gaps"), "1");
  EXPECT_EQ(summary.at("plant_samples_missing"), "50");
  EXPECT_EQ(summary.at("plant_dropped_before"), "50");
  ASSERT_TRUE(metadata.contains("rig"));
  EXPECT_EQ(metadata["rig"].at("rig_yaml"), "plant:\n  model: ball\n");
  ASSERT_TRUE(metadata.contains("software"));
  EXPECT_EQ(metadata["software"].at("version"), "0.1.0-test");
  ASSERT_TRUE(metadata.contains("supervisor_config"));
  EXPECT_EQ(metadata["supervisor_config"].at("yaml"), "default_controller: pd\n");
  EXPECT_TRUE(reader.verify().empty());
}

msg::ControllerTrace commands_of(std::uint32_t key, std::uint64_t first_seq, std::size_t n) {
  msg::ControllerTrace trace;
  trace.controller_key(key);
  trace.commands().resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    auto& c = trace.commands()[i];
    c.sample_seq(first_seq + i);
    c.controller_key(key);
    c.channel_count(1);
    c.voltage_v()[0] = 0.5 + 1e-3 * static_cast<double>(i);
  }
  return trace;
}

// Generic MCAP tools plot what a channel's messages hold: every tick must be a message of its
// own, dated in plant time (one sample period apart in any mode), numbered by its tick.
TEST_F(RecorderTest, EveryTickIsAMessageOfItsOwnInPlantTime) {
  Recorder recorder(options());
  const auto path = recorder.start();
  msg::ControllerInfo info;
  info.controller_id("servo");
  info.controller_key(transport::controller_key("servo"));
  recorder.record_controller_info(info);
  const std::uint32_t servo = transport::controller_key("servo");
  const std::uint32_t stranger = transport::controller_key("nobody-said");
  // A command batch before the first plant batch: held until the ticks are dated.
  recorder.record_controller_trace(commands_of(servo, 0, 100), 1'500, 1'400);
  msg::PlantTrace first = trace_of(0, 100);
  first.scenario().resize(100);
  for (std::size_t i = 0; i < 100; ++i) first.scenario()[i].true_gap_m()[0] = 7e-3 + 1e-9 * i;
  // Published when tick 99 (t = 9.9 ms) was the newest: tick 0 at 1e9 - 9.9e6 ns.
  constexpr std::int64_t kPublished = 1'000'000'000;
  recorder.record_plant_trace(first, kPublished + 50, kPublished);
  recorder.record_plant_trace(trace_of(100, 100), kPublished + 20'000'000, kPublished + 10'000'000);
  recorder.record_controller_trace(commands_of(servo, 100, 100), 2'000, 1'900);
  recorder.record_controller_trace(commands_of(stranger, 100, 10), 2'000, 1'900);
  recorder.stop();

  constexpr std::int64_t kEpoch = kPublished - 99 * 100'000;
  mcap::Reader reader(path);
  std::map<std::string, std::vector<std::pair<std::uint32_t, std::uint64_t>>> ticks;
  std::vector<double> gaps, true_gaps, volts;
  reader.for_each_message([&](const mcap::Channel& channel, const mcap::MessageView& m) {
    ticks[channel.topic].emplace_back(m.sequence, m.log_time);
    if (channel.topic == "plant/sample") {
      msg::PlantSample s;
      ASSERT_TRUE(
          transport::deserialize_cdr<msg::PlantSamplePubSubType>(m.data.data(), m.data.size(), s));
      EXPECT_EQ(s.seq(), m.sequence);
      gaps.push_back(s.gap_m()[0]);
      EXPECT_EQ(m.publish_time,
                static_cast<std::uint64_t>(s.seq() < 100 ? kPublished : kPublished + 10'000'000));
    } else if (channel.topic == "plant/scenario") {
      msg::ScenarioSample s;
      ASSERT_TRUE(transport::deserialize_cdr<msg::ScenarioSamplePubSubType>(m.data.data(),
                                                                            m.data.size(), s));
      true_gaps.push_back(s.true_gap_m()[0]);
    } else if (channel.topic == "controller/servo/command") {
      msg::VoltageCommand c;
      ASSERT_TRUE(transport::deserialize_cdr<msg::VoltageCommandPubSubType>(m.data.data(),
                                                                            m.data.size(), c));
      EXPECT_EQ(c.sample_seq(), m.sequence);
      volts.push_back(c.voltage_v()[0]);
    }
  });
  const auto expect_ticks = [&](const std::string& topic, std::uint32_t first_tick, std::size_t n) {
    const auto& got = ticks[topic];
    ASSERT_EQ(got.size(), n) << topic;
    std::set<std::uint32_t> seen;
    for (const auto& [seq, log_time] : got) {
      seen.insert(seq);
      EXPECT_EQ(log_time, static_cast<std::uint64_t>(kEpoch + std::int64_t{seq} * 100'000))
          << topic << " tick " << seq;
    }
    EXPECT_EQ(seen.size(), n) << topic << ": a tick twice";
    EXPECT_EQ(*seen.begin(), first_tick) << topic;
    EXPECT_EQ(*seen.rbegin(), first_tick + n - 1) << topic;
  };
  expect_ticks("plant/sample", 0, 200);
  expect_ticks("plant/scenario", 0, 100);
  expect_ticks("controller/servo/command", 0, 200);
  expect_ticks(
      "controller/key-" +
          [&] {
            char hex[16];
            std::snprintf(hex, sizeof hex, "%08x", stranger);
            return std::string(hex);
          }() +
          "/command",
      100, 10);
  ASSERT_EQ(gaps.size(), 200u);
  EXPECT_DOUBLE_EQ(gaps[7], 8e-3 + 7e-9);
  ASSERT_EQ(true_gaps.size(), 100u);
  EXPECT_DOUBLE_EQ(true_gaps[7], 7e-3 + 7e-9);
  ASSERT_EQ(volts.size(), 200u);
  EXPECT_DOUBLE_EQ(volts[7], 0.507);
  EXPECT_TRUE(reader.verify().empty());
}

TEST_F(RecorderTest, WithoutEveryTickOnlyTheBatchesAreWritten) {
  auto o = options();
  o.record_every_tick = false;
  Recorder recorder(o);
  const auto path = recorder.start();
  recorder.record_plant_trace(trace_of(0, 100), 2000, 1900);
  recorder.stop();
  mcap::Reader reader(path);
  std::map<std::string, int> messages;
  reader.for_each_message(
      [&](const mcap::Channel& channel, const mcap::MessageView&) { ++messages[channel.topic]; });
  EXPECT_EQ(messages["plant/trace"], 1);
  EXPECT_EQ(messages.count("plant/sample"), 0u);
  EXPECT_TRUE(reader.verify().empty());
}

TEST_F(RecorderTest, StartStopStartMakesANewFileWithItsOwnSequences) {
  Recorder recorder(options());
  const auto first = recorder.start();
  recorder.record_plant_trace(trace_of(0, 10), 1, 1);
  const auto second = recorder.start();  // closes the first
  EXPECT_NE(first, second);
  recorder.record_plant_trace(trace_of(10, 10), 2, 2);
  recorder.stop();
  recorder.record_plant_trace(trace_of(20, 10), 3, 3);  // not recording: ignored

  for (const auto& path : {first, second}) {
    mcap::Reader reader(path);
    int messages = 0;
    reader.for_each_message([&](const mcap::Channel& channel, const mcap::MessageView& m) {
      if (channel.topic != "plant/trace") return;
      ++messages;
      EXPECT_EQ(m.sequence, 1u);
    });
    EXPECT_EQ(messages, 1) << path;
    bool has_summary = false;
    for (const auto& m : reader.metadata()) {
      if (m.name == "recording_summary") {
        has_summary = true;
        EXPECT_EQ(m.metadata.at("plant_seq_gaps"), "0");
      }
    }
    EXPECT_TRUE(has_summary);
  }
}

TEST_F(RecorderTest, EveryFileStartsWithTheLatchedPlantInfo) {
  // plant/info is published once; a file started later (stop-recording, start-recording) must
  // still say which rig it is, or review and compare cannot tell.
  Recorder recorder(options());
  msg::PlantInfo info;
  info.rig("ball");
  info.model("ball");
  recorder.record_plant_info(info, 1000, 900);  // before any file: kept, not written
  const auto first = recorder.start();
  recorder.record_plant_trace(trace_of(0, 10), 2000, 2000);
  const auto second = recorder.start();
  recorder.record_plant_trace(trace_of(10, 10), 3000, 3000);
  recorder.stop();
  for (const auto& path : {first, second}) {
    mcap::Reader reader(path);
    int infos = 0;
    reader.for_each_message([&](const mcap::Channel& channel, const mcap::MessageView& m) {
      if (channel.topic != "plant/info") return;
      ++infos;
      EXPECT_EQ(m.publish_time, 900u) << "the plant's publish time is kept";
    });
    EXPECT_EQ(infos, 1) << path;
    bool rig = false;
    for (const auto& m : reader.metadata())
      rig |= m.name == "rig" && m.metadata.at("rig") == "ball";
    EXPECT_TRUE(rig) << path;
  }
}

TEST_F(RecorderTest, UnopenableDirectoryThrows) {
  auto o = options();
  o.directory = "/proc/no/such/dir";
  Recorder recorder(o);
  EXPECT_THROW(recorder.start(), std::exception);
  EXPECT_FALSE(recorder.recording());
}

}  // namespace
}  // namespace maglev::supervisor
