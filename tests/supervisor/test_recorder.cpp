// The recorder writes an MCAP file that the maglev_mcap reader opens: omgidl schemas,
// CDR payloads as on the wire, per-channel sequences, and a summary that counts gaps.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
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
  ASSERT_EQ(reader.schemas().size(), kRecordedTopicCount);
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
  EXPECT_FALSE(topics.contains("plant/sample"));  // recorded through plant/trace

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
    reader.for_each_message([&](const mcap::Channel&, const mcap::MessageView& m) {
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

TEST_F(RecorderTest, UnopenableDirectoryThrows) {
  auto o = options();
  o.directory = "/proc/no/such/dir";
  Recorder recorder(o);
  EXPECT_THROW(recorder.start(), std::exception);
  EXPECT_FALSE(recorder.recording());
}

}  // namespace
}  // namespace maglev::supervisor
