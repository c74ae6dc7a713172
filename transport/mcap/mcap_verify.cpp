// Reader::verify(): the full integrity check behind `maglev-mcap-info --verify`.
//
// Kept apart from mcap_reader.cpp because it is a consumer of the reader's
// primitives (chunk decompression, message index lookup) rather than part of
// opening a file: it re-reads everything and collects every problem instead of
// stopping at the first, so one run tells the operator all that is wrong.
#include <algorithm>

#include "transport/mcap/mcap_reader.h"
#include "transport/mcap/records.h"

namespace maglev::mcap {

std::vector<std::string> Reader::verify() {
  std::vector<std::string> problems;
  if (recovered_) {
    problems.push_back(path_ + ": no valid footer (file truncated or not closed); " +
                       std::to_string(chunk_indexes_.size()) +
                       " complete chunks recovered by scan");
  }

  std::map<uint16_t, uint64_t> counts;
  uint64_t total = 0;
  for (const auto& b : blocks_) {
    try {
      std::map<uint16_t, uint64_t> in_block;
      auto count = [&](const Channel&, const MessageView& m) { ++in_block[m.channel_id]; };
      if (!b.chunk) {
        visit_records(read_at(b.offset, b.length), b.offset, count);
      } else {
        const ChunkIndex& ci = chunk_indexes_[b.chunk_index];
        const auto records = chunk_records(b.offset, b.length);  // checks the CRC
        visit_records(records, b.offset, count);
        if (!recovered_) {
          // Every message index entry must resolve to its message, and every
          // message must be indexed.
          const auto indexes = read_message_indexes(ci);
          for (const auto& [ch, entries] : indexes) {
            for (const auto& e : entries) {
              const MessageView m = message_at(records, e.offset, ci);
              if (m.channel_id != ch || m.log_time != e.log_time) {
                problems.push_back(where(b.offset) + ": message index entry at chunk offset " +
                                   std::to_string(e.offset) + " does not match its message");
              }
            }
            if (entries.size() != in_block[ch]) {
              problems.push_back(where(b.offset) + ": channel " + std::to_string(ch) + " has " +
                                 std::to_string(in_block[ch]) + " messages but " +
                                 std::to_string(entries.size()) + " index entries");
            }
          }
          for (const auto& [ch, n] : in_block) {
            if (n > 0 && !indexes.contains(ch)) {
              problems.push_back(where(b.offset) + ": channel " + std::to_string(ch) +
                                 " has no message index");
            }
          }
        }
      }
      for (const auto& [ch, n] : in_block) {
        counts[ch] += n;
        total += n;
      }
    } catch (const std::exception& e) {
      problems.push_back(e.what());
    }
  }

  if (!recovered_) {
    if (total != statistics_.message_count) {
      problems.push_back(path_ + ": statistics say " + std::to_string(statistics_.message_count) +
                         " messages, the chunks hold " + std::to_string(total));
    }
    for (const auto& [ch, n] : statistics_.channel_message_counts) {
      const auto it = counts.find(ch);
      const uint64_t found = it == counts.end() ? 0 : it->second;
      if (found != n) {
        problems.push_back(path_ + ": statistics say channel " + std::to_string(ch) + " has " +
                           std::to_string(n) + " messages, found " + std::to_string(found));
      }
    }
  }

  try {
    if (data_end_offset_ && data_section_crc_ != 0) {
      // The data-section CRC covers everything from the leading magic up to DataEnd.
      detail::Crc32 crc;
      constexpr uint64_t kBlock = 4u << 20;
      for (uint64_t pos = 0; pos < *data_end_offset_; pos += kBlock) {
        crc.update(read_at(pos, std::min(kBlock, *data_end_offset_ - pos)));
      }
      if (crc.value() != data_section_crc_) {
        problems.push_back(where(*data_end_offset_) + ": data section CRC mismatch (stored " +
                           detail::hex(data_section_crc_) + ", computed " +
                           detail::hex(crc.value()) + ")");
      }
    }
    for (const auto& a : attachment_indexes_) {
      const auto rec = read_at(a.offset, a.length);
      if (rec.size() < kRecordPrefixSize + 4 ||
          rec[0] != static_cast<uint8_t>(Opcode::Attachment)) {
        problems.push_back(where(a.offset) + ": attachment index does not point at an Attachment");
        continue;
      }
      const auto body = std::span<const uint8_t>(rec).subspan(kRecordPrefixSize);
      const auto stored = detail::FieldDecoder(body.last(4), where(a.offset)).u32();
      const uint32_t computed = detail::crc32(body.first(body.size() - 4));
      if (stored != 0 && stored != computed) {
        problems.push_back(where(a.offset) + ": attachment '" + a.name + "' CRC mismatch");
      }
    }
  } catch (const std::exception& e) {
    problems.push_back(e.what());
  }
  return problems;
}

}  // namespace maglev::mcap
