// Real Fast DDS participants with the shipped profiles (UDP loopback; plant/sample by data
// sharing): loop types arrive intact, latched topics reach late joiners, rigs (partitions) do not
// see each other, and no exchange but plant/sample shares memory between processes.
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <memory>
#include <thread>

#include "tests/common/test_domain.h"
#include "transport/cdr.h"
#include "transport/dds_reader.h"
#include "transport/dds_writer.h"
#include "transport/topics.h"
#include "transport/wire_types.h"

namespace maglev::transport {
namespace {

using namespace std::chrono_literals;

int test_domain() {
  // Each test binary gets its own domain so parallel ctest runs never cross-talk.
  return test_support::process_test_domain();
}

ParticipantConfig config(const std::string& rig, const std::string& name) {
  ParticipantConfig c;
  c.domain_id = test_domain();
  c.rig = rig;
  c.name = name;
  return c;
}

// Issue "fault isolation": a process SIGKILLed or SIGSTOPped while it holds a lock in Fast DDS
// shared memory takes its peers' threads with it. The shipped participant uses UDPv4 only, and
// data sharing is on for plant/sample alone (its one writer, the plant, meets a reader's lock only
// inside write()); controller/command reaches the plant's default reader without it.
TEST(Transport, TheShippedProfilesShareNoMemoryButPlantSample) {
  namespace dds = eprosima::fastdds::dds;
  Participant p(config("ball", "profiles"));
  const dds::DomainParticipantQos qos = p.dds()->get_qos();
  EXPECT_FALSE(qos.transport().use_builtin_transports);
  ASSERT_FALSE(qos.transport().user_transports.empty());
  for (const auto& t : qos.transport().user_transports) {
    EXPECT_NE(std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(t),
              nullptr)
        << "a transport that is not UDPv4 in deploy/profiles/local.xml";
  }
  for (QosRole role : {QosRole::kLoop, QosRole::kCommand, QosRole::kTrace, QosRole::kStatus,
                       QosRole::kLatched, QosRole::kEvent, QosRole::kRequest}) {
    const std::string name(role_name(role));
    dds::DataReaderQos reader_qos;
    ASSERT_EQ(p.subscriber()->get_datareader_qos_from_profile(name + "_reader", reader_qos),
              ReturnCode_t::RETCODE_OK)
        << name;
    const bool sharing = reader_qos.data_sharing().kind() != dds::DataSharingKind::OFF;
    EXPECT_EQ(sharing, role == QosRole::kLoop) << name << "_reader";
    // Trace payloads are freed once taken: a pool would keep a backlog's high-water mark.
    if (role == QosRole::kTrace) {
      EXPECT_EQ(reader_qos.endpoint().history_memory_policy,
                eprosima::fastrtps::rtps::DYNAMIC_RESERVE_MEMORY_MODE);
    }
    dds::DataWriterQos writer_qos;
    ASSERT_EQ(p.publisher()->get_datawriter_qos_from_profile(name + "_writer", writer_qos),
              ReturnCode_t::RETCODE_OK)
        << name;
    // A command writer offers data sharing for plant_server --peer-isolation off; the
    // default command reader declines it.
    EXPECT_EQ(writer_qos.data_sharing().kind() != dds::DataSharingKind::OFF,
              role == QosRole::kLoop || role == QosRole::kCommand)
        << name << "_writer";
  }
}

TEST(Transport, ACommandReachesTheDefaultCommandReader) {
  Participant a(config("ball", "controller"));
  Participant b(config("ball", "plant"));
  std::atomic<int> received{0};
  std::atomic<double> voltage{0.0};
  Reader<wire::VoltageCommandPubSubType> reader(b, topics::kControllerCommand, QosRole::kCommand,
                                                [&](const wire::VoltageCommand& c, const auto&) {
                                                  voltage = c.voltage_v()[0];
                                                  ++received;
                                                });
  Writer<wire::VoltageCommandPubSubType> writer(a, topics::kControllerCommand, QosRole::kCommand);
  ASSERT_TRUE(writer.wait_for_readers(1, 5s));
  ASSERT_TRUE(reader.wait_for_writers(1, 5s));
  wire::VoltageCommand command;
  command.voltage_v()[0] = 4.25;
  const auto deadline = std::chrono::steady_clock::now() + 3s;
  while (received.load() == 0 && std::chrono::steady_clock::now() < deadline) {
    ASSERT_TRUE(writer.write(command));
    std::this_thread::sleep_for(1ms);
  }
  EXPECT_GT(received.load(), 0);
  EXPECT_EQ(voltage.load(), 4.25);
}

TEST(Transport, PlantSampleArrivesIntactByDataSharing) {
  Participant a(config("ball", "writer"));
  Participant b(config("ball", "reader"));
  std::atomic<int> received{0};
  std::atomic<std::uint64_t> last_seq{0};
  double gap_seen = 0.0;
  Reader<wire::PlantSamplePubSubType> reader(b, topics::kPlantSample, QosRole::kLoop,
                                             [&](const wire::PlantSample& s, const auto&) {
                                               gap_seen = s.gap_m()[3];
                                               last_seq = s.seq();
                                               ++received;
                                             });
  Writer<wire::PlantSamplePubSubType> writer(a, topics::kPlantSample, QosRole::kLoop);
  ASSERT_TRUE(writer.wait_for_readers(1, 5s));
  ASSERT_TRUE(reader.wait_for_writers(1, 5s));  // both ends must have matched
  wire::PlantSample sample;
  sample.channel_count(4);
  for (std::uint64_t k = 1; k <= 200; ++k) {
    sample.seq(k);
    sample.gap_m()[3] = 1e-3 * static_cast<double>(k);
    ASSERT_TRUE(writer.write(sample));
    std::this_thread::sleep_for(200us);
  }
  const auto deadline = std::chrono::steady_clock::now() + 3s;
  while (last_seq.load() != 200 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(1ms);
  }
  EXPECT_EQ(last_seq.load(), 200u);
  EXPECT_GT(received.load(), 100);  // best effort, paced: nearly all arrive
  EXPECT_DOUBLE_EQ(gap_seen, 0.2);
}

TEST(Transport, LatchedDirectiveReachesLateJoiner) {
  Participant a(config("ball", "supervisor"));
  Writer<wire::SupervisorDirectivePubSubType> writer(a, topics::kSupervisorDirective,
                                                     QosRole::kLatched);
  wire::SupervisorDirective directive;
  directive.directive_seq(7);
  directive.active_controller_id("servo");
  ASSERT_TRUE(writer.write(directive));

  Participant b(config("ball", "plant"));
  std::atomic<std::uint64_t> seen{0};
  Reader<wire::SupervisorDirectivePubSubType> reader(
      b, topics::kSupervisorDirective, QosRole::kLatched,
      [&](const wire::SupervisorDirective& d, const auto&) { seen = d.directive_seq(); });
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (seen.load() == 0 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(5ms);
  }
  EXPECT_EQ(seen.load(), 7u);
}

// Two participants of one process meet as if in two: a reader's listener never runs on the
// writing thread. With Fast DDS's intraprocess delivery it did, and a listener that wrote back
// (the supervisor answering recorder/status) could self-deadlock on the flow controller's mutex
// of the thread that delivered to it (the hang of SupervisorNode.WithARecorderProcess…).
TEST(Transport, ListenersInTheWritingProcessRunOffTheWritingThreadAndMayWrite) {
  Participant a(config("ball", "supervisor"));
  Participant b(config("ball", "recorder"));
  Writer<wire::SupervisorDirectivePubSubType> request(a, topics::kSupervisorDirective,
                                                      QosRole::kLatched);
  Writer<wire::SupervisorStatePubSubType> answer(b, topics::kSupervisorState, QosRole::kLatched);
  std::atomic<std::uint64_t> answered{0};
  Reader<wire::SupervisorStatePubSubType> answers(
      a, topics::kSupervisorState, QosRole::kLatched,
      [&](const wire::SupervisorState& m, const auto&) { answered = m.heartbeat(); });
  std::atomic<bool> on_writing_thread{false};
  std::thread::id writing_thread;
  std::atomic<int> heard{0};
  Reader<wire::SupervisorDirectivePubSubType> requests(
      b, topics::kSupervisorDirective, QosRole::kLatched,
      [&](const wire::SupervisorDirective& d, const auto&) {
        if (std::this_thread::get_id() == writing_thread) on_writing_thread = true;
        wire::SupervisorState state;
        state.heartbeat(d.directive_seq());
        answer.write(state);  // from inside the listener
        ++heard;
      });
  ASSERT_TRUE(request.wait_for_readers(1, 5s) && answer.wait_for_readers(1, 5s));
  writing_thread = std::this_thread::get_id();
  for (std::uint64_t seq = 1; seq <= 50; ++seq) {
    wire::SupervisorDirective d;
    d.directive_seq(seq);
    ASSERT_TRUE(request.write(d));
  }
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (answered.load() != 50u && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(5ms);
  }
  EXPECT_EQ(answered.load(), 50u) << "after " << heard.load() << " requests heard";
  EXPECT_FALSE(on_writing_thread.load());
}

// A client that must reach one process (ctl and the supervisor) can tell its reader from another
// process's reader of the same topic (a recorder's), and which process a matched writer is.
TEST(Transport, MatchedEndpointsNameTheirParticipant) {
  Participant client(config("ball", "ctl"));
  Participant recorder(config("ball", "recorder"));
  Reader<wire::SupervisorRequestPubSubType> recorder_reader(recorder, topics::kSupervisorRequest,
                                                            QosRole::kRequest);
  Writer<wire::SupervisorRequestPubSubType> requests(client, topics::kSupervisorRequest,
                                                     QosRole::kRequest);
  ASSERT_TRUE(requests.wait_for_readers(1, 5000ms));
  Participant supervisor(config("ball", "supervisor"));
  const auto supervisor_prefix = supervisor.dds()->guid().guidPrefix;
  EXPECT_FALSE(requests.wait_for_reader_of(supervisor_prefix, 300ms))
      << "matched a reader the supervisor does not have yet";
  EXPECT_TRUE(requests.wait_for_reader_of(recorder.dds()->guid().guidPrefix, 0ms));

  Writer<wire::SupervisorEventPubSubType> events(supervisor, topics::kSupervisorEvent,
                                                 QosRole::kEvent);
  Reader<wire::SupervisorEventPubSubType> event_reader(client, topics::kSupervisorEvent,
                                                       QosRole::kEvent);
  ASSERT_TRUE(event_reader.wait_for_writers(1, 5000ms));
  const auto writers = event_reader.matched_writer_participants();
  ASSERT_EQ(writers.size(), 1u);
  EXPECT_EQ(writers[0], supervisor_prefix);
  Reader<wire::SupervisorRequestPubSubType> supervisor_reader(
      supervisor, topics::kSupervisorRequest, QosRole::kRequest);
  EXPECT_TRUE(requests.wait_for_reader_of(supervisor_prefix, 5000ms));
}

// What a failing multi-process test prints about its own participant: which peers and which of
// their endpoints it saw come and go.
TEST(Transport, TheDiscoveryHistoryNamesPeersAndTheirEndpointsAsTheyComeAndGo) {
  Participant observer(config("ball", "observer"));
  auto supervisor = std::make_unique<Participant>(config("ball", "supervisor"));
  auto events = std::make_unique<Writer<wire::SupervisorEventPubSubType>>(
      *supervisor, topics::kSupervisorEvent, QosRole::kEvent);
  auto has = [&](const std::string& a, const std::string& b) {
    for (const auto& line : observer.discovery_history()) {
      if (line.find(a) != std::string::npos && line.find(b) != std::string::npos) return true;
    }
    return false;
  };
  auto wait_for = [&](const std::string& a, const std::string& b) {
    const auto deadline = std::chrono::steady_clock::now() + 5s;
    while (!has(a, b) && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(5ms);
    }
    return has(a, b);
  };
  EXPECT_TRUE(wait_for("participant DISCOVERED 'supervisor'", ""));
  EXPECT_TRUE(wait_for("writer DISCOVERED", std::string(topics::kSupervisorEvent)));
  events.reset();
  EXPECT_TRUE(wait_for("writer REMOVED", std::string(topics::kSupervisorEvent)));
  supervisor.reset();
  EXPECT_TRUE(wait_for("participant REMOVED 'supervisor'", ""));
}

// What the stall watch does after this process was stopped (stall_watch.h): every endpoint is
// announced again, peers see it as a changed endpoint, and nothing stops flowing meanwhile.
TEST(Transport, AReannouncementReachesPeersAsChangedEndpointsAndDataFlowsOn) {
  Participant observer(config("ball", "observer"));
  std::atomic<int> received{0};
  Reader<wire::SupervisorEventPubSubType> events_in(
      observer, topics::kSupervisorEvent, QosRole::kEvent,
      [&](const wire::SupervisorEvent&, const auto&) { ++received; });
  Participant supervisor(config("ball", "supervisor"));
  Writer<wire::SupervisorEventPubSubType> events(supervisor, topics::kSupervisorEvent,
                                                 QosRole::kEvent);
  Reader<wire::SupervisorRequestPubSubType> requests(supervisor, topics::kSupervisorRequest,
                                                     QosRole::kRequest);
  auto count = [&](const std::string& a, const std::string& b) {
    int n = 0;
    for (const auto& line : observer.discovery_history()) {
      if (line.find(a) != std::string::npos && line.find(b) != std::string::npos) ++n;
    }
    return n;
  };
  auto wait_for = [&](const std::string& a, const std::string& b) {
    const auto deadline = std::chrono::steady_clock::now() + 5s;
    while (count(a, b) == 0 && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(5ms);
    }
    return count(a, b) > 0;
  };
  ASSERT_TRUE(wait_for("writer DISCOVERED", std::string(topics::kSupervisorEvent)));
  ASSERT_TRUE(wait_for("reader DISCOVERED", std::string(topics::kSupervisorRequest)));
  ASSERT_TRUE(events.wait_for_readers(1, 5s));
  EXPECT_EQ(count("writer CHANGED", std::string(topics::kSupervisorEvent)), 0);

  const Reannounced r = supervisor.reannounce_endpoints();
  EXPECT_EQ(r.writers, 1);
  EXPECT_EQ(r.readers, 1);
  EXPECT_EQ(r.failed, 0);
  EXPECT_TRUE(wait_for("writer CHANGED", std::string(topics::kSupervisorEvent)));
  EXPECT_TRUE(wait_for("reader CHANGED", std::string(topics::kSupervisorRequest)));
  EXPECT_EQ(events.matched_readers(), 1) << "a re-announcement must not unmatch anyone";

  wire::SupervisorEvent event;
  event.text("after the re-announcement");
  ASSERT_TRUE(events.write(event));
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (received.load() == 0 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(5ms);
  }
  EXPECT_EQ(received.load(), 1);
  EXPECT_EQ(supervisor.stalls_seen(), 0u) << "nothing stopped this test";
}

TEST(Transport, RigsAreIsolatedByPartition) {
  Participant a(config("rig_a", "writer"));
  Participant b(config("rig_b", "reader"));
  std::atomic<int> received{0};
  Reader<wire::PlantSamplePubSubType> reader(
      b, topics::kPlantSample, QosRole::kLoop,
      [&](const wire::PlantSample&, const auto&) { ++received; });
  Writer<wire::PlantSamplePubSubType> writer(a, topics::kPlantSample, QosRole::kLoop);
  EXPECT_FALSE(writer.wait_for_readers(1, 1500ms));
  wire::PlantSample sample;
  for (int k = 0; k < 20; ++k) writer.write(sample);
  std::this_thread::sleep_for(100ms);
  EXPECT_EQ(received.load(), 0);
}

TEST(Transport, CdrRoundTripMatchesTheWireEncoding) {
  wire::PlantTrace trace;
  trace.first_seq(41);
  trace.samples().resize(3);
  trace.samples()[2].seq(43);
  trace.samples()[2].coil_current_a()[0] = 0.9326;
  std::vector<std::uint8_t> bytes;
  serialize_cdr<wire::PlantTracePubSubType>(trace, bytes);
  ASSERT_GE(bytes.size(), 4u);
  EXPECT_EQ(bytes[0], 0x00);  // CDR little-endian encapsulation: 00 01 00 00
  EXPECT_EQ(bytes[1], 0x01);
  wire::PlantTrace back;
  ASSERT_TRUE(deserialize_cdr<wire::PlantTracePubSubType>(bytes.data(), bytes.size(), back));
  ASSERT_EQ(back.samples().size(), 3u);
  EXPECT_EQ(back.samples()[2].seq(), 43u);
  EXPECT_DOUBLE_EQ(back.samples()[2].coil_current_a()[0], 0.9326);
}

TEST(Transport, ControllerKeysAreStableAndNonZero) {
  static_assert(controller_key("pd") == controller_key("pd"));
  EXPECT_NE(controller_key("pd"), controller_key("servo"));
  EXPECT_NE(controller_key(""), 0u);
}

}  // namespace
}  // namespace maglev::transport
