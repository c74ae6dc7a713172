// Writer -> Reader round trips: every field survives, counts and indexes agree.
#include <gtest/gtest.h>
#include <malloc.h>

#include <string>
#include <tuple>

#include "mcap_test_util.h"
#include "transport/mcap/mcap_reader.h"
#include "transport/mcap/mcap_writer.h"

namespace maglev::mcap::test {
namespace {

struct Expected {
  uint16_t channel;
  uint32_t sequence;
  uint64_t log_time;
  uint64_t publish_time;
  std::vector<uint8_t> data;
};

class RoundTrip : public ScratchDir, public ::testing::WithParamInterface<std::string> {};

TEST_P(RoundTrip, AllFieldsCountsAndIndexes) {
  const std::string path = file("rt.mcap");
  WriterOptions opt;
  opt.compression = GetParam();
  opt.chunk_size = 8 * 1024;
  std::vector<Expected> expected;
  uint16_t plant = 0, cmd = 0, trip = 0;
  {
    Writer w(opt);
    w.open(path, "maglev", "test-lib");
    const uint16_t s1 = w.add_schema("maglev::msg::PlantSample", "omgidl", "module maglev { };");
    const uint16_t s2 =
        w.add_schema("maglev::msg::Command", "omgidl", std::string_view("struct C {};"));
    plant = w.add_channel("/plant/sample", "cdr", s1, {{"qos", "best_effort"}});
    cmd = w.add_channel("/controller/command", "cdr", s2);
    trip = w.add_channel("/supervisor/trip", "cdr", s2, {{"role", "safety"}});
    w.write_metadata("rig", {{"name", "bench-1"}, {"coil_ohm", "4.2"}});
    for (uint32_t i = 0; i < 5000; ++i) {
      const uint16_t ch = i % 7 == 0 ? trip : (i % 2 ? plant : cmd);
      expected.push_back({ch, i / 3, 1'000'000'000ull + i * 1000ull, 999'000'000ull + i * 1000ull,
                          payload(ch, i)});
      const auto& e = expected.back();
      w.write_message(e.channel, e.sequence, e.log_time, e.publish_time, e.data);
    }
    w.write_metadata("operator_notes", {{"text", "step test, 2 mm"}});
    EXPECT_EQ(w.message_count(), 5000u);
    w.close();
    EXPECT_GT(w.chunk_count(), 5u);
    EXPECT_EQ(w.bytes_written(), std::filesystem::file_size(path));
  }

  Reader r(path);
  EXPECT_FALSE(r.recovered());
  EXPECT_EQ(r.header().profile, "maglev");
  EXPECT_EQ(r.header().library, "test-lib");
  ASSERT_EQ(r.schemas().size(), 2u);
  EXPECT_EQ(r.schemas().at(1).name, "maglev::msg::PlantSample");
  EXPECT_EQ(r.schemas().at(1).encoding, "omgidl");
  EXPECT_EQ(std::string(r.schemas().at(2).data.begin(), r.schemas().at(2).data.end()),
            "struct C {};");
  ASSERT_EQ(r.channels().size(), 3u);
  EXPECT_EQ(r.channels().at(plant).topic, "/plant/sample");
  EXPECT_EQ(r.channels().at(plant).metadata.at("qos"), "best_effort");
  EXPECT_EQ(r.channels().at(trip).schema_id, 2);
  EXPECT_EQ(r.channels().at(cmd).message_encoding, "cdr");
  ASSERT_EQ(r.metadata().size(), 2u);
  EXPECT_EQ(r.metadata()[0].name, "rig");
  EXPECT_EQ(r.metadata()[0].metadata.at("coil_ohm"), "4.2");
  EXPECT_EQ(r.metadata()[1].metadata.at("text"), "step test, 2 mm");

  const Statistics& st = r.statistics();
  EXPECT_EQ(st.message_count, 5000u);
  EXPECT_EQ(st.schema_count, 2u);
  EXPECT_EQ(st.channel_count, 3u);
  EXPECT_EQ(st.metadata_count, 2u);
  EXPECT_EQ(st.attachment_count, 0u);
  EXPECT_EQ(st.chunk_count, r.chunk_indexes().size());
  EXPECT_EQ(st.message_start_time, expected.front().log_time);
  EXPECT_EQ(st.message_end_time, expected.back().log_time);
  std::map<uint16_t, uint64_t> per_channel;
  for (const auto& e : expected) ++per_channel[e.channel];
  EXPECT_EQ(st.channel_message_counts, per_channel);

  size_t n = 0;
  r.for_each_message([&](const Channel& ch, const MessageView& m) {
    ASSERT_LT(n, expected.size());
    const auto& e = expected[n++];
    EXPECT_EQ(ch.id, e.channel);
    EXPECT_EQ(m.channel_id, e.channel);
    EXPECT_EQ(m.sequence, e.sequence);
    EXPECT_EQ(m.log_time, e.log_time);
    EXPECT_EQ(m.publish_time, e.publish_time);
    EXPECT_TRUE(std::equal(m.data.begin(), m.data.end(), e.data.begin(), e.data.end()))
        << "message " << n - 1;
  });
  EXPECT_EQ(n, expected.size());

  // Chunk indexes point at parseable chunks; message indexes resolve to the
  // right messages (checked against the expected list via their log times).
  std::map<uint64_t, const Expected*> by_time;
  for (const auto& e : expected) by_time[e.log_time] = &e;
  uint64_t indexed = 0;
  for (const auto& ci : r.chunk_indexes()) {
    EXPECT_EQ(ci.compression, GetParam());
    const auto records = r.read_chunk(ci);
    EXPECT_EQ(records.size(), ci.uncompressed_size);
    if (GetParam().empty()) {
      EXPECT_EQ(ci.compressed_size, ci.uncompressed_size);
    }
    EXPECT_LE(ci.message_start_time, ci.message_end_time);
    for (const auto& [ch, entries] : r.read_message_indexes(ci)) {
      for (const auto& entry : entries) {
        const MessageView m = r.message_at(records, entry.offset, ci);
        const Expected& e = *by_time.at(entry.log_time);
        EXPECT_EQ(m.channel_id, ch);
        EXPECT_EQ(e.channel, ch);
        EXPECT_EQ(m.sequence, e.sequence);
        EXPECT_TRUE(std::equal(m.data.begin(), m.data.end(), e.data.begin(), e.data.end()));
        EXPECT_GE(entry.log_time, ci.message_start_time);
        EXPECT_LE(entry.log_time, ci.message_end_time);
        ++indexed;
      }
    }
  }
  EXPECT_EQ(indexed, expected.size());
  EXPECT_TRUE(r.verify().empty());
}

INSTANTIATE_TEST_SUITE_P(Compression, RoundTrip,
                         ::testing::Values(std::string("zstd"), std::string("")),
                         [](const auto& info) {
                           return info.param.empty() ? std::string("none") : info.param;
                         });

using Files = ScratchDir;

TEST_F(Files, EmptyFileIsValid) {
  const std::string path = file("empty.mcap");
  {
    Writer w;
    w.open(path);
    w.close();
  }
  Reader r(path);
  EXPECT_FALSE(r.recovered());
  EXPECT_EQ(r.header().library, Writer::default_library());
  EXPECT_EQ(r.header().library.rfind("maglev-hil ", 0), 0u);
  EXPECT_EQ(r.statistics().message_count, 0u);
  EXPECT_EQ(r.statistics().chunk_count, 0u);
  EXPECT_TRUE(r.chunk_indexes().empty());
  EXPECT_TRUE(r.channels().empty());
  size_t n = 0;
  r.for_each_message([&](const Channel&, const MessageView&) { ++n; });
  EXPECT_EQ(n, 0u);
  EXPECT_TRUE(r.verify().empty());
}

TEST_F(Files, ChannelsWithoutMessages) {
  const std::string path = file("nomsg.mcap");
  {
    Writer w;
    w.open(path);
    w.add_channel("/x", "cdr", w.add_schema("X", "omgidl", "struct X {};"));
    w.flush();  // nothing buffered: must not create an empty chunk
  }             // destructor closes
  Reader r(path);
  EXPECT_FALSE(r.recovered());
  EXPECT_EQ(r.channels().size(), 1u);
  EXPECT_EQ(r.statistics().chunk_count, 0u);
  EXPECT_EQ(r.statistics().channel_message_counts.at(1), 0u);
  EXPECT_TRUE(r.verify().empty());
}

TEST_F(Files, AttachmentAndFlushMakeChunks) {
  const std::string path = file("att.mcap");
  const std::vector<uint8_t> blob = {1, 2, 3, 4, 5};
  {
    Writer w;
    w.open(path);
    const uint16_t ch = w.add_channel("/x", "cdr", w.add_schema("X", "omgidl", "struct X {};"));
    w.write_attachment("plant.yaml", "application/yaml", blob, 5, 6);
    for (uint32_t i = 0; i < 3; ++i) {
      w.write_message(ch, i, i, i, payload(ch, i));
      w.flush();
    }
    EXPECT_EQ(w.chunk_count(), 3u);
    w.close();
  }
  Reader r(path);
  ASSERT_EQ(r.attachment_indexes().size(), 1u);
  EXPECT_EQ(r.attachment_indexes()[0].name, "plant.yaml");
  EXPECT_EQ(r.attachment_indexes()[0].data_size, blob.size());
  EXPECT_EQ(r.statistics().attachment_count, 1u);
  EXPECT_EQ(r.chunk_indexes().size(), 3u);
  EXPECT_TRUE(r.verify().empty());
}

// A supervisor records for hours: ~17 chunks a second at 10 kHz. The writer spills each chunk's
// ChunkIndex to a file instead of keeping it (the 30-minute soak grew 24 MB/h doing so), so its
// heap must not grow with the chunk count, and the summary it writes must index every chunk.
TEST_F(Files, TheWriterHeapDoesNotGrowWithTheChunkCount) {
  const std::string path = file("long.mcap");
  constexpr uint32_t kWarmUpChunks = 1000, kChunks = 20000;
  std::size_t heap_after_warm_up = 0;
  {
    WriterOptions opt;
    opt.chunk_size = 1;  // one message per chunk
    Writer w(opt);
    w.open(path);
    const uint16_t a = w.add_channel("/a", "cdr", w.add_schema("A", "omgidl", "struct A {};"));
    const uint16_t b = w.add_channel("/b", "cdr", 0);
    for (uint32_t i = 0; i < kChunks; ++i) {
      if (i == kWarmUpChunks) heap_after_warm_up = mallinfo2().uordblks;
      const uint16_t ch = i % 2 ? a : b;
      w.write_message(ch, i, i, i, payload(ch, i));
    }
    const std::size_t heap_at_end = mallinfo2().uordblks;
    // Per chunk the old in-memory index held ~400 B: 19,000 chunks would be ~7.6 MB.
    EXPECT_LT(heap_at_end, heap_after_warm_up + 64 * 1024)
        << "heap grew by " << (heap_at_end - heap_after_warm_up) << " B over "
        << (kChunks - kWarmUpChunks) << " chunks";
    w.close();
    EXPECT_GE(w.chunk_count(), kChunks - 1);
  }
  Reader r(path);
  EXPECT_FALSE(r.recovered());
  EXPECT_GE(r.chunk_indexes().size(), kChunks - 1);
  EXPECT_EQ(r.statistics().chunk_count, r.chunk_indexes().size());
  EXPECT_EQ(r.statistics().message_count, kChunks);
  EXPECT_TRUE(r.verify().empty());
}

TEST_F(Files, BadPathsGiveClearErrors) {
  Writer w;
  try {
    w.open("/nonexistent-dir/x.mcap");
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/x.mcap"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("No such file or directory"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(w.is_open());
  EXPECT_THROW(w.write_message(1, 0, 0, 0, {}), std::logic_error);

  try {
    Reader r(file("missing.mcap"));
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.mcap"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("No such file or directory"), std::string::npos)
        << e.what();
  }

  spit(file("text.mcap"),
       {'h', 'e', 'l', 'l', 'o', ' ', 'w', 'o', 'r', 'l', 'd', '!', '!', '!', '!', '!', '!', '!'},
       18);
  try {
    Reader r(file("text.mcap"));
    FAIL() << "no exception";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("not an MCAP file"), std::string::npos) << e.what();
  }
}

TEST_F(Files, MisuseIsRejected) {
  EXPECT_THROW(Writer(WriterOptions{1024, "lz4", 3}), std::invalid_argument);
  Writer w;
  w.open(file("misuse.mcap"));
  EXPECT_THROW(w.add_channel("/x", "cdr", 7), std::invalid_argument);
  EXPECT_THROW(w.write_message(1, 0, 0, 0, {}), std::invalid_argument);
  EXPECT_THROW(w.open(file("other.mcap")), std::logic_error);
  w.close();
  EXPECT_FALSE(w.is_open());
}

}  // namespace
}  // namespace maglev::mcap::test
