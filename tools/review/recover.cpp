#include "tools/review/recover.h"

#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>

#include "tools/review/recording.h"
#include "transport/mcap/mcap_reader.h"
#include "transport/mcap/mcap_writer.h"

namespace maglev::review {

namespace {

RecoveryReport copy_recoverable(mcap::Reader& reader, const std::string& input,
                                const std::string& output);

}  // namespace

RecoveryReport recover_recording(const std::string& input, const std::string& output) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_regular_file(input, ec)) throw NotARecording(input + ": no such file");
  if (fs::file_size(input, ec) == 0) throw NotARecording(input + ": an empty file");
  if (fs::exists(output) && fs::equivalent(input, output, ec)) {
    throw NotARecording("recover: the output " + output + " is the input itself");
  }
  std::optional<mcap::Reader> reader;
  try {
    reader.emplace(input);
  } catch (const std::exception& e) {
    throw NotARecording(e.what());
  }
  // Written aside and renamed when complete: a failure leaves no half-written output behind.
  const std::string partial = output + ".partial";
  try {
    RecoveryReport report = copy_recoverable(*reader, input, partial);
    fs::rename(partial, output);
    return report;
  } catch (...) {
    fs::remove(partial, ec);
    throw;
  }
}

namespace {

RecoveryReport copy_recoverable(mcap::Reader& reader, const std::string& input,
                                const std::string& output) {
  RecoveryReport report;
  report.had_footer = !reader.recovered();
  report.input_bytes = reader.file_size();
  report.attachments_skipped = reader.attachment_indexes().size();

  mcap::Writer writer;
  writer.open(output, reader.header().profile, reader.header().library);
  std::map<std::uint16_t, std::uint16_t> schema_ids{{0, 0}};
  for (const auto& [id, schema] : reader.schemas()) {
    schema_ids[id] = writer.add_schema(schema.name, schema.encoding, schema.data);
  }
  std::map<std::uint16_t, std::uint16_t> channel_ids;
  for (const auto& [id, channel] : reader.channels()) {
    const auto schema = schema_ids.find(channel.schema_id);
    if (schema == schema_ids.end()) {
      throw std::runtime_error("recover: " + input + ": channel " + channel.topic +
                               " names schema " + std::to_string(channel.schema_id) +
                               ", which the file does not hold");
    }
    channel_ids[id] = writer.add_channel(channel.topic, channel.message_encoding, schema->second,
                                         channel.metadata);
  }
  report.channels = channel_ids.size();
  for (const mcap::Metadata& m : reader.metadata()) {
    writer.write_metadata(m.name, m.metadata);
    ++report.metadata_records;
  }
  reader.for_each_message([&](const mcap::Channel& channel, const mcap::MessageView& m) {
    writer.write_message(channel_ids.at(channel.id), m.sequence, m.log_time, m.publish_time,
                         m.data);
    if (report.messages == 0 || m.log_time < report.first_log_time_ns)
      report.first_log_time_ns = m.log_time;
    if (m.log_time > report.last_log_time_ns) report.last_log_time_ns = m.log_time;
    ++report.messages;
  });
  writer.write_metadata("recovery",
                        {{"source", input},
                         {"source_had_footer", report.had_footer ? "true" : "false"},
                         {"source_bytes", std::to_string(report.input_bytes)},
                         {"messages", std::to_string(report.messages)},
                         {"attachments_skipped", std::to_string(report.attachments_skipped)}});
  writer.close();
  return report;
}

}  // namespace

}  // namespace maglev::review
