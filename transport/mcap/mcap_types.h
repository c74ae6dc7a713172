// MCAP record types shared by the writer, the reader and the tools.
//
// These structs mirror the records of the MCAP format, spec version 0
// (https://mcap.dev/spec). They are plain values on purpose: the writer fills
// them while recording, the reader hands them out after parsing, and neither
// side needs more than aggregate initialisation. Times are nanoseconds since
// an epoch chosen by the producer (the recorder uses the Unix epoch).
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace maglev::mcap {

/// The 8 bytes that open and close every MCAP file: "\x89MCAP0\r\n".
inline constexpr std::array<uint8_t, 8> kMagic = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

/// Record opcodes defined by the spec (0x00 and 0x80..0xFF are reserved or
/// user-defined; readers skip opcodes they do not know).
enum class Opcode : uint8_t {
  Header = 0x01,
  Footer = 0x02,
  Schema = 0x03,
  Channel = 0x04,
  Message = 0x05,
  Chunk = 0x06,
  MessageIndex = 0x07,
  ChunkIndex = 0x08,
  Attachment = 0x09,
  AttachmentIndex = 0x0A,
  Statistics = 0x0B,
  Metadata = 0x0C,
  MetadataIndex = 0x0D,
  SummaryOffset = 0x0E,
  DataEnd = 0x0F,
};

/// Every record starts with opcode (1 byte) + content length (uint64).
inline constexpr uint64_t kRecordPrefixSize = 9;

using KeyValueMap = std::map<std::string, std::string>;

/// Thrown by the reader for malformed or corrupted files. The message names
/// the file and the byte offset of the offending record.
class FormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Header {
  std::string profile;
  std::string library;
};

struct Schema {
  uint16_t id = 0;            // 0 is reserved for "no schema"
  std::string name;           // e.g. "maglev::msg::PlantSample"
  std::string encoding;       // e.g. "omgidl"
  std::vector<uint8_t> data;  // e.g. the IDL text
};

struct Channel {
  uint16_t id = 0;
  uint16_t schema_id = 0;
  std::string topic;
  std::string message_encoding;  // e.g. "cdr"
  KeyValueMap metadata;
};

/// A message as handed to Reader callbacks. `data` points into a buffer owned
/// by the reader and is only valid during the callback.
struct MessageView {
  uint16_t channel_id = 0;
  uint32_t sequence = 0;
  uint64_t log_time = 0;
  uint64_t publish_time = 0;
  std::span<const uint8_t> data;
};

struct Metadata {
  std::string name;
  KeyValueMap metadata;
};

struct Statistics {
  uint64_t message_count = 0;
  uint16_t schema_count = 0;
  uint32_t channel_count = 0;
  uint32_t attachment_count = 0;
  uint32_t metadata_count = 0;
  uint32_t chunk_count = 0;
  uint64_t message_start_time = 0;
  uint64_t message_end_time = 0;
  std::map<uint16_t, uint64_t> channel_message_counts;
};

struct ChunkIndex {
  uint64_t message_start_time = 0;
  uint64_t message_end_time = 0;
  uint64_t chunk_start_offset = 0;                     // file offset of the Chunk record's opcode
  uint64_t chunk_length = 0;                           // whole record, prefix included
  std::map<uint16_t, uint64_t> message_index_offsets;  // channel -> file offset
  uint64_t message_index_length = 0;                   // all MessageIndex records after the chunk
  std::string compression;                             // "zstd" or "" (none)
  uint64_t compressed_size = 0;                        // size of the chunk's records field
  uint64_t uncompressed_size = 0;
};

struct MetadataIndex {
  uint64_t offset = 0;  // file offset of the Metadata record
  uint64_t length = 0;  // whole record, prefix included
  std::string name;
};

struct AttachmentIndex {
  uint64_t offset = 0;
  uint64_t length = 0;
  uint64_t log_time = 0;
  uint64_t create_time = 0;
  uint64_t data_size = 0;
  std::string name;
  std::string media_type;
};

/// One entry of a MessageIndex record: a message's log time and its offset
/// relative to the start of the chunk's uncompressed records.
struct MessageIndexEntry {
  uint64_t log_time = 0;
  uint64_t offset = 0;
};

}  // namespace maglev::mcap
