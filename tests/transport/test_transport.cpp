// Real Fast DDS participants over shared memory: loop types arrive intact, latched
// topics reach late joiners, and rigs (partitions) do not see each other.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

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
  return 100 + static_cast<int>(::getpid() % 100);
}

ParticipantConfig config(const std::string& rig, const std::string& name) {
  ParticipantConfig c;
  c.domain_id = test_domain();
  c.rig = rig;
  c.name = name;
  return c;
}

TEST(Transport, PlantSampleArrivesIntactOverSharedMemory) {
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
