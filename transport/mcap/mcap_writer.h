// MCAP writer for maglev-hil recordings.
#pragma once

#include <cstdint>
#include <cstdio>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "transport/mcap/mcap_types.h"
#include "transport/mcap/records.h"

namespace maglev::mcap {

struct WriterOptions {
  /// A chunk is closed once its uncompressed records exceed this many bytes.
  /// Bigger chunks compress better; smaller ones lose less on a crash.
  uint64_t chunk_size = 1u << 20;
  /// "zstd" or "" (no compression).
  std::string compression = "zstd";
  /// zstd level (1..19); 3 is zstd's own default and keeps up with the rig.
  int compression_level = 3;
  /// A chunk is also closed (and flushed to the OS) once its first message is this old in
  /// wall-clock time [ns]: at most this much is lost when the writing process dies. 0: no bound.
  /// Checked on every write_message() and by flush_if_due(), which a writer calls when idle.
  uint64_t chunk_max_age_ns = 0;
};

/// Writes an indexed MCAP file (spec version 0): magic, Header, a data section
/// of Schema/Channel/Metadata/Attachment records and Chunks (each followed by
/// its MessageIndex records), DataEnd with the data-section CRC, a Summary
/// section (schemas, channels, statistics, chunk/metadata/attachment indexes),
/// Summary Offsets and a Footer. Messages are buffered in memory into the
/// current chunk; each completed chunk is written and flushed to the OS at
/// once, so a crashed process leaves a file whose complete chunks can be
/// recovered by Reader (the summary, written by close(), is what a crash
/// loses). The summary's ChunkIndex records, one per chunk, are spilled as they
/// are made to an unlinked file next to the recording and copied into the
/// summary by close(), so the writer's memory does not grow with the recording
/// (a 30-minute recording at 10 kHz has ~30,000 chunks). Schemas and channels are written to the
/// data section when added, i.e. before any message that uses them, and repeated in the summary.
/// Errors throw std::runtime_error naming the file. Not thread-safe: one
/// thread (the recorder's) owns a Writer; callers must serialise access.
class Writer {
 public:
  explicit Writer(WriterOptions options = {});
  ~Writer();  // closes if still open; errors are swallowed (destructors must not throw)
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// "maglev-hil <project version>", the default Header library string.
  static std::string default_library();

  /// Creates/truncates `path` and writes magic + Header.
  void open(const std::string& path, std::string_view profile = "",
            std::string_view library = default_library());

  /// Returns the new schema id (>= 1; 0 means "no schema" in MCAP).
  uint16_t add_schema(std::string_view name, std::string_view encoding,
                      std::span<const uint8_t> data);
  uint16_t add_schema(std::string_view name, std::string_view encoding, std::string_view text);

  /// `schema_id` must come from add_schema() or be 0 (schemaless channel).
  uint16_t add_channel(std::string_view topic, std::string_view message_encoding,
                       uint16_t schema_id, const KeyValueMap& metadata = {});

  void write_message(uint16_t channel_id, uint32_t sequence, uint64_t log_time_ns,
                     uint64_t publish_time_ns, std::span<const uint8_t> data);

  /// Metadata records (rig, parameters, software version, operator notes) go
  /// to the data section immediately and are flushed, so they survive a crash.
  void write_metadata(std::string_view name, const KeyValueMap& metadata);

  void write_attachment(std::string_view name, std::string_view media_type,
                        std::span<const uint8_t> data, uint64_t log_time_ns = 0,
                        uint64_t create_time_ns = 0);

  /// Closes the current chunk (if any) and flushes everything to the OS.
  void flush();

  /// flush() if the current chunk is older than chunk_max_age_ns; returns whether it did.
  bool flush_if_due();

  /// Writes the last chunk, DataEnd, Summary, Summary Offsets, Footer, magic.
  void close();

  bool is_open() const { return file_ != nullptr; }
  const std::string& path() const { return path_; }

  // Progress counters.
  uint64_t bytes_written() const { return offset_; }
  uint64_t message_count() const { return stats_.message_count; }
  uint64_t chunk_count() const { return chunk_count_; }

 private:
  void require_open(const char* what) const;
  void write_out(std::span<const uint8_t> bytes);  // to file; updates offset and CRC
  void flush_file();
  void close_chunk();
  [[noreturn]] void fail(const std::string& what) const;  // with errno text
  void discard();                                         // fclose without writing, for error paths
  void reset();
  void finish();  // the body of close()
  void open_chunk_index_spill();
  void close_chunk_index_spill();

  WriterOptions options_;
  std::string path_;
  std::FILE* file_ = nullptr;
  uint64_t offset_ = 0;  // bytes written to the file so far
  detail::Crc32 data_crc_{};

  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::FILE* chunk_index_spill_ = nullptr;  // encoded ChunkIndex records, unlinked
  uint64_t chunk_count_ = 0;
  std::vector<MetadataIndex> metadata_indexes_;
  std::vector<AttachmentIndex> attachment_indexes_;
  Statistics stats_;

  // The chunk being filled.
  std::vector<uint8_t> chunk_records_;
  std::map<uint16_t, std::vector<MessageIndexEntry>> chunk_message_index_;
  uint64_t chunk_start_time_ = 0;
  uint64_t chunk_end_time_ = 0;
  int64_t chunk_opened_wall_ns_ = 0;  // CLOCK_MONOTONIC at the chunk's first message
  // Kept across chunks (see close_chunk).
  std::unique_ptr<detail::ZstdCompressor> compressor_;
  std::vector<uint8_t> compressed_;
  std::vector<uint8_t> chunk_out_;
};

}  // namespace maglev::mcap
