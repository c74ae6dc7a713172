// Implementation of the shared MCAP record layer; see records.h.
#include "transport/mcap/records.h"

#include <zstd.h>

#include <cstdio>
#include <limits>

namespace maglev::mcap::detail {

namespace {

// Tables for the reflected polynomial 0xEDB88320, built once at compile time: table 0 is the
// classic byte-at-a-time table, table k advances a byte that is k bytes further back, so eight
// bytes are folded in per step ("slicing by 8"). A recording at 10 kHz checksums every chunk
// twice (its records, then the data section), several MB/s: a byte at a time cost ~8 % of the
// recorder's CPU.
using CrcTables = std::array<std::array<uint32_t, 256>, 8>;
constexpr CrcTables make_crc_tables() {
  CrcTables t{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? (0xEDB88320u ^ (c >> 1)) : (c >> 1);
    t[0][i] = c;
  }
  for (uint32_t i = 0; i < 256; ++i) {
    for (int k = 1; k < 8; ++k) t[k][i] = (t[k - 1][i] >> 8) ^ t[0][t[k - 1][i] & 0xFFu];
  }
  return t;
}
constexpr CrcTables kCrc = make_crc_tables();

}  // namespace

void Crc32::update(std::span<const uint8_t> bytes) {
  uint32_t c = state_;
  const uint8_t* p = bytes.data();
  std::size_t n = bytes.size();
  for (; n >= 8; p += 8, n -= 8) {
    // Little-endian assembly by shifts: the same on any host byte order.
    const uint32_t lo =
        c ^ (uint32_t{p[0]} | uint32_t{p[1]} << 8 | uint32_t{p[2]} << 16 | uint32_t{p[3]} << 24);
    c = kCrc[7][lo & 0xFFu] ^ kCrc[6][(lo >> 8) & 0xFFu] ^ kCrc[5][(lo >> 16) & 0xFFu] ^
        kCrc[4][lo >> 24] ^ kCrc[3][p[4]] ^ kCrc[2][p[5]] ^ kCrc[1][p[6]] ^ kCrc[0][p[7]];
  }
  for (; n > 0; ++p, --n) c = kCrc[0][(c ^ *p) & 0xFFu] ^ (c >> 8);
  state_ = c;
}

uint32_t crc32(std::span<const uint8_t> bytes) {
  Crc32 c;
  c.update(bytes);
  return c.value();
}

std::string hex(uint64_t v) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "0x%08llx", static_cast<unsigned long long>(v));
  return buf;
}

// ---------------------------------------------------------------- encoding

void RecordEncoder::le(uint64_t v, int n) {
  for (int i = 0; i < n; ++i) out_.push_back(static_cast<uint8_t>(v >> (8 * i)));
}

void RecordEncoder::begin(Opcode op) {
  record_start_ = out_.size();
  u8(static_cast<uint8_t>(op));
  u64(0);  // patched by end()
}

void RecordEncoder::end() {
  const uint64_t len = out_.size() - record_start_ - kRecordPrefixSize;
  for (int i = 0; i < 8; ++i) out_[record_start_ + 1 + i] = static_cast<uint8_t>(len >> (8 * i));
}

void RecordEncoder::str(std::string_view s) {
  u32(static_cast<uint32_t>(s.size()));
  out_.insert(out_.end(), s.begin(), s.end());
}

void RecordEncoder::bytes32(std::span<const uint8_t> b) {
  u32(static_cast<uint32_t>(b.size()));
  raw(b);
}

void RecordEncoder::bytes64(std::span<const uint8_t> b) {
  u64(b.size());
  raw(b);
}

void RecordEncoder::raw(std::span<const uint8_t> b) { out_.insert(out_.end(), b.begin(), b.end()); }

void RecordEncoder::string_map(const KeyValueMap& m) {
  // A map is prefixed by its byte length, which we only know afterwards.
  const size_t at = out_.size();
  u32(0);
  for (const auto& [k, v] : m) {
    str(k);
    str(v);
  }
  const auto len = static_cast<uint32_t>(out_.size() - at - 4);
  for (int i = 0; i < 4; ++i) out_[at + i] = static_cast<uint8_t>(len >> (8 * i));
}

void RecordEncoder::header(const Header& h) {
  begin(Opcode::Header);
  str(h.profile);
  str(h.library);
  end();
}

void RecordEncoder::schema(const Schema& s) {
  begin(Opcode::Schema);
  u16(s.id);
  str(s.name);
  str(s.encoding);
  bytes32(s.data);
  end();
}

void RecordEncoder::channel(const Channel& c) {
  begin(Opcode::Channel);
  u16(c.id);
  u16(c.schema_id);
  str(c.topic);
  str(c.message_encoding);
  string_map(c.metadata);
  end();
}

void RecordEncoder::message(const MessageView& m) {
  begin(Opcode::Message);
  u16(m.channel_id);
  u32(m.sequence);
  u64(m.log_time);
  u64(m.publish_time);
  raw(m.data);
  end();
}

void RecordEncoder::message_index(uint16_t channel_id, std::span<const MessageIndexEntry> entries) {
  begin(Opcode::MessageIndex);
  u16(channel_id);
  u32(static_cast<uint32_t>(entries.size() * 16));
  for (const auto& e : entries) {
    u64(e.log_time);
    u64(e.offset);
  }
  end();
}

void RecordEncoder::chunk_index(const ChunkIndex& c) {
  begin(Opcode::ChunkIndex);
  u64(c.message_start_time);
  u64(c.message_end_time);
  u64(c.chunk_start_offset);
  u64(c.chunk_length);
  u32(static_cast<uint32_t>(c.message_index_offsets.size() * 10));
  for (const auto& [ch, off] : c.message_index_offsets) {
    u16(ch);
    u64(off);
  }
  u64(c.message_index_length);
  str(c.compression);
  u64(c.compressed_size);
  u64(c.uncompressed_size);
  end();
}

void RecordEncoder::statistics(const Statistics& s) {
  begin(Opcode::Statistics);
  u64(s.message_count);
  u16(s.schema_count);
  u32(s.channel_count);
  u32(s.attachment_count);
  u32(s.metadata_count);
  u32(s.chunk_count);
  u64(s.message_start_time);
  u64(s.message_end_time);
  u32(static_cast<uint32_t>(s.channel_message_counts.size() * 10));
  for (const auto& [ch, n] : s.channel_message_counts) {
    u16(ch);
    u64(n);
  }
  end();
}

void RecordEncoder::metadata(std::string_view name, const KeyValueMap& m) {
  begin(Opcode::Metadata);
  str(name);
  string_map(m);
  end();
}

void RecordEncoder::metadata_index(const MetadataIndex& m) {
  begin(Opcode::MetadataIndex);
  u64(m.offset);
  u64(m.length);
  str(m.name);
  end();
}

void RecordEncoder::attachment_index(const AttachmentIndex& a) {
  begin(Opcode::AttachmentIndex);
  u64(a.offset);
  u64(a.length);
  u64(a.log_time);
  u64(a.create_time);
  u64(a.data_size);
  str(a.name);
  str(a.media_type);
  end();
}

void RecordEncoder::summary_offset(Opcode group, uint64_t start, uint64_t length) {
  begin(Opcode::SummaryOffset);
  u8(static_cast<uint8_t>(group));
  u64(start);
  u64(length);
  end();
}

void RecordEncoder::data_end(uint32_t data_section_crc) {
  begin(Opcode::DataEnd);
  u32(data_section_crc);
  end();
}

// ---------------------------------------------------------------- decoding

void FieldDecoder::fail(std::string_view what) const {
  throw FormatError(where_ + ": " + std::string(what));
}

std::span<const uint8_t> FieldDecoder::take(uint64_t n) {
  if (n > remaining()) {
    fail("field of " + std::to_string(n) + " bytes overruns the record (" +
         std::to_string(remaining()) + " bytes left)");
  }
  auto s = data_.subspan(pos_, static_cast<size_t>(n));
  pos_ += static_cast<size_t>(n);
  return s;
}

uint8_t FieldDecoder::u8() { return take(1)[0]; }

uint16_t FieldDecoder::u16() {
  auto b = take(2);
  return static_cast<uint16_t>(b[0] | (b[1] << 8));
}

uint32_t FieldDecoder::u32() {
  auto b = take(4);
  uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | b[i];
  return v;
}

uint64_t FieldDecoder::u64() {
  auto b = take(8);
  uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | b[i];
  return v;
}

std::string FieldDecoder::str() {
  auto b = take(u32());
  return {b.begin(), b.end()};
}

std::span<const uint8_t> FieldDecoder::bytes32() { return take(u32()); }
std::span<const uint8_t> FieldDecoder::bytes64() { return take(u64()); }
std::span<const uint8_t> FieldDecoder::rest() { return take(remaining()); }

KeyValueMap FieldDecoder::string_map() {
  FieldDecoder inner(take(u32()), where_);
  KeyValueMap m;
  while (inner.remaining() > 0) {
    std::string k = inner.str();
    m[std::move(k)] = inner.str();
  }
  return m;
}

Header FieldDecoder::header() {
  Header h;
  h.profile = str();
  h.library = str();
  return h;
}

Schema FieldDecoder::schema() {
  Schema s;
  s.id = u16();
  s.name = str();
  s.encoding = str();
  auto d = bytes32();
  s.data.assign(d.begin(), d.end());
  return s;
}

Channel FieldDecoder::channel() {
  Channel c;
  c.id = u16();
  c.schema_id = u16();
  c.topic = str();
  c.message_encoding = str();
  c.metadata = string_map();
  return c;
}

MessageView FieldDecoder::message() {
  MessageView m;
  m.channel_id = u16();
  m.sequence = u32();
  m.log_time = u64();
  m.publish_time = u64();
  m.data = rest();
  return m;
}

std::vector<MessageIndexEntry> FieldDecoder::message_index_entries() {
  FieldDecoder inner(take(u32()), where_);
  std::vector<MessageIndexEntry> v;
  while (inner.remaining() > 0) {
    MessageIndexEntry e;
    e.log_time = inner.u64();
    e.offset = inner.u64();
    v.push_back(e);
  }
  return v;
}

ChunkIndex FieldDecoder::chunk_index() {
  ChunkIndex c;
  c.message_start_time = u64();
  c.message_end_time = u64();
  c.chunk_start_offset = u64();
  c.chunk_length = u64();
  FieldDecoder offsets(take(u32()), where_);
  while (offsets.remaining() > 0) {
    const uint16_t ch = offsets.u16();
    c.message_index_offsets[ch] = offsets.u64();
  }
  c.message_index_length = u64();
  c.compression = str();
  c.compressed_size = u64();
  c.uncompressed_size = u64();
  return c;
}

Statistics FieldDecoder::statistics() {
  Statistics s;
  s.message_count = u64();
  s.schema_count = u16();
  s.channel_count = u32();
  s.attachment_count = u32();
  s.metadata_count = u32();
  s.chunk_count = u32();
  s.message_start_time = u64();
  s.message_end_time = u64();
  FieldDecoder counts(take(u32()), where_);
  while (counts.remaining() > 0) {
    const uint16_t ch = counts.u16();
    s.channel_message_counts[ch] = counts.u64();
  }
  return s;
}

Metadata FieldDecoder::metadata() {
  Metadata m;
  m.name = str();
  m.metadata = string_map();
  return m;
}

MetadataIndex FieldDecoder::metadata_index() {
  MetadataIndex m;
  m.offset = u64();
  m.length = u64();
  m.name = str();
  return m;
}

AttachmentIndex FieldDecoder::attachment_index() {
  AttachmentIndex a;
  a.offset = u64();
  a.length = u64();
  a.log_time = u64();
  a.create_time = u64();
  a.data_size = u64();
  a.name = str();
  a.media_type = str();
  return a;
}

ChunkHeader decode_chunk(FieldDecoder& d) {
  ChunkHeader c;
  c.message_start_time = d.u64();
  c.message_end_time = d.u64();
  c.uncompressed_size = d.u64();
  c.uncompressed_crc = d.u32();
  c.compression = d.str();
  c.records = d.bytes64();
  return c;
}

// ---------------------------------------------------------------- zstd

std::vector<uint8_t> zstd_compress(std::span<const uint8_t> in, int level) {
  ZstdCompressor compressor;
  std::vector<uint8_t> out;
  compressor.compress(in, level, out);
  return out;
}

ZstdCompressor::ZstdCompressor() : context_(ZSTD_createCCtx()) {
  if (context_ == nullptr) throw std::runtime_error("mcap: cannot create a zstd context");
}

ZstdCompressor::~ZstdCompressor() { ZSTD_freeCCtx(static_cast<ZSTD_CCtx*>(context_)); }

void ZstdCompressor::compress(std::span<const uint8_t> in, int level, std::vector<uint8_t>& out) {
  // resize() only writes the bytes it adds: a buffer kept at its high-water mark costs nothing
  // per chunk, where a fresh one cost a zero-fill, an mmap and page faults every time.
  const std::size_t bound = ZSTD_compressBound(in.size());
  if (out.size() < bound) out.resize(bound);
  const size_t n = ZSTD_compressCCtx(static_cast<ZSTD_CCtx*>(context_), out.data(), out.size(),
                                     in.data(), in.size(), level);
  if (ZSTD_isError(n)) {
    throw std::runtime_error(std::string("mcap: zstd compression failed: ") + ZSTD_getErrorName(n));
  }
  out.resize(n);
}

std::vector<uint8_t> zstd_decompress(std::span<const uint8_t> in, uint64_t size,
                                     const std::string& where) {
  // The size comes from the chunk header, i.e. from the file: trust it only as far as the
  // compressed bytes could back it, before allocating it. No zstd block is shorter than 4 bytes
  // (3-byte header, 1 byte of content) or yields more than 128 KiB, so no valid frame expands
  // more than 32768-fold; a few corrupt bytes claiming terabytes are refused here (fuzzing found
  // them turning into an uncaught std::bad_alloc).
  constexpr uint64_t kMaxZstdExpansion = (uint64_t{128} << 10) / 4;
  if (size > std::numeric_limits<size_t>::max() / 2 || size / kMaxZstdExpansion > in.size()) {
    throw FormatError(where + ": implausible uncompressed size " + std::to_string(size) + " for " +
                      std::to_string(in.size()) + " compressed bytes");
  }
  std::vector<uint8_t> out(static_cast<size_t>(size));
  const size_t n = ZSTD_decompress(out.data(), out.size(), in.data(), in.size());
  if (ZSTD_isError(n)) {
    throw FormatError(where + ": zstd decompression failed: " + ZSTD_getErrorName(n));
  }
  if (n != size) {
    throw FormatError(where + ": zstd output is " + std::to_string(n) + " bytes, chunk says " +
                      std::to_string(size));
  }
  return out;
}

}  // namespace maglev::mcap::detail
