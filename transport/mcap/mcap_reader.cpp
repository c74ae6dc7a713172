// Implementation of maglev::mcap::Reader; see mcap_reader.h.
#include "transport/mcap/mcap_reader.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <iterator>

#include "transport/mcap/records.h"

namespace maglev::mcap {

using detail::FieldDecoder;

namespace {

constexpr uint64_t kFooterRecordSize = kRecordPrefixSize + 20;
constexpr uint64_t kDataEndRecordSize = kRecordPrefixSize + 4;

uint64_t le64(const uint8_t* p) {
  uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

uint32_t le32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0] | (p[1] << 8) | (p[2] << 16)) |
         (static_cast<uint32_t>(p[3]) << 24);
}

const char* opcode_name(uint8_t op) {
  static const char* const kNames[] = {
      "?",        "Header",        "Footer",        "Schema",     "Channel",         "Message",
      "Chunk",    "MessageIndex",  "ChunkIndex",    "Attachment", "AttachmentIndex", "Statistics",
      "Metadata", "MetadataIndex", "SummaryOffset", "DataEnd"};
  return op < std::size(kNames) ? kNames[op] : "unknown";
}

}  // namespace

Reader::~Reader() { close(); }

void Reader::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

std::string Reader::where(uint64_t offset) const {
  return path_ + ": offset " + std::to_string(offset);
}

std::vector<uint8_t> Reader::read_at(uint64_t offset, uint64_t length) const {
  if (offset > size_ || length > size_ - offset) {
    throw FormatError(where(offset) + ": " + std::to_string(length) +
                      " bytes requested beyond the end of the file (" + std::to_string(size_) +
                      " bytes)");
  }
  std::vector<uint8_t> buf(static_cast<size_t>(length));
  size_t done = 0;
  while (done < buf.size()) {
    const ssize_t n =
        ::pread(fd_, buf.data() + done, buf.size() - done, static_cast<off_t>(offset + done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      throw std::runtime_error("mcap: read failed: " + where(offset + done) + ": " +
                               (n < 0 ? std::strerror(errno) : "unexpected end of file"));
    }
    done += static_cast<size_t>(n);
  }
  return buf;
}

void Reader::open(const std::string& path) {
  try {
    open_file(path);
  } catch (...) {
    close();  // a constructor that throws never runs ~Reader: do not leak the fd
    throw;
  }
}

void Reader::open_file(const std::string& path) {
  close();
  path_ = path;
  size_ = 0;
  recovered_ = false;
  data_end_offset_.reset();
  data_section_crc_ = 0;
  header_ = Header{};
  schemas_.clear();
  channels_.clear();
  statistics_ = Statistics{};
  metadata_.clear();
  metadata_indexes_.clear();
  chunk_indexes_.clear();
  attachment_indexes_.clear();
  blocks_.clear();

  fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0)
    throw std::runtime_error("mcap: cannot open '" + path + "': " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd_, &st) != 0) {
    const int err = errno;
    close();
    throw std::runtime_error("mcap: cannot stat '" + path + "': " + std::strerror(err));
  }
  size_ = static_cast<uint64_t>(st.st_size);

  // Leading magic and Header are required even for a crashed recording.
  if (size_ < kMagic.size() + kRecordPrefixSize ||
      !std::equal(kMagic.begin(), kMagic.end(), read_at(0, kMagic.size()).begin())) {
    throw FormatError(path + ": not an MCAP file (missing leading magic)");
  }
  const auto prefix = read_at(kMagic.size(), kRecordPrefixSize);
  const uint64_t header_len = le64(prefix.data() + 1);
  if (prefix[0] != static_cast<uint8_t>(Opcode::Header) ||
      header_len > size_ - kMagic.size() - kRecordPrefixSize) {
    throw FormatError(where(kMagic.size()) + ": expected a complete Header record");
  }
  const auto content = read_at(kMagic.size() + kRecordPrefixSize, header_len);
  header_ = FieldDecoder(content, where(kMagic.size())).header();
  data_start_ = kMagic.size() + kRecordPrefixSize + header_len;

  if (!try_load_summary()) {
    // No (valid) footer: a crashed or still-being-written file.
    recovered_ = true;
    scan_data_section(data_start_);
  }
}

bool Reader::try_load_summary() {
  if (size_ < data_start_ + kFooterRecordSize + kMagic.size()) return false;
  const uint64_t footer_at = size_ - kMagic.size() - kFooterRecordSize;
  const auto tail = read_at(footer_at, kFooterRecordSize + kMagic.size());
  if (!std::equal(kMagic.begin(), kMagic.end(), tail.begin() + kFooterRecordSize)) return false;
  if (tail[0] != static_cast<uint8_t>(Opcode::Footer) || le64(tail.data() + 1) != 20) return false;
  const uint64_t summary_start = le64(tail.data() + 9);
  const uint64_t summary_offset_start = le64(tail.data() + 17);
  const uint32_t summary_crc = le32(tail.data() + 25);

  if (summary_start == 0) {  // a complete file written without a summary
    scan_data_section(data_start_);
    return true;
  }
  if (summary_start < data_start_ || summary_start > footer_at ||
      (summary_offset_start != 0 &&
       (summary_offset_start < summary_start || summary_offset_start > footer_at))) {
    throw FormatError(where(footer_at) + ": Footer points outside the file (summary_start " +
                      std::to_string(summary_start) + ")");
  }
  const auto summary = read_at(summary_start, footer_at - summary_start);
  if (summary_crc != 0) {
    detail::Crc32 crc;
    crc.update(summary);
    crc.update(std::span<const uint8_t>(tail).first(kRecordPrefixSize + 16));
    if (crc.value() != summary_crc) {
      throw FormatError(where(summary_start) + ": summary CRC mismatch (stored " +
                        detail::hex(summary_crc) + ", computed " + detail::hex(crc.value()) + ")");
    }
  }

  bool have_statistics = false;
  for (uint64_t pos = 0; pos < summary.size();) {
    const uint64_t at = summary_start + pos;
    if (summary.size() - pos < kRecordPrefixSize)
      throw FormatError(where(at) + ": truncated record in summary");
    const uint8_t op = summary[pos];
    const uint64_t len = le64(summary.data() + pos + 1);
    if (len > summary.size() - pos - kRecordPrefixSize) {
      throw FormatError(where(at) + ": " + opcode_name(op) + " record overruns the summary");
    }
    FieldDecoder d(std::span<const uint8_t>(summary).subspan(pos + kRecordPrefixSize, len),
                   where(at) + " (" + opcode_name(op) + ")");
    switch (static_cast<Opcode>(op)) {
      case Opcode::Schema: {
        auto s = d.schema();
        schemas_[s.id] = std::move(s);
        break;
      }
      case Opcode::Channel: {
        auto c = d.channel();
        channels_[c.id] = std::move(c);
        break;
      }
      case Opcode::Statistics:
        statistics_ = d.statistics();
        have_statistics = true;
        break;
      case Opcode::ChunkIndex:
        chunk_indexes_.push_back(d.chunk_index());
        break;
      case Opcode::MetadataIndex:
        metadata_indexes_.push_back(d.metadata_index());
        break;
      case Opcode::AttachmentIndex:
        attachment_indexes_.push_back(d.attachment_index());
        break;
      default:
        break;  // SummaryOffset and unknown records: nothing we need
    }
    pos += kRecordPrefixSize + len;
  }

  std::sort(chunk_indexes_.begin(), chunk_indexes_.end(),
            [](const ChunkIndex& a, const ChunkIndex& b) {
              return a.chunk_start_offset < b.chunk_start_offset;
            });
  for (size_t i = 0; i < chunk_indexes_.size(); ++i) {
    blocks_.push_back(
        {chunk_indexes_[i].chunk_start_offset, chunk_indexes_[i].chunk_length, true, i});
  }
  if (!have_statistics) {  // optional in the spec; rebuild what the indexes tell
    statistics_.chunk_count = static_cast<uint32_t>(chunk_indexes_.size());
    statistics_.schema_count = static_cast<uint16_t>(schemas_.size());
    statistics_.channel_count = static_cast<uint32_t>(channels_.size());
  }
  read_metadata_records();

  // DataEnd sits right before the summary; its CRC is checked by verify().
  if (summary_start >= data_start_ + kDataEndRecordSize) {
    const uint64_t at = summary_start - kDataEndRecordSize;
    const auto rec = read_at(at, kDataEndRecordSize);
    if (rec[0] == static_cast<uint8_t>(Opcode::DataEnd) && le64(rec.data() + 1) == 4) {
      data_end_offset_ = at;
      data_section_crc_ = le32(rec.data() + kRecordPrefixSize);
    }
  }
  return true;
}

void Reader::read_metadata_records() {
  for (const auto& idx : metadata_indexes_) {
    if (idx.length < kRecordPrefixSize)
      throw FormatError(where(idx.offset) + ": bad MetadataIndex length");
    const auto rec = read_at(idx.offset, idx.length);
    if (rec[0] != static_cast<uint8_t>(Opcode::Metadata)) {
      throw FormatError(where(idx.offset) + ": MetadataIndex '" + idx.name +
                        "' does not point at a Metadata record");
    }
    FieldDecoder d(std::span<const uint8_t>(rec).subspan(kRecordPrefixSize),
                   where(idx.offset) + " (Metadata)");
    metadata_.push_back(d.metadata());
  }
}

void Reader::scan_data_section(uint64_t from) {
  // Every record is opcode + length + content. A record whose prefix or
  // content runs past the end of the file is where a crash cut the file.
  Statistics s;
  auto count = [&](const Channel&, const MessageView& m) {
    if (s.message_count == 0) s.message_start_time = s.message_end_time = m.log_time;
    s.message_start_time = std::min(s.message_start_time, m.log_time);
    s.message_end_time = std::max(s.message_end_time, m.log_time);
    ++s.message_count;
    ++s.channel_message_counts[m.channel_id];
  };
  for (uint64_t pos = from; size_ - pos >= kRecordPrefixSize;) {
    const auto prefix = read_at(pos, kRecordPrefixSize);
    const uint8_t op = prefix[0];
    const uint64_t len = le64(prefix.data() + 1);
    if (op == 0 || len > size_ - pos - kRecordPrefixSize)
      break;  // incomplete (or zero-filled) tail
    const uint64_t end = pos + kRecordPrefixSize + len;
    if (static_cast<Opcode>(op) == Opcode::DataEnd) {
      data_end_offset_ = pos;
      if (len >= 4) data_section_crc_ = le32(read_at(pos + kRecordPrefixSize, 4).data());
      break;
    }
    switch (static_cast<Opcode>(op)) {
      case Opcode::Schema:
      case Opcode::Channel:
      case Opcode::Metadata:
      case Opcode::Attachment:
      case Opcode::Message: {
        const auto content = read_at(pos + kRecordPrefixSize, len);
        FieldDecoder d(content, where(pos) + " (" + opcode_name(op) + ")");
        if (op == static_cast<uint8_t>(Opcode::Schema)) {
          auto sc = d.schema();
          schemas_[sc.id] = std::move(sc);
        } else if (op == static_cast<uint8_t>(Opcode::Channel)) {
          auto c = d.channel();
          channels_[c.id] = std::move(c);
        } else if (op == static_cast<uint8_t>(Opcode::Metadata)) {
          metadata_indexes_.push_back({pos, end - pos, {}});
          metadata_.push_back(d.metadata());
          metadata_indexes_.back().name = metadata_.back().name;
        } else if (op == static_cast<uint8_t>(Opcode::Attachment)) {
          AttachmentIndex a;
          a.offset = pos;
          a.length = end - pos;
          a.log_time = d.u64();
          a.create_time = d.u64();
          a.name = d.str();
          a.media_type = d.str();
          a.data_size = d.u64();
          attachment_indexes_.push_back(std::move(a));
        } else {
          visit_records(std::span<const uint8_t>(read_at(pos, end - pos)), pos, count);
          blocks_.push_back({pos, end - pos, false, 0});
        }
        break;
      }
      case Opcode::Chunk: {
        const auto rec = read_at(pos, end - pos);
        FieldDecoder d(std::span<const uint8_t>(rec).subspan(kRecordPrefixSize),
                       where(pos) + " (Chunk)");
        const auto h = detail::decode_chunk(d);
        ChunkIndex c;
        c.message_start_time = h.message_start_time;
        c.message_end_time = h.message_end_time;
        c.chunk_start_offset = pos;
        c.chunk_length = end - pos;
        c.compression = h.compression;
        c.compressed_size = h.records.size();
        c.uncompressed_size = h.uncompressed_size;
        chunk_indexes_.push_back(c);
        blocks_.push_back({pos, end - pos, true, chunk_indexes_.size() - 1});
        visit_records(chunk_records(pos, end - pos), pos, count);
        break;
      }
      case Opcode::MessageIndex:
        if (!chunk_indexes_.empty()) {
          auto& c = chunk_indexes_.back();
          const auto ch = FieldDecoder(read_at(pos + kRecordPrefixSize, std::min<uint64_t>(len, 2)),
                                       where(pos) + " (MessageIndex)")
                              .u16();
          c.message_index_offsets[ch] = pos;
          c.message_index_length = end - (c.chunk_start_offset + c.chunk_length);
        }
        break;
      default:
        break;  // records we do not need, and unknown opcodes, are skipped
    }
    pos = end;
  }
  s.schema_count = static_cast<uint16_t>(schemas_.size());
  s.channel_count = static_cast<uint32_t>(channels_.size());
  s.attachment_count = static_cast<uint32_t>(attachment_indexes_.size());
  s.metadata_count = static_cast<uint32_t>(metadata_.size());
  s.chunk_count = static_cast<uint32_t>(chunk_indexes_.size());
  for (const auto& [id, c] : channels_) s.channel_message_counts.try_emplace(id, 0);
  statistics_ = std::move(s);
}

std::vector<uint8_t> Reader::chunk_records(uint64_t offset, uint64_t length) {
  const auto rec = read_at(offset, length);
  const std::string w = where(offset) + " (Chunk)";
  if (rec.size() < kRecordPrefixSize || rec[0] != static_cast<uint8_t>(Opcode::Chunk)) {
    throw FormatError(w + ": chunk index does not point at a Chunk record");
  }
  FieldDecoder d(std::span<const uint8_t>(rec).subspan(kRecordPrefixSize), w);
  const auto h = detail::decode_chunk(d);
  std::vector<uint8_t> out;
  if (h.compression == "zstd") {
    out = detail::zstd_decompress(h.records, h.uncompressed_size, w);
  } else if (h.compression.empty()) {
    if (h.records.size() != h.uncompressed_size)
      throw FormatError(w + ": uncompressed size mismatch");
    out.assign(h.records.begin(), h.records.end());
  } else {
    throw FormatError(w + ": unsupported chunk compression '" + h.compression + "'");
  }
  if (h.uncompressed_crc != 0) {
    const uint32_t crc = detail::crc32(out);
    if (crc != h.uncompressed_crc) {
      throw FormatError(w + ": chunk CRC mismatch (stored " + detail::hex(h.uncompressed_crc) +
                        ", computed " + detail::hex(crc) + ")");
    }
  }
  return out;
}

std::vector<uint8_t> Reader::read_chunk(const ChunkIndex& chunk) {
  return chunk_records(chunk.chunk_start_offset, chunk.chunk_length);
}

void Reader::deliver(const MessageView& m, uint64_t offset, const MessageCallback& cb) {
  const auto it = channels_.find(m.channel_id);
  if (it == channels_.end()) {
    throw FormatError(where(offset) + ": message on unknown channel " +
                      std::to_string(m.channel_id));
  }
  cb(it->second, m);
}

void Reader::visit_records(std::span<const uint8_t> records, uint64_t block_offset,
                           const MessageCallback& cb) {
  // `records` is either a chunk's uncompressed records or one top-level record.
  for (uint64_t pos = 0; pos < records.size();) {
    const std::string w = where(block_offset) + ", record at " + std::to_string(pos);
    if (records.size() - pos < kRecordPrefixSize) throw FormatError(w + ": truncated record");
    const uint8_t op = records[pos];
    const uint64_t len = le64(records.data() + pos + 1);
    if (len > records.size() - pos - kRecordPrefixSize)
      throw FormatError(w + ": record overruns its chunk");
    FieldDecoder d(records.subspan(pos + kRecordPrefixSize, len), w + " (" + opcode_name(op) + ")");
    if (op == static_cast<uint8_t>(Opcode::Message)) {
      deliver(d.message(), block_offset, cb);
    } else if (op == static_cast<uint8_t>(Opcode::Schema)) {
      auto s = d.schema();
      schemas_.try_emplace(s.id, std::move(s));
    } else if (op == static_cast<uint8_t>(Opcode::Channel)) {
      auto c = d.channel();
      channels_.try_emplace(c.id, std::move(c));
    }
    pos += kRecordPrefixSize + len;
  }
}

void Reader::for_each_message(const MessageCallback& cb) {
  for (const auto& b : blocks_) {
    if (b.chunk) {
      visit_records(chunk_records(b.offset, b.length), b.offset, cb);
    } else {
      visit_records(read_at(b.offset, b.length), b.offset, cb);
    }
  }
}

std::map<uint16_t, std::vector<MessageIndexEntry>> Reader::read_message_indexes(
    const ChunkIndex& chunk) {
  std::map<uint16_t, std::vector<MessageIndexEntry>> out;
  for (const auto& [ch, off] : chunk.message_index_offsets) {
    const auto prefix = read_at(off, kRecordPrefixSize);
    if (prefix[0] != static_cast<uint8_t>(Opcode::MessageIndex)) {
      throw FormatError(where(off) + ": expected a MessageIndex record for channel " +
                        std::to_string(ch));
    }
    const auto content = read_at(off + kRecordPrefixSize, le64(prefix.data() + 1));
    FieldDecoder d(content, where(off) + " (MessageIndex)");
    const uint16_t id = d.u16();
    if (id != ch)
      d.fail("channel " + std::to_string(id) + " where the chunk index says " + std::to_string(ch));
    out[ch] = d.message_index_entries();
  }
  return out;
}

MessageView Reader::message_at(std::span<const uint8_t> records, uint64_t offset,
                               const ChunkIndex& chunk) const {
  const std::string w = where(chunk.chunk_start_offset) + ", record at " + std::to_string(offset);
  if (offset > records.size() || records.size() - offset < kRecordPrefixSize ||
      records[offset] != static_cast<uint8_t>(Opcode::Message)) {
    throw FormatError(w + ": message index does not point at a Message record");
  }
  const uint64_t len = le64(records.data() + offset + 1);
  if (len > records.size() - offset - kRecordPrefixSize)
    throw FormatError(w + ": record overruns its chunk");
  return FieldDecoder(records.subspan(offset + kRecordPrefixSize, len), w).message();
}

}  // namespace maglev::mcap
