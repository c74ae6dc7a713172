// maglev-mcap-info: summarises an MCAP recording and optionally verifies it.
//
// Usage: maglev-mcap-info [--verify] FILE...
// Prints the header, message count and time span, per-channel topic, schema
// and message count, chunk count and compression, metadata and attachment
// names. --verify additionally decompresses every chunk and checks all CRCs
// and indexes. Exit status: 0 all good, 1 a problem was found (including a
// truncated file), 2 usage error or a file that cannot be read at all.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <exception>
#include <map>
#include <string>
#include <vector>

#include "transport/mcap/mcap_reader.h"

namespace {

std::string format_time(uint64_t ns) {
  const std::time_t secs = static_cast<std::time_t>(ns / 1000000000u);
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  char out[96];
  std::snprintf(out, sizeof out, "%s.%09lluZ", buf,
                static_cast<unsigned long long>(ns % 1000000000u));
  return out;
}

int info(const std::string& path, bool verify) {
  maglev::mcap::Reader r(path);
  const auto& st = r.statistics();
  std::printf("file:        %s (%llu bytes)\n", path.c_str(),
              static_cast<unsigned long long>(r.file_size()));
  std::printf("profile:     '%s'\nlibrary:     '%s'\n", r.header().profile.c_str(),
              r.header().library.c_str());
  if (r.recovered())
    std::printf("WARNING:     no valid footer (truncated or not closed); read by linear scan\n");
  std::printf("messages:    %llu\n", static_cast<unsigned long long>(st.message_count));
  if (st.message_count > 0) {
    const double span = static_cast<double>(st.message_end_time - st.message_start_time) * 1e-9;
    std::printf("time span:   %s .. %s (%.3f s)\n", format_time(st.message_start_time).c_str(),
                format_time(st.message_end_time).c_str(), span);
  }

  std::map<std::string, size_t> by_compression;
  uint64_t compressed = 0, uncompressed = 0;
  for (const auto& c : r.chunk_indexes()) {
    ++by_compression[c.compression.empty() ? "none" : c.compression];
    compressed += c.compressed_size;
    uncompressed += c.uncompressed_size;
  }
  std::printf("chunks:      %zu", r.chunk_indexes().size());
  const char* sep = " (";
  for (const auto& [name, n] : by_compression) {
    std::printf("%s%s: %zu", sep, name.c_str(), n);
    sep = ", ";
  }
  if (!by_compression.empty()) {
    std::printf("; %llu -> %llu bytes)", static_cast<unsigned long long>(uncompressed),
                static_cast<unsigned long long>(compressed));
  }
  std::printf("\nchannels:    %zu\n", r.channels().size());
  for (const auto& [id, ch] : r.channels()) {
    const auto s = r.schemas().find(ch.schema_id);
    const auto n = st.channel_message_counts.find(id);
    std::printf(
        "  %5u  %-32s  %-36s  %-5s  %llu msgs\n", id, ch.topic.c_str(),
        s == r.schemas().end() ? "(no schema)" : s->second.name.c_str(),
        ch.message_encoding.c_str(),
        static_cast<unsigned long long>(n == st.channel_message_counts.end() ? 0 : n->second));
  }
  std::printf("metadata:    %zu\n", r.metadata().size());
  for (const auto& m : r.metadata())
    std::printf("  %s (%zu keys)\n", m.name.c_str(), m.metadata.size());
  if (!r.attachment_indexes().empty()) {
    std::printf("attachments: %zu\n", r.attachment_indexes().size());
    for (const auto& a : r.attachment_indexes()) {
      std::printf("  %s [%s] %llu bytes\n", a.name.c_str(), a.media_type.c_str(),
                  static_cast<unsigned long long>(a.data_size));
    }
  }

  int rc = r.recovered() ? 1 : 0;
  if (verify) {
    const auto problems = r.verify();
    for (const auto& p : problems) std::printf("PROBLEM:     %s\n", p.c_str());
    std::printf("verify:      %s\n", problems.empty() ? "OK" : "FAILED");
    if (!problems.empty()) rc = 1;
  }
  return rc;
}

}  // namespace

int main(int argc, char** argv) {
  bool verify = false;
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--verify") == 0) {
      verify = true;
    } else if (std::strcmp(argv[i], "-h") == 0 || std::strcmp(argv[i], "--help") == 0) {
      std::printf("usage: %s [--verify] FILE.mcap...\n", argv[0]);
      return 0;
    } else {
      files.emplace_back(argv[i]);
    }
  }
  if (files.empty()) {
    std::fprintf(stderr, "usage: %s [--verify] FILE.mcap...\n", argv[0]);
    return 2;
  }
  int rc = 0;
  for (size_t i = 0; i < files.size(); ++i) {
    if (i > 0) std::printf("\n");
    try {
      rc = std::max(rc, info(files[i], verify));
    } catch (const std::exception& e) {
      std::fflush(stdout);
      std::fprintf(stderr, "maglev-mcap-info: %s\n", e.what());
      rc = 2;
    }
  }
  return rc;
}
