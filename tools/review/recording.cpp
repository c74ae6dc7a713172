#include "tools/review/recording.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <system_error>

#include "transport/cdr.h"
#include "transport/mcap/mcap_reader.h"

namespace maglev::review {

namespace wire = transport::wire;

std::string Recording::controller_name(std::uint32_t key) const {
  if (key == 0) return "none";
  if (auto it = controller_ids.find(key); it != controller_ids.end()) return it->second;
  char buffer[16];
  std::snprintf(buffer, sizeof buffer, "0x%08x", key);
  return buffer;
}

namespace {

template <class PubSubType>
typename PubSubType::type decode(const mcap::MessageView& m, const std::string& topic) {
  typename PubSubType::type out;
  if (!transport::deserialize_cdr<PubSubType>(m.data.data(), m.data.size(), out)) {
    throw std::runtime_error("cannot decode a " + topic + " message (sequence " +
                             std::to_string(m.sequence) + ")");
  }
  return out;
}

void append_trace(Recording& r, const wire::PlantTrace& trace, bool& have_last,
                  std::uint64_t& last_seq) {
  r.reported_dropped += trace.dropped_before();
  for (const auto& s : trace.samples()) {
    if (have_last) {
      if (s.seq() <= last_seq) {
        ++r.duplicate_samples;
        continue;
      }
      if (s.seq() != last_seq + 1) {
        ++r.seq_gaps;
        r.missing_samples += s.seq() - last_seq - 1;
      }
    }
    last_seq = s.seq();
    have_last = true;
    PlantSeries& p = r.plant;
    if (p.channel_count == 0)
      p.channel_count = std::max<int>(1, static_cast<int>(s.channel_count()));
    p.seq.push_back(s.seq());
    p.t_s.push_back(static_cast<double>(s.t_ns()) * 1e-9);
    for (int c = 0; c < p.channel_count; ++c) {
      p.gap_m.push_back(s.gap_m()[c]);
      p.reference_m.push_back(s.reference_m()[c]);
      p.coil_current_a.push_back(s.coil_current_a()[c]);
      p.applied_voltage_v.push_back(s.applied_voltage_v()[c]);
    }
    p.active_key.push_back(s.active_controller_key());
    p.plant_mode.push_back(s.plant_mode());
    p.flags.push_back(s.flags());
  }
}

}  // namespace

Recording load_recording(const std::string& path) {
  Recording r;
  r.path = path;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw NotARecording(path + ": no such file");
  }
  if (std::filesystem::file_size(path, ec) == 0) throw NotARecording(path + ": an empty file");
  std::optional<mcap::Reader> opened;
  try {
    opened.emplace(path);
  } catch (const std::exception& e) {
    throw NotARecording(e.what());  // "PATH: not an MCAP file (…)" and the like
  }
  mcap::Reader& reader = *opened;
  r.recovered = reader.recovered();
  for (const auto& m : reader.metadata()) {
    r.metadata[m.name] = std::map<std::string, std::string>(m.metadata.begin(), m.metadata.end());
  }
  bool have_last = false;
  std::uint64_t last_seq = 0;
  bool maglev_topic = false;
  reader.for_each_message([&](const mcap::Channel& channel, const mcap::MessageView& m) {
    const std::string& topic = channel.topic;
    if (r.first_log_ns == 0 || m.log_time < r.first_log_ns) r.first_log_ns = m.log_time;
    r.last_log_ns = std::max<std::uint64_t>(r.last_log_ns, m.log_time);
    if (topic == "plant/trace" || topic == "plant/info") maglev_topic = true;
    if (topic == "plant/trace") {
      append_trace(r, decode<wire::PlantTracePubSubType>(m, topic), have_last, last_seq);
    } else if (topic == "supervisor/event") {
      r.events.push_back(decode<wire::SupervisorEventPubSubType>(m, topic));
    } else if (topic == "plant/stats") {
      r.stats.push_back(decode<wire::LoopStatsPubSubType>(m, topic));
    } else if (topic == "supervisor/state") {
      r.states.push_back(decode<wire::SupervisorStatePubSubType>(m, topic));
    } else if (topic == "plant/info") {
      r.info = decode<wire::PlantInfoPubSubType>(m, topic);
    } else if (topic == "controller/status") {
      const auto status = decode<wire::ControllerStatusPubSubType>(m, topic);
      r.controller_ids[status.controller_key()] = status.controller_id();
    } else if (topic == "controller/trace") {
      const auto trace = decode<wire::ControllerTracePubSubType>(m, topic);
      r.controller_commands[trace.controller_key()] += trace.commands().size();
    }
  });
  const auto software = r.metadata.find("software");
  const bool maglev_software = software != r.metadata.end() && software->second.count("name") &&
                               software->second.at("name").rfind("maglev-hil", 0) == 0;
  if (!maglev_topic && !maglev_software) {
    throw NotARecording(path +
                        ": an MCAP file, but not a maglev-hil recording (no plant/trace or "
                        "plant/info messages, no maglev-hil 'software' metadata)");
  }
  return r;
}

}  // namespace maglev::review
