// Implementation of maglev::mcap::Writer; see mcap_writer.h for the file layout.
#include "transport/mcap/mcap_writer.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <limits>
#include <stdexcept>

#ifndef MAGLEV_MCAP_VERSION
#define MAGLEV_MCAP_VERSION "unknown"
#endif

namespace maglev::mcap {

using detail::RecordEncoder;

namespace {
int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
}  // namespace

Writer::Writer(WriterOptions options) : options_(std::move(options)) {
  if (options_.compression != "zstd" && !options_.compression.empty()) {
    throw std::invalid_argument("mcap: unsupported chunk compression '" + options_.compression +
                                "' (use \"zstd\" or \"\")");
  }
  if (options_.chunk_size == 0) options_.chunk_size = 1;
}

Writer::~Writer() {
  if (!is_open()) return;
  try {
    close();
  } catch (...) {
    // Destructors must not throw; whatever reached the file stays recoverable.
    discard();
  }
}

std::string Writer::default_library() { return std::string("maglev-hil ") + MAGLEV_MCAP_VERSION; }

void Writer::fail(const std::string& what) const {
  const int err = errno;
  throw std::runtime_error("mcap: " + what + " '" + path_ + "': " + std::strerror(err));
}

void Writer::discard() {
  if (file_ != nullptr) std::fclose(file_);
  file_ = nullptr;
  close_chunk_index_spill();
}

void Writer::open_chunk_index_spill() {
  // O_TMPFILE: nameless, gone with the process however it ends, and on the recording's own file
  // system, whose free space the recording needs anyway.
  std::filesystem::path dir = std::filesystem::path(path_).parent_path();
  if (dir.empty()) dir = ".";
  int fd = ::open(dir.c_str(), O_TMPFILE | O_RDWR | O_CLOEXEC, 0600);
  if (fd >= 0) {
    chunk_index_spill_ = ::fdopen(fd, "w+b");
    if (chunk_index_spill_ == nullptr) ::close(fd);
  }
  if (chunk_index_spill_ == nullptr) chunk_index_spill_ = std::tmpfile();  // no O_TMPFILE there
  if (chunk_index_spill_ == nullptr) fail("cannot create the chunk index spill file next to");
}

void Writer::close_chunk_index_spill() {
  if (chunk_index_spill_ != nullptr) std::fclose(chunk_index_spill_);
  chunk_index_spill_ = nullptr;
}

void Writer::require_open(const char* what) const {
  if (!is_open())
    throw std::logic_error(std::string("mcap: ") + what + " on a writer that is not open");
}

void Writer::open(const std::string& path, std::string_view profile, std::string_view library) {
  if (is_open()) throw std::logic_error("mcap: open('" + path + "') while '" + path_ + "' is open");
  reset();
  path_ = path;
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) fail("cannot create");

  std::vector<uint8_t> buf(kMagic.begin(), kMagic.end());
  RecordEncoder(buf).header(Header{std::string(profile), std::string(library)});
  try {
    open_chunk_index_spill();
    write_out(buf);
    flush_file();
  } catch (...) {
    discard();
    throw;
  }
}

void Writer::reset() {
  // A Writer can be reused for several files; each starts from a clean state.
  offset_ = 0;
  data_crc_ = detail::Crc32{};
  schemas_.clear();
  channels_.clear();
  close_chunk_index_spill();
  chunk_count_ = 0;
  metadata_indexes_.clear();
  attachment_indexes_.clear();
  stats_ = Statistics{};
  chunk_records_.clear();
  chunk_message_index_.clear();
}

void Writer::write_out(std::span<const uint8_t> bytes) {
  if (!bytes.empty() && std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) {
    fail("write failed on");
  }
  data_crc_.update(bytes);
  offset_ += bytes.size();
}

void Writer::flush_file() {
  if (std::fflush(file_) != 0) fail("flush failed on");
}

uint16_t Writer::add_schema(std::string_view name, std::string_view encoding,
                            std::span<const uint8_t> data) {
  require_open("add_schema");
  if (schemas_.size() >= std::numeric_limits<uint16_t>::max()) {
    throw std::length_error("mcap: too many schemas in '" + path_ + "'");
  }
  Schema s{static_cast<uint16_t>(schemas_.size() + 1), std::string(name), std::string(encoding),
           std::vector<uint8_t>(data.begin(), data.end())};
  std::vector<uint8_t> buf;
  RecordEncoder(buf).schema(s);
  write_out(buf);
  schemas_.push_back(std::move(s));
  return schemas_.back().id;
}

uint16_t Writer::add_schema(std::string_view name, std::string_view encoding,
                            std::string_view text) {
  const auto* p = reinterpret_cast<const uint8_t*>(text.data());
  return add_schema(name, encoding, std::span<const uint8_t>(p, text.size()));
}

uint16_t Writer::add_channel(std::string_view topic, std::string_view message_encoding,
                             uint16_t schema_id, const KeyValueMap& metadata) {
  require_open("add_channel");
  if (schema_id > schemas_.size()) {
    throw std::invalid_argument("mcap: channel '" + std::string(topic) +
                                "' uses unknown schema id " + std::to_string(schema_id));
  }
  if (channels_.size() >= std::numeric_limits<uint16_t>::max()) {
    throw std::length_error("mcap: too many channels in '" + path_ + "'");
  }
  Channel c{static_cast<uint16_t>(channels_.size() + 1), schema_id, std::string(topic),
            std::string(message_encoding), metadata};
  std::vector<uint8_t> buf;
  RecordEncoder(buf).channel(c);
  write_out(buf);
  stats_.channel_message_counts[c.id] = 0;
  channels_.push_back(std::move(c));
  return channels_.back().id;
}

void Writer::write_message(uint16_t channel_id, uint32_t sequence, uint64_t log_time_ns,
                           uint64_t publish_time_ns, std::span<const uint8_t> data) {
  require_open("write_message");
  if (channel_id == 0 || channel_id > channels_.size()) {
    throw std::invalid_argument("mcap: write_message on unknown channel id " +
                                std::to_string(channel_id));
  }
  if (chunk_records_.empty()) {
    chunk_start_time_ = log_time_ns;
    chunk_end_time_ = log_time_ns;
    chunk_opened_wall_ns_ = steady_ns();
  }
  chunk_start_time_ = std::min(chunk_start_time_, log_time_ns);
  chunk_end_time_ = std::max(chunk_end_time_, log_time_ns);
  chunk_message_index_[channel_id].push_back({log_time_ns, chunk_records_.size()});
  RecordEncoder(chunk_records_)
      .message(MessageView{channel_id, sequence, log_time_ns, publish_time_ns, data});

  if (stats_.message_count == 0) {
    stats_.message_start_time = log_time_ns;
    stats_.message_end_time = log_time_ns;
  }
  stats_.message_start_time = std::min(stats_.message_start_time, log_time_ns);
  stats_.message_end_time = std::max(stats_.message_end_time, log_time_ns);
  ++stats_.message_count;
  ++stats_.channel_message_counts[channel_id];

  if (chunk_records_.size() >= options_.chunk_size) {
    close_chunk();
  } else {
    flush_if_due();
  }
}

bool Writer::flush_if_due() {
  if (options_.chunk_max_age_ns == 0 || chunk_records_.empty() || file_ == nullptr) return false;
  if (steady_ns() - chunk_opened_wall_ns_ < static_cast<int64_t>(options_.chunk_max_age_ns))
    return false;
  flush();
  return true;
}

void Writer::close_chunk() {
  if (chunk_records_.empty()) return;
  const bool zstd = options_.compression == "zstd";
  if (zstd) {
    if (!compressor_) compressor_ = std::make_unique<detail::ZstdCompressor>();
    compressor_->compress(chunk_records_, options_.compression_level, compressed_);
  }
  const std::span<const uint8_t> records =
      zstd ? std::span<const uint8_t>(compressed_) : std::span<const uint8_t>(chunk_records_);

  ChunkIndex idx;
  idx.message_start_time = chunk_start_time_;
  idx.message_end_time = chunk_end_time_;
  idx.chunk_start_offset = offset_;
  idx.compression = options_.compression;
  idx.compressed_size = records.size();
  idx.uncompressed_size = chunk_records_.size();

  std::vector<uint8_t>& buf = chunk_out_;  // kept, like compressed_, at its high-water mark
  buf.clear();
  buf.reserve(records.size() + 64);
  RecordEncoder enc(buf);
  enc.begin(Opcode::Chunk);
  enc.u64(chunk_start_time_);
  enc.u64(chunk_end_time_);
  enc.u64(chunk_records_.size());
  enc.u32(detail::crc32(chunk_records_));
  enc.str(options_.compression);
  enc.bytes64(records);
  enc.end();
  idx.chunk_length = buf.size();

  // MessageIndex records follow the chunk, one per channel present in it.
  for (const auto& [ch, entries] : chunk_message_index_) {
    if (entries.empty()) continue;  // a channel of earlier chunks only
    idx.message_index_offsets[ch] = offset_ + buf.size();
    enc.message_index(ch, entries);
  }
  idx.message_index_length = buf.size() - idx.chunk_length;

  // One write + flush per chunk: a crash after this point keeps the chunk.
  write_out(buf);
  flush_file();
  buf.clear();
  RecordEncoder(buf).chunk_index(idx);
  if (std::fwrite(buf.data(), 1, buf.size(), chunk_index_spill_) != buf.size()) {
    fail("cannot write the chunk index spill file next to");
  }
  ++chunk_count_;
  chunk_records_.clear();
  // Emptied, not erased: the channels' index vectors keep their capacity for the next chunk.
  for (auto& [ch, entries] : chunk_message_index_) entries.clear();
}

void Writer::flush() {
  require_open("flush");
  close_chunk();
  flush_file();
}

void Writer::write_metadata(std::string_view name, const KeyValueMap& metadata) {
  require_open("write_metadata");
  std::vector<uint8_t> buf;
  RecordEncoder(buf).metadata(name, metadata);
  metadata_indexes_.push_back(MetadataIndex{offset_, buf.size(), std::string(name)});
  write_out(buf);
  flush_file();
}

void Writer::write_attachment(std::string_view name, std::string_view media_type,
                              std::span<const uint8_t> data, uint64_t log_time_ns,
                              uint64_t create_time_ns) {
  require_open("write_attachment");
  std::vector<uint8_t> buf;
  RecordEncoder enc(buf);
  enc.begin(Opcode::Attachment);
  enc.u64(log_time_ns);
  enc.u64(create_time_ns);
  enc.str(name);
  enc.str(media_type);
  enc.bytes64(data);
  // The attachment CRC covers every preceding field of the record's content.
  enc.u32(detail::crc32(std::span<const uint8_t>(buf).subspan(kRecordPrefixSize)));
  enc.end();
  attachment_indexes_.push_back(AttachmentIndex{offset_, buf.size(), log_time_ns, create_time_ns,
                                                data.size(), std::string(name),
                                                std::string(media_type)});
  write_out(buf);
  flush_file();
}

void Writer::close() {
  if (!is_open()) return;
  try {
    finish();
  } catch (...) {
    discard();  // never write a second DataEnd from the destructor
    throw;
  }
}

void Writer::finish() {
  close_chunk();

  std::vector<uint8_t> buf;
  RecordEncoder(buf).data_end(data_crc_.value());
  write_out(buf);

  // The summary is written in pieces as it is encoded, its CRC kept running: the ChunkIndex
  // group is copied from the spill file, never held in memory whole.
  const uint64_t summary_start = offset_;
  detail::Crc32 summary_crc;
  std::vector<uint8_t> summary;
  RecordEncoder enc(summary);
  auto emit = [&](std::span<const uint8_t> bytes) {
    summary_crc.update(bytes);
    write_out(bytes);
  };
  auto emit_pending = [&] {
    emit(summary);
    summary.clear();
  };
  struct Group {
    Opcode op;
    uint64_t start, length;
  };
  std::vector<Group> groups;
  auto group = [&](Opcode op, auto&& encode) {
    const uint64_t begin = offset_;
    encode();
    emit_pending();
    if (offset_ > begin) groups.push_back({op, begin, offset_ - begin});
  };
  group(Opcode::Schema, [&] {
    for (const auto& s : schemas_) enc.schema(s);
  });
  group(Opcode::Channel, [&] {
    for (const auto& c : channels_) enc.channel(c);
  });
  stats_.schema_count = static_cast<uint16_t>(schemas_.size());
  stats_.channel_count = static_cast<uint32_t>(channels_.size());
  stats_.attachment_count = static_cast<uint32_t>(attachment_indexes_.size());
  stats_.metadata_count = static_cast<uint32_t>(metadata_indexes_.size());
  stats_.chunk_count = static_cast<uint32_t>(chunk_count_);
  group(Opcode::Statistics, [&] { enc.statistics(stats_); });
  group(Opcode::ChunkIndex, [&] {
    if (std::fflush(chunk_index_spill_) != 0 || std::fseek(chunk_index_spill_, 0, SEEK_SET) != 0) {
      fail("cannot read back the chunk index spill file next to");
    }
    std::array<uint8_t, 1 << 16> block;
    for (;;) {
      const size_t n = std::fread(block.data(), 1, block.size(), chunk_index_spill_);
      if (n > 0) emit(std::span<const uint8_t>(block.data(), n));
      if (n < block.size()) break;
    }
    if (std::ferror(chunk_index_spill_))
      fail("cannot read back the chunk index spill file next to");
  });
  group(Opcode::AttachmentIndex, [&] {
    for (const auto& a : attachment_indexes_) enc.attachment_index(a);
  });
  group(Opcode::MetadataIndex, [&] {
    for (const auto& m : metadata_indexes_) enc.metadata_index(m);
  });
  close_chunk_index_spill();

  const uint64_t summary_offset_start = offset_;
  for (const auto& g : groups) enc.summary_offset(g.op, g.start, g.length);

  // The summary CRC covers the summary, the summary offsets and the footer up
  // to (not including) the CRC field itself, so the footer's length prefix
  // must already be final: it is written by hand rather than via begin/end.
  enc.u8(static_cast<uint8_t>(Opcode::Footer));
  enc.u64(20);
  enc.u64(summary_start);
  enc.u64(summary_offset_start);
  summary_crc.update(summary);
  enc.u32(summary_crc.value());
  summary.insert(summary.end(), kMagic.begin(), kMagic.end());
  write_out(summary);

  if (std::fclose(file_) != 0) {
    file_ = nullptr;
    fail("close failed on");
  }
  file_ = nullptr;
}

}  // namespace maglev::mcap
