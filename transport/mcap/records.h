// Internal: little-endian encoding and decoding of MCAP records.
//
// The writer and the reader share this one serialisation layer so that the
// field layouts of the spec live in exactly one place. RecordEncoder appends
// records to a byte buffer (length prefixes are patched when a record ends, so
// callers never compute sizes by hand). FieldDecoder walks one record's content
// with bounds checks; every overrun becomes a FormatError naming the record's
// file offset, because a truncated or corrupted recording must fail loudly and
// precisely rather than read garbage. Not part of the public API.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "transport/mcap/mcap_types.h"

namespace maglev::mcap::detail {

/// CRC-32 (IEEE 802.3, reflected, as zlib) with incremental updates, as the
/// spec requires for chunk, data-section, attachment and summary checksums.
class Crc32 {
 public:
  void update(std::span<const uint8_t> bytes);
  uint32_t value() const { return ~state_; }

 private:
  uint32_t state_ = 0xFFFFFFFFu;
};

uint32_t crc32(std::span<const uint8_t> bytes);

/// Appends records to `out`. Nesting is not supported (MCAP has none: a chunk
/// stores its records as one opaque byte field).
class RecordEncoder {
 public:
  explicit RecordEncoder(std::vector<uint8_t>& out) : out_(out) {}

  void begin(Opcode op);
  void end();  // patches the length of the record opened by begin()

  void u8(uint8_t v) { out_.push_back(v); }
  void u16(uint16_t v) { le(v, 2); }
  void u32(uint32_t v) { le(v, 4); }
  void u64(uint64_t v) { le(v, 8); }
  void str(std::string_view s);
  void bytes32(std::span<const uint8_t> b);  // uint32 length + bytes
  void bytes64(std::span<const uint8_t> b);  // uint64 length + bytes
  void raw(std::span<const uint8_t> b);
  void string_map(const KeyValueMap& m);

  // Whole records, fields in spec order.
  void header(const Header& h);
  void schema(const Schema& s);
  void channel(const Channel& c);
  void message(const MessageView& m);
  void message_index(uint16_t channel_id, std::span<const MessageIndexEntry> entries);
  void chunk_index(const ChunkIndex& c);
  void statistics(const Statistics& s);
  void metadata(std::string_view name, const KeyValueMap& m);
  void metadata_index(const MetadataIndex& m);
  void attachment_index(const AttachmentIndex& a);
  void summary_offset(Opcode group, uint64_t start, uint64_t length);
  void data_end(uint32_t data_section_crc);

 private:
  void le(uint64_t v, int n);
  std::vector<uint8_t>& out_;
  size_t record_start_ = 0;
};

/// Reads the fields of one record's content. `where` (file name and record
/// offset) prefixes every error message.
class FieldDecoder {
 public:
  FieldDecoder(std::span<const uint8_t> content, std::string where)
      : data_(content), where_(std::move(where)) {}

  uint8_t u8();
  uint16_t u16();
  uint32_t u32();
  uint64_t u64();
  std::string str();
  std::span<const uint8_t> bytes32();
  std::span<const uint8_t> bytes64();
  std::span<const uint8_t> rest();  // remaining bytes (Message data)
  KeyValueMap string_map();
  size_t remaining() const { return data_.size() - pos_; }
  [[noreturn]] void fail(std::string_view what) const;

  Header header();
  Schema schema();
  Channel channel();
  MessageView message();                                   // data span points into the content
  std::vector<MessageIndexEntry> message_index_entries();  // after the channel id
  ChunkIndex chunk_index();
  Statistics statistics();
  Metadata metadata();
  MetadataIndex metadata_index();
  AttachmentIndex attachment_index();

 private:
  std::span<const uint8_t> take(uint64_t n);
  std::span<const uint8_t> data_;
  size_t pos_ = 0;
  std::string where_;
};

/// The fixed part of a Chunk record, followed by its (possibly compressed)
/// records field.
struct ChunkHeader {
  uint64_t message_start_time = 0;
  uint64_t message_end_time = 0;
  uint64_t uncompressed_size = 0;
  uint32_t uncompressed_crc = 0;
  std::string compression;
  std::span<const uint8_t> records;
};
ChunkHeader decode_chunk(FieldDecoder& d);

/// Compresses/decompresses a chunk's records with zstd. Errors name `where`.
std::vector<uint8_t> zstd_compress(std::span<const uint8_t> in, int level);

/// zstd compression with one context kept for every chunk of a file: ZSTD_compress() makes and
/// frees a context (about a megabyte of tables at level 3) per call, which at a chunk every
/// 50 ms was most of the recorder's page faults. `out` is reused too (its capacity is kept).
class ZstdCompressor {
 public:
  ZstdCompressor();
  ~ZstdCompressor();
  ZstdCompressor(const ZstdCompressor&) = delete;
  ZstdCompressor& operator=(const ZstdCompressor&) = delete;
  /// `out` receives the compressed bytes (resized to their count).
  void compress(std::span<const uint8_t> in, int level, std::vector<uint8_t>& out);

 private:
  void* context_;  // ZSTD_CCtx, kept out of this header
};
std::vector<uint8_t> zstd_decompress(std::span<const uint8_t> in, uint64_t size,
                                     const std::string& where);

std::string hex(uint64_t v);  // "0x1a2b", for offsets and CRCs in messages

}  // namespace maglev::mcap::detail
