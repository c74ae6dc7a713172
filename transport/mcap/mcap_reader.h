// MCAP reader for maglev-hil recordings, for tests and the review tool.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "transport/mcap/mcap_types.h"

namespace maglev::mcap {

/// Reads an MCAP file (spec version 0). open() checks both magics and, when
/// the file has a valid Footer, loads the Summary (schemas, channels,
/// statistics, chunk/metadata/attachment indexes) and verifies its CRC; the
/// data section is then read on demand through the chunk indexes, so opening
/// a long recording is cheap. A file without a valid Footer — what a crashed
/// recorder leaves behind — is read by a linear scan of the data section that
/// keeps every complete record and chunk and stops cleanly at the first
/// incomplete one; recovered() reports that path and the statistics are then
/// rebuilt from what was found. Only zstd and uncompressed chunks are
/// supported; messages outside chunks (which our Writer never produces) are
/// only seen when the file is read by scan, as the indexes do not cover them. Errors throw
/// FormatError (or std::runtime_error for I/O) with the file name and byte offset. Not thread-safe:
/// one Reader per thread.
class Reader {
 public:
  using MessageCallback = std::function<void(const Channel&, const MessageView&)>;

  Reader() = default;
  explicit Reader(const std::string& path) { open(path); }
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  void open(const std::string& path);
  void close();

  /// True if the file had no valid footer and was read by linear scan.
  bool recovered() const { return recovered_; }
  const std::string& path() const { return path_; }
  uint64_t file_size() const { return size_; }

  const Header& header() const { return header_; }
  const std::map<uint16_t, Schema>& schemas() const { return schemas_; }
  const std::map<uint16_t, Channel>& channels() const { return channels_; }
  const Statistics& statistics() const { return statistics_; }
  const std::vector<Metadata>& metadata() const { return metadata_; }
  /// From the summary, or synthesised by the scan of a recovered file.
  const std::vector<ChunkIndex>& chunk_indexes() const { return chunk_indexes_; }
  const std::vector<AttachmentIndex>& attachment_indexes() const { return attachment_indexes_; }

  /// Calls `cb` for every message in file order. Decompresses chunks and
  /// verifies their CRC (FormatError naming the chunk offset on mismatch).
  void for_each_message(const MessageCallback& cb);

  /// The chunk's records, decompressed and CRC-checked.
  std::vector<uint8_t> read_chunk(const ChunkIndex& chunk);
  /// The MessageIndex records that follow a chunk, by channel id.
  std::map<uint16_t, std::vector<MessageIndexEntry>> read_message_indexes(const ChunkIndex& chunk);
  /// Parses the Message record at `offset` within a chunk's records.
  MessageView message_at(std::span<const uint8_t> chunk_records, uint64_t offset,
                         const ChunkIndex& chunk) const;

  /// Full integrity check (every chunk CRC, message indexes, data-section and
  /// attachment CRCs, statistics). Returns the problems found; empty = sound.
  std::vector<std::string> verify();

 private:
  struct Block {  // a unit of the data section that holds messages
    uint64_t offset = 0;
    uint64_t length = 0;
    bool chunk = true;  // false: a top-level Message record (unchunked files)
    size_t chunk_index = 0;
  };

  void open_file(const std::string& path);
  std::vector<uint8_t> read_at(uint64_t offset, uint64_t length) const;
  std::string where(uint64_t offset) const;
  bool try_load_summary();
  void scan_data_section(uint64_t from);
  void read_metadata_records();
  void visit_records(std::span<const uint8_t> records, uint64_t chunk_offset,
                     const MessageCallback& cb);
  std::vector<uint8_t> chunk_records(uint64_t offset, uint64_t length);
  void deliver(const MessageView& m, uint64_t offset, const MessageCallback& cb);

  std::string path_;
  int fd_ = -1;
  uint64_t size_ = 0;
  uint64_t data_start_ = 0;  // first byte after magic + Header
  bool recovered_ = false;
  std::optional<uint64_t> data_end_offset_;  // DataEnd record, when known
  uint32_t data_section_crc_ = 0;

  Header header_;
  std::map<uint16_t, Schema> schemas_;
  std::map<uint16_t, Channel> channels_;
  Statistics statistics_;
  std::vector<Metadata> metadata_;
  std::vector<MetadataIndex> metadata_indexes_;
  std::vector<ChunkIndex> chunk_indexes_;
  std::vector<AttachmentIndex> attachment_indexes_;
  std::vector<Block> blocks_;
};

}  // namespace maglev::mcap
