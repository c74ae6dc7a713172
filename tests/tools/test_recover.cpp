// maglev-review recover: a complete, indexed file from a truncated one, holding exactly the
// complete chunks of the original.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "tools/review/recover.h"
#include "transport/mcap/mcap_reader.h"
#include "transport/mcap/mcap_writer.h"

namespace maglev::review {
namespace {

namespace fs = std::filesystem;

class Recover : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("maglev-recover-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const char* name) const { return (dir_ / name).string(); }

  fs::path dir_;
};

TEST_F(Recover, ATruncatedFileBecomesAValidIndexedOneWithItsCompleteChunks) {
  const std::string full = path("full.mcap");
  std::vector<std::uintmax_t> size_after_chunk;
  {
    mcap::Writer w;
    w.open(full, "maglev");
    w.write_metadata("rig", {{"name", "ball"}});
    const std::uint16_t s = w.add_schema("maglev::msg::PlantTrace", "omgidl", "struct T {};");
    const std::uint16_t ch = w.add_channel("plant/trace", "cdr", s, {{"rig", "ball"}});
    for (std::uint32_t i = 0; i < 300; ++i) {
      const std::vector<std::uint8_t> data(40, static_cast<std::uint8_t>(i));
      w.write_message(ch, i, 1'000'000ull * i, 1'000'000ull * i, data);
      if (i % 100 == 99) {
        w.flush();
        size_after_chunk.push_back(w.bytes_written());
      }
    }
    w.close();
  }
  // Cut inside the third chunk: what a SIGKILLed recorder leaves.
  const std::string cut = path("cut.mcap");
  {
    std::ifstream in(full, std::ios::binary);
    std::vector<char> bytes((std::istreambuf_iterator<char>(in)), {});
    const auto n = static_cast<std::size_t>(size_after_chunk[1] + 10);  // inside the chunk record
    std::ofstream(cut, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(n));
  }
  const std::string out = path("recovered.mcap");
  const RecoveryReport report = recover_recording(cut, out);
  EXPECT_FALSE(report.had_footer);
  EXPECT_EQ(report.messages, 200u);
  EXPECT_EQ(report.channels, 1u);
  EXPECT_EQ(report.last_log_time_ns, 199'000'000u);

  mcap::Reader r(out);
  EXPECT_FALSE(r.recovered());
  EXPECT_TRUE(r.verify().empty());
  EXPECT_EQ(r.statistics().message_count, 200u);
  EXPECT_EQ(r.header().profile, "maglev");
  ASSERT_EQ(r.channels().size(), 1u);
  EXPECT_EQ(r.channels().begin()->second.topic, "plant/trace");
  EXPECT_EQ(r.channels().begin()->second.metadata.at("rig"), "ball");
  bool rig = false, recovery = false;
  for (const auto& m : r.metadata()) {
    rig = rig || (m.name == "rig" && m.metadata.at("name") == "ball");
    recovery = recovery || (m.name == "recovery" && m.metadata.at("source_had_footer") == "false");
  }
  EXPECT_TRUE(rig);
  EXPECT_TRUE(recovery);
  std::uint32_t next = 0;
  r.for_each_message([&](const mcap::Channel&, const mcap::MessageView& m) {
    EXPECT_EQ(m.sequence, next);
    EXPECT_EQ(m.data[0], static_cast<std::uint8_t>(next));
    ++next;
  });
  EXPECT_EQ(next, 200u);
}

TEST_F(Recover, RefusesToOverwriteItsInput) {
  const std::string full = path("full.mcap");
  {
    mcap::Writer w;
    w.open(full);
    w.close();
  }
  EXPECT_THROW(recover_recording(full, full), std::runtime_error);
  EXPECT_TRUE(mcap::Reader(full).chunk_indexes().empty());  // still there, untouched
}

}  // namespace
}  // namespace maglev::review
