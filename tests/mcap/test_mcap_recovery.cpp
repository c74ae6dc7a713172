// Crashed (truncated) and corrupted files: recover what is complete, report
// corruption precisely, never return garbage silently.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <string>

#include "mcap_test_util.h"
#include "transport/mcap/mcap_reader.h"
#include "transport/mcap/mcap_writer.h"

namespace maglev::mcap::test {
namespace {

constexpr uint32_t kPerChunk = 100;
constexpr uint32_t kChunks = 5;

class Recovery : public ScratchDir {
 protected:
  // Writes kChunks chunks of kPerChunk messages, flushing after each, and
  // remembers the file size after every chunk (chunk + its message indexes).
  void write(const std::string& compression) {
    path_ = file("full.mcap");
    WriterOptions opt;
    opt.compression = compression;
    Writer w(opt);
    w.open(path_);
    w.write_metadata("rig", {{"name", "bench-1"}});
    const uint16_t s = w.add_schema("maglev::msg::PlantSample", "omgidl", "struct S {};");
    const uint16_t a = w.add_channel("/a", "cdr", s);
    const uint16_t b = w.add_channel("/b", "cdr", s);
    header_end_ = w.bytes_written();
    uint32_t i = 0;
    for (uint32_t c = 0; c < kChunks; ++c) {
      for (uint32_t k = 0; k < kPerChunk; ++k, ++i) {
        const uint16_t ch = i % 3 ? a : b;
        w.write_message(ch, i, 1000 + i, 1000 + i, payload(ch, i));
      }
      w.flush();
      after_chunk_.push_back(w.bytes_written());
    }
    w.close();
    bytes_ = slurp(path_);
    Reader full(path_);
    chunks_ = full.chunk_indexes();
    ASSERT_EQ(chunks_.size(), kChunks);
  }

  // Reads a copy of the file cut to `n` bytes; returns the messages' sequences.
  std::vector<uint32_t> read_cut(size_t n, bool expect_recovered = true) {
    const std::string cut = file("cut.mcap");
    spit(cut, bytes_, n);
    Reader r(cut);
    EXPECT_EQ(r.recovered(), expect_recovered) << "cut at " << n;
    std::vector<uint32_t> seq;
    r.for_each_message([&](const Channel& ch, const MessageView& m) {
      seq.push_back(m.sequence);
      EXPECT_EQ(ch.id, m.channel_id);
      const auto p = payload(m.channel_id, m.sequence);
      EXPECT_TRUE(std::equal(m.data.begin(), m.data.end(), p.begin(), p.end()));
    });
    EXPECT_EQ(r.statistics().message_count, seq.size());
    EXPECT_EQ(r.statistics().chunk_count, seq.size() / kPerChunk) << "cut at " << n;
    EXPECT_EQ(r.channels().size(), 2u);
    EXPECT_EQ(r.schemas().size(), 1u);
    EXPECT_EQ(r.metadata().size(), 1u);
    return seq;
  }

  static std::vector<uint32_t> first(uint32_t n) {
    std::vector<uint32_t> v(n);
    for (uint32_t i = 0; i < n; ++i) v[i] = i;
    return v;
  }

  std::string path_;
  std::vector<uint8_t> bytes_;
  uint64_t header_end_ = 0;
  std::vector<uint64_t> after_chunk_;
  std::vector<ChunkIndex> chunks_;
};

TEST_F(Recovery, TruncatedFileKeepsCompleteChunks) {
  write("zstd");
  // Right after the schemas/channels/metadata: nothing to recover but them.
  EXPECT_EQ(read_cut(header_end_), first(0));
  // Mid-chunk: the chunk being written is lost, the earlier ones are kept.
  EXPECT_EQ(read_cut(chunks_[0].chunk_start_offset + chunks_[0].chunk_length / 2), first(0));
  EXPECT_EQ(read_cut(chunks_[2].chunk_start_offset + 20), first(2 * kPerChunk));
  EXPECT_EQ(read_cut(chunks_[2].chunk_start_offset + 5),
            first(2 * kPerChunk));  // mid record prefix
  // After a chunk but inside its message indexes: the chunk itself is whole.
  EXPECT_EQ(read_cut(chunks_[2].chunk_start_offset + chunks_[2].chunk_length + 3),
            first(3 * kPerChunk));
  // Exactly after a chunk and its indexes.
  for (uint32_t c = 0; c < kChunks; ++c)
    EXPECT_EQ(read_cut(after_chunk_[c]), first((c + 1) * kPerChunk));
  // After DataEnd, inside the summary, and inside the footer.
  EXPECT_EQ(read_cut(after_chunk_.back() + 13), first(kChunks * kPerChunk));
  EXPECT_EQ(read_cut(after_chunk_.back() + 40), first(kChunks * kPerChunk));
  EXPECT_EQ(read_cut(bytes_.size() - 8 - 10), first(kChunks * kPerChunk));
  // Trailing magic cut: footer no longer trusted, everything still recovered.
  EXPECT_EQ(read_cut(bytes_.size() - 1), first(kChunks * kPerChunk));
  // The intact file uses the summary.
  EXPECT_EQ(read_cut(bytes_.size(), false), first(kChunks * kPerChunk));
}

TEST_F(Recovery, RecoveredFileFailsVerify) {
  write("zstd");
  spit(file("cut.mcap"), bytes_, after_chunk_[1] + 7);
  Reader r(file("cut.mcap"));
  ASSERT_TRUE(r.recovered());
  const auto problems = r.verify();
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_NE(problems[0].find("no valid footer"), std::string::npos) << problems[0];
}

TEST_F(Recovery, CutInsideHeaderIsAnError) {
  write("");
  spit(file("cut.mcap"), bytes_, 12);
  EXPECT_THROW(Reader(file("cut.mcap")), FormatError);
  spit(file("cut.mcap"), bytes_, 3);
  EXPECT_THROW(Reader(file("cut.mcap")), FormatError);
}

// A flipped byte inside a chunk's records must be reported with the chunk offset.
void expect_chunk_error(Reader& r, uint64_t chunk_offset, const char* kind) {
  const std::string needle = "offset " + std::to_string(chunk_offset);
  try {
    r.for_each_message([](const Channel&, const MessageView&) {});
    FAIL() << "no exception";
  } catch (const FormatError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(needle), std::string::npos) << what;
    EXPECT_NE(what.find(kind), std::string::npos) << what;
    EXPECT_NE(what.find("bad.mcap"), std::string::npos) << what;
  }
  const auto problems = r.verify();
  ASSERT_FALSE(problems.empty());
  EXPECT_NE(problems[0].find(needle), std::string::npos) << problems[0];
}

TEST_F(Recovery, CorruptedUncompressedChunkIsCrcError) {
  write("");
  const auto& c = chunks_[3];
  auto bad = bytes_;
  bad[c.chunk_start_offset + c.chunk_length - 10] ^= 0x40;  // inside the last message's payload
  spit(file("bad.mcap"), bad, bad.size());
  Reader r(file("bad.mcap"));
  EXPECT_FALSE(r.recovered());
  expect_chunk_error(r, c.chunk_start_offset, "CRC mismatch");
}

TEST_F(Recovery, CorruptedZstdChunkNamesOffset) {
  write("zstd");
  const auto& c = chunks_[1];
  auto bad = bytes_;
  bad[c.chunk_start_offset + c.chunk_length - c.compressed_size / 2] ^= 0x01;
  spit(file("bad.mcap"), bad, bad.size());
  Reader r(file("bad.mcap"));
  // Depending on where the flip lands zstd itself may notice first.
  try {
    r.for_each_message([](const Channel&, const MessageView&) {});
    FAIL() << "no exception";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("offset " + std::to_string(c.chunk_start_offset)),
              std::string::npos)
        << e.what();
  }
}

// A chunk header claiming a huge uncompressed size (a few flipped bits of its length field) is
// a FormatError before anything is allocated, both when the chunk is read through the summary
// and when a footer-less file is scanned at open. Fuzzing found it ending in std::bad_alloc
// (tests/fuzz/corpus/mcap_reader/crash-zstd-huge-uncompressed-size).
TEST_F(Recovery, ImplausibleUncompressedSizeIsFormatError) {
  write("zstd");
  const auto& c = chunks_[1];
  auto bad = bytes_;
  // Chunk content: message_start_time, message_end_time, then uncompressed_size (u64 LE).
  const size_t size_field = c.chunk_start_offset + kRecordPrefixSize + 16;
  bad[size_field + 6] = 0x0F;
  spit(file("bad.mcap"), bad, bad.size());
  Reader r(file("bad.mcap"));
  EXPECT_FALSE(r.recovered());
  expect_chunk_error(r, c.chunk_start_offset, "implausible uncompressed size");

  spit(file("cut.mcap"), bad, after_chunk_.back());  // no summary: open() scans the chunks
  try {
    Reader cut(file("cut.mcap"));
    FAIL() << "no exception";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("implausible uncompressed size"), std::string::npos)
        << e.what();
  }
}

TEST_F(Recovery, CorruptedSummaryIsDetected) {
  write("zstd");
  auto bad = bytes_;
  bad[after_chunk_.back() + 13 + 20] ^= 0xFF;  // inside the first summary record
  spit(file("bad.mcap"), bad, bad.size());
  try {
    Reader r(file("bad.mcap"));
    FAIL() << "no exception";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("summary CRC mismatch"), std::string::npos) << e.what();
  }
}

TEST_F(Recovery, CorruptedDataSectionFailsVerify) {
  write("zstd");
  auto bad = bytes_;
  bad[header_end_ - 3] ^= 0x20;  // a byte of a channel record outside any chunk
  spit(file("bad.mcap"), bad, bad.size());
  Reader r(file("bad.mcap"));
  const auto problems = r.verify();
  ASSERT_FALSE(problems.empty());
  EXPECT_NE(problems.back().find("data section CRC mismatch"), std::string::npos)
      << problems.back();
}

// Any cut point: the reader either recovers a prefix of whole chunks or
// rejects a file cut inside the header; it never crashes or returns garbage.
TEST_F(Recovery, EveryCutPointRecoversWholeChunks) {
  write("zstd");
  for (size_t n = header_end_; n < bytes_.size(); n += 61) {
    const auto seq = read_cut(n, n != bytes_.size());
    ASSERT_EQ(seq.size() % kPerChunk, 0u) << "cut at " << n;
    ASSERT_EQ(seq, first(static_cast<uint32_t>(seq.size()))) << "cut at " << n;
  }
}

// Random byte flips anywhere: only FormatError/runtime_error, never a crash
// (run under ASan/UBSan to make this meaningful).
TEST_F(Recovery, RandomCorruptionFailsCleanly) {
  write("zstd");
  uint32_t x = 12345;
  for (int round = 0; round < 300; ++round) {
    auto bad = bytes_;
    for (int k = 0; k < 1 + round % 3; ++k) {
      x = x * 1664525u + 1013904223u;
      bad[x % bad.size()] ^= static_cast<uint8_t>(1u << (x >> 29));
    }
    spit(file("bad.mcap"), bad, round % 2 ? bad.size() : bad.size() - x % 500);
    try {
      Reader r(file("bad.mcap"));
      r.for_each_message([](const Channel&, const MessageView&) {});
      (void)r.verify();
    } catch (const std::runtime_error&) {
      // expected for most flips
    }
  }
}

// A real crash: the child process dies (_exit: no destructors, no stdio
// flush) in the middle of a chunk. Everything in chunks that were completed
// before the crash must be readable.
TEST_F(Recovery, CrashedWriterProcessLeavesReadableFile) {
  const std::string crashed = file("crashed.mcap");
  const std::string reference = file("reference.mcap");
  auto record = [](const std::string& path, bool crash) {
    WriterOptions opt;
    opt.chunk_size = 256;  // chunks smaller than stdio's buffer: only our flush writes them out
    Writer w(opt);
    w.open(path);
    w.write_metadata("rig", {{"name", "bench-1"}});
    const uint16_t ch = w.add_channel("/a", "cdr", w.add_schema("S", "omgidl", "struct S {};"));
    for (uint32_t i = 0; i < 300; ++i) w.write_message(ch, i, i, i, payload(ch, i));
    if (crash) ::_exit(3);
    const uint64_t completed_before_close = w.chunk_count();
    w.close();
    return completed_before_close;
  };
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) record(crashed, true);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 3);
  // The same recording, closed normally, tells how many chunks were complete
  // when the child died: every one of them must be in the crashed file.
  const uint64_t completed = record(reference, false);

  Reader ref(reference);
  Reader r(crashed);
  ASSERT_TRUE(r.recovered());
  ASSERT_GT(completed, 10u);
  ASSERT_EQ(r.chunk_indexes().size(), completed);
  ASSERT_LT(completed, ref.chunk_indexes().size());  // the open chunk was lost
  uint64_t in_complete_chunks = 0;
  for (size_t c = 0; c < r.chunk_indexes().size(); ++c) {
    for (const auto& [ch, entries] : ref.read_message_indexes(ref.chunk_indexes()[c]))
      in_complete_chunks += entries.size();
  }
  uint32_t next = 0;
  r.for_each_message([&](const Channel&, const MessageView& m) { EXPECT_EQ(m.sequence, next++); });
  EXPECT_EQ(next, in_complete_chunks);
  EXPECT_EQ(r.statistics().message_count, in_complete_chunks);
  ASSERT_EQ(r.metadata().size(), 1u);
  EXPECT_EQ(r.metadata()[0].metadata.at("name"), "bench-1");
}

// chunk_max_age_ns bounds what a crash can lose in wall-clock time: a chunk older than that is
// closed and flushed by the next message, or by flush_if_due() when none comes.
TEST_F(Recovery, ChunksAreClosedByAgeSoAnIdleOrSlowWriterLosesLittle) {
  WriterOptions opt;
  opt.chunk_max_age_ns = 20'000'000;  // 20 ms
  Writer w(opt);
  w.open(file("aged.mcap"));
  const uint16_t s = w.add_schema("maglev::msg::PlantSample", "omgidl", "struct S {};");
  const uint16_t a = w.add_channel("/a", "cdr", s);
  w.write_message(a, 0, 1000, 1000, payload(a, 0));
  EXPECT_EQ(w.chunk_count(), 0u);
  EXPECT_FALSE(w.flush_if_due());  // younger than 20 ms
  usleep(30'000);
  w.write_message(a, 1, 1001, 1001, payload(a, 1));  // closes the chunk it joined: too old
  EXPECT_EQ(w.chunk_count(), 1u);
  w.write_message(a, 2, 1002, 1002, payload(a, 2));
  usleep(30'000);
  EXPECT_TRUE(w.flush_if_due());  // no message came: the idle writer flushes it
  EXPECT_EQ(w.chunk_count(), 2u);
  // Without close(): what a killed process leaves. All three messages are in the file.
  const std::string left = file("left.mcap");
  spit(left, slurp(file("aged.mcap")), slurp(file("aged.mcap")).size());
  Reader r(left);
  EXPECT_TRUE(r.recovered());
  std::vector<uint32_t> seq;
  r.for_each_message([&](const Channel&, const MessageView& m) { seq.push_back(m.sequence); });
  EXPECT_EQ(seq, (std::vector<uint32_t>{0, 1, 2}));
  w.close();
}

}  // namespace
}  // namespace maglev::mcap::test
