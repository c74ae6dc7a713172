// maglev-review recover: a valid, indexed MCAP file from whatever a crashed recorder left.
#pragma once

#include <cstdint>
#include <string>

namespace maglev::review {

/// What recover_recording() found and wrote.
struct RecoveryReport {
  bool had_footer = false;  // the input was complete: it is copied as is, re-indexed
  std::uint64_t input_bytes = 0;
  std::uint64_t messages = 0;
  std::uint64_t channels = 0;
  std::uint64_t metadata_records = 0;
  std::uint64_t attachments_skipped = 0;  // our recorder writes none; others' are not copied
  std::uint64_t first_log_time_ns = 0;
  std::uint64_t last_log_time_ns = 0;
};

/// Reads `input` (by its summary if it has a valid footer, else by a scan that keeps every
/// complete record and chunk) and writes every schema, channel, metadata record and message it
/// holds to `output` as a complete MCAP file (summary, indexes, footer), plus a "recovery"
/// metadata record naming the source and what was found. Throws std::runtime_error (naming the
/// file) on I/O errors, an unreadable input, or `output` being the input itself.
RecoveryReport recover_recording(const std::string& input, const std::string& output);

}  // namespace maglev::review
