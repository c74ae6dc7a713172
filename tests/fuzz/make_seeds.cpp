// Writes the binary seeds of the fuzz corpora with the project's own encoders, so the fuzzers
// start from what the recorder and the rig link really produce: small MCAP recordings (zstd and
// uncompressed chunks, metadata, an attachment, and one cut short as a crash leaves it) and rig
// frames of both kinds. Run once by hand when a format changes (README.md); not a test.
//
//   fuzz_make_seeds CORPUS_DIR    (CORPUS_DIR/mcap_reader and CORPUS_DIR/rig_frames must exist)
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "plant_server/rig_frames.h"
#include "transport/mcap/mcap_writer.h"

namespace fs = std::filesystem;
namespace rf = maglev::plant_server::rig_frames;

namespace {

std::vector<std::uint8_t> read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_file(const fs::path& path, std::span<const std::uint8_t> bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

// A recording shaped like the recorder's, only tiny: two channels on one schema, a few messages
// spread over two chunks, the metadata and an attachment.
void write_mcap(const fs::path& path, const std::string& compression) {
  maglev::mcap::WriterOptions options;
  options.compression = compression;
  options.chunk_size = 96;  // several chunks from a handful of messages
  maglev::mcap::Writer writer(options);
  writer.open(path.string(), "maglev");
  const std::uint16_t schema =
      writer.add_schema("maglev::msg::PlantSample", "omgidl", "struct PlantSample { long s; };");
  const std::uint16_t trace = writer.add_channel("plant/trace", "cdr", schema, {{"rig", "ball"}});
  const std::uint16_t state = writer.add_channel("supervisor/state", "cdr", schema);
  writer.write_metadata("rig", {{"name", "ball"}, {"yaml", "rig: {name: ball}"}});
  for (std::uint32_t k = 0; k < 6; ++k) {
    const std::uint8_t payload[] = {0, 1, 0, 0, static_cast<std::uint8_t>(k), 0, 0, 0};
    writer.write_message(k % 3 == 2 ? state : trace, k, 1000u + 100u * k, 1000u + 100u * k,
                         payload);
  }
  const std::uint8_t note[] = {'o', 'k'};
  writer.write_attachment("notes.txt", "text/plain", note, 1500, 1500);
  writer.close();
}

void write_frames(const fs::path& dir) {
  std::uint8_t buffer[rf::kMaxFrameBytes];
  // Byte 0 is the target's knob (fuzz_rig_frames.cpp): the link's channel count, CRC kept as is.
  auto save = [&](const std::string& name, std::uint8_t knob, std::size_t n) {
    std::vector<std::uint8_t> bytes{knob};
    bytes.insert(bytes.end(), buffer, buffer + n);
    write_file(dir / name, bytes);
  };
  rf::Command command;
  command.seq = 41;
  command.host_time_ns = 123456789;
  command.flags = rf::command_flags::kEnergise;
  command.channel_count = 1;
  command.voltage_v[0] = 3.5f;
  save("command_1ch", 1, rf::encode_command(command, buffer));
  command.flags = rf::command_flags::kSync;
  command.channel_count = rf::kMaxChannels;
  for (int c = 0; c < rf::kMaxChannels; ++c) command.voltage_v[c] = -1.0f + 0.25f * c;
  save("command_sync_max", 0, rf::encode_command(command, buffer));

  rf::Sample sample;
  sample.seq = 42;
  sample.device_time_ns = 4200000;
  sample.status = rf::status_bits::kEnergised | rf::status_bits::kCommandGap;
  sample.channel_count = 1;
  sample.gap_m[0] = 0.004f;
  sample.current_a[0] = 0.8f;
  save("sample_1ch", 1, rf::encode_sample(sample, buffer));
  sample.status = rf::status_bits::kWatchdogTripped | rf::status_bits::kEstopLatched;
  sample.channel_count = 4;
  for (int c = 0; c < 4; ++c) {
    sample.gap_m[c] = 0.001f * c;
    sample.current_a[c] = 0.5f * c;
  }
  save("sample_4ch", 4, rf::encode_sample(sample, buffer));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s CORPUS_DIR\n", argv[0]);
    return 2;
  }
  const fs::path corpus(argv[1]);
  try {
    const fs::path mcap = corpus / "mcap_reader";
    fs::create_directories(mcap);
    fs::create_directories(corpus / "rig_frames");
    write_mcap(mcap / "seed_zstd.mcap", "zstd");
    write_mcap(mcap / "seed_uncompressed.mcap", "");
    // What a killed recorder leaves: no summary, no footer, the last chunk cut in the middle.
    std::vector<std::uint8_t> whole = read_file(mcap / "seed_zstd.mcap");
    whole.resize(whole.size() * 2 / 3);
    write_file(mcap / "seed_truncated.mcap", whole);
    write_frames(corpus / "rig_frames");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_make_seeds: %s\n", e.what());
    return 1;
  }
  return 0;
}
