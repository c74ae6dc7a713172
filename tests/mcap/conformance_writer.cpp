// Writes the MCAP files checked by conformance/check.mjs with the official
// TypeScript reader, each with a JSON description of what it must contain.
//
// Usage: mcap_conformance_writer OUT_DIR
// Produces, in OUT_DIR, <case>.mcap + <case>.json for the cases
//   zstd  — 2 schemas, 3 channels, many zstd chunks, metadata, an attachment
//   none  — the same content in uncompressed chunks
//   empty — a file opened and closed with nothing in it
// Payloads are deterministic, so the JSON lists them in full (hex).
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "mcap_test_payload.h"
#include "transport/mcap/mcap_writer.h"

namespace {

using maglev::mcap::KeyValueMap;
using maglev::mcap::Writer;
using maglev::mcap::WriterOptions;

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string json_hex(const std::vector<uint8_t>& b) {
  static const char* const kDigits = "0123456789abcdef";
  std::string out = "\"";
  for (const uint8_t x : b) {
    out += kDigits[x >> 4];
    out += kDigits[x & 15];
  }
  return out + "\"";
}

std::string json_map(const KeyValueMap& m) {
  std::string out = "{";
  for (const auto& [k, v] : m)
    out += (out.size() > 1 ? "," : "") + json_string(k) + ":" + json_string(v);
  return out + "}";
}

void write_case(const std::string& dir, const std::string& name, const std::string& compression,
                bool empty) {
  const std::string path = dir + "/" + name + ".mcap";
  WriterOptions opt;
  opt.compression = compression;
  opt.chunk_size = 4096;  // several chunks from a small file
  Writer w(opt);
  w.open(path, "maglev", "maglev-hil conformance");
  std::string j =
      "{\"profile\":\"maglev\",\"library\":\"maglev-hil conformance\",\"compression\":" +
      json_string(compression);

  struct Sch {
    std::string name, text;
  };
  struct Ch {
    std::string topic;
    int schema;
    KeyValueMap meta;
  };
  std::vector<Sch> schemas;
  std::vector<Ch> channels;
  std::vector<std::pair<std::string, KeyValueMap>> metadata;
  if (!empty) {
    schemas = {{"maglev::msg::PlantSample",
                "module maglev { module msg {\n  struct PlantSample { double gap_m; };\n}; };\n"},
               {"maglev::msg::Trip",
                "module maglev { module msg {\n  struct Trip { string reason; };\n}; };\n"}};
    channels = {
        {"/plant/sample", 0, {{"qos", "best_effort"}}},
        {"/controller/command", 0, {}},
        {"/supervisor/trip", 1, {{"role", "safety"}, {"note", "quote \" and \\ backslash"}}}};
    metadata = {{"rig", {{"name", "bench-1"}, {"coil_ohm", "4.2"}}},
                {"operator_notes", {{"text", "step test\nline two"}}}};
  }
  std::vector<uint16_t> schema_ids, channel_ids;
  j += ",\"schemas\":[";
  for (size_t i = 0; i < schemas.size(); ++i) {
    schema_ids.push_back(w.add_schema(schemas[i].name, "omgidl", schemas[i].text));
    j += std::string(i ? "," : "") + "{\"id\":" + std::to_string(schema_ids.back()) +
         ",\"name\":" + json_string(schemas[i].name) +
         ",\"encoding\":\"omgidl\",\"data\":" + json_string(schemas[i].text) + "}";
  }
  j += "],\"channels\":[";
  for (size_t i = 0; i < channels.size(); ++i) {
    const auto& c = channels[i];
    channel_ids.push_back(
        w.add_channel(c.topic, "cdr", schema_ids[static_cast<size_t>(c.schema)], c.meta));
    j += std::string(i ? "," : "") + "{\"id\":" + std::to_string(channel_ids.back()) +
         ",\"topic\":" + json_string(c.topic) +
         ",\"schemaId\":" + std::to_string(schema_ids[static_cast<size_t>(c.schema)]) +
         ",\"messageEncoding\":\"cdr\",\"metadata\":" + json_map(c.meta) + "}";
  }
  j += "],\"metadata\":[";
  for (size_t i = 0; i < metadata.size(); ++i) {
    w.write_metadata(metadata[i].first, metadata[i].second);
    j += std::string(i ? "," : "") + "{\"name\":" + json_string(metadata[i].first) +
         ",\"metadata\":" + json_map(metadata[i].second) + "}";
  }
  j += "],\"attachments\":[";
  if (!empty) {
    const std::vector<uint8_t> blob = maglev::mcap::test::payload(9, 9);
    w.write_attachment("plant.yaml", "application/yaml", blob, 11, 12);
    j += "{\"name\":\"plant.yaml\",\"mediaType\":\"application/"
         "yaml\",\"logTime\":\"11\",\"createTime\":\"12\",\"data\":" +
         json_hex(blob) + "}";
  }
  j += "],\"messages\":[";
  const uint32_t count = empty ? 0 : 1200;
  for (uint32_t i = 0; i < count; ++i) {
    const uint16_t ch = channel_ids[i % 5 == 0 ? 2 : (i % 2)];
    const uint64_t log_time =
        1'700'000'000'000'000'000ull + i * 1'000'000ull;  // strictly increasing
    const uint64_t publish_time = log_time - 250;
    const auto data = maglev::mcap::test::payload(ch, i);
    w.write_message(ch, i, log_time, publish_time, data);
    j += std::string(i ? "," : "") + "{\"channelId\":" + std::to_string(ch) +
         ",\"sequence\":" + std::to_string(i) + ",\"logTime\":\"" + std::to_string(log_time) +
         "\",\"publishTime\":\"" + std::to_string(publish_time) + "\",\"data\":" + json_hex(data) +
         "}";
  }
  w.close();
  j += "],\"chunkCount\":" + std::to_string(w.chunk_count()) + "}\n";
  if (!empty && w.chunk_count() < 3) throw std::runtime_error("expected several chunks");

  std::ofstream out(dir + "/" + name + ".json", std::ios::trunc);
  out << j;
  if (!out) throw std::runtime_error("cannot write " + dir + "/" + name + ".json");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR\n", argv[0]);
    return 2;
  }
  try {
    write_case(argv[1], "zstd", "zstd", false);
    write_case(argv[1], "none", "", false);
    write_case(argv[1], "empty", "zstd", true);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mcap_conformance_writer: %s\n", e.what());
    return 1;
  }
  return 0;
}
