#include "supervisor/config.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace maglev::supervisor {
namespace {

/// Reads typed values out of one YAML map and reports problems with the file, the
/// dotted key path and the line of the offending node.
class MapReader {
 public:
  MapReader(const YAML::Node& node, std::string file, std::string prefix)
      : node_(node), file_(std::move(file)), prefix_(std::move(prefix)) {}

  [[noreturn]] void fail(const YAML::Node& at, const std::string& key,
                         const std::string& problem) const {
    const int line = at.Mark().line >= 0 ? at.Mark().line + 1 : 0;
    throw ConfigError(file_ + ":" + std::to_string(line) + ": " + path(key) + ": " + problem);
  }

  std::string path(const std::string& key) const {
    return prefix_.empty() ? key : prefix_ + "." + key;
  }

  void reject_unknown(const std::set<std::string>& known) const {
    for (const auto& entry : node_) {
      const auto key = entry.first.as<std::string>();
      if (!known.contains(key)) fail(entry.first, key, "unknown key");
    }
  }

  bool has(const std::string& key) const { return node_[key].IsDefined() && !node_[key].IsNull(); }
  YAML::Node child(const std::string& key) const { return node_[key]; }

  std::string text(const std::string& key, bool required, std::string fallback) const {
    if (!has(key)) {
      if (required) fail(node_, key, "required key is missing");
      return fallback;
    }
    const auto n = node_[key];
    if (!n.IsScalar()) fail(n, key, "must be a string");
    const auto value = n.as<std::string>();
    if (value.empty()) fail(n, key, "must not be empty");
    return value;
  }

  /// A finite number that satisfies `min < value` (strict) or `min <= value`.
  double number(const std::string& key, double fallback, double min, bool strict) const {
    if (!has(key)) return fallback;
    const auto n = node_[key];
    double value = 0.0;
    try {
      if (!n.IsScalar()) throw YAML::Exception(n.Mark(), "not a scalar");
      value = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(n, key, "must be a number");
    }
    if (!std::isfinite(value)) fail(n, key, "must be finite");
    if (strict ? !(value > min) : !(value >= min)) {
      std::ostringstream os;
      os << "must be " << (strict ? "> " : ">= ") << min << " (got " << value << ")";
      fail(n, key, os.str());
    }
    return value;
  }

  std::uint64_t count(const std::string& key, std::uint64_t fallback) const {
    if (!has(key)) return fallback;
    const auto n = node_[key];
    try {
      const auto value = n.as<long long>();
      if (value < 0) fail(n, key, "must be >= 0");
      return static_cast<std::uint64_t>(value);
    } catch (const YAML::Exception&) {
      fail(n, key, "must be a non-negative integer");
    }
  }

 private:
  YAML::Node node_;
  std::string file_;
  std::string prefix_;
};

MapReader section(const MapReader& parent, const std::string& key, const std::string& file) {
  const auto node = parent.child(key);
  if (!node.IsMap()) parent.fail(node, key, "must be a map");
  return MapReader(node, file, parent.path(key));
}

void read_trips(const MapReader& root, const std::string& file, TripThresholds& t) {
  if (!root.has("trips")) return;
  const auto trips = section(root, "trips", file);
  trips.reject_unknown({"gap_band", "over_current", "saturation", "deadline_miss",
                        "controller_lost", "plant_stale"});
  if (trips.has("gap_band")) {
    const auto s = section(trips, "gap_band", file);
    s.reject_unknown({"band_m", "duration_s"});
    t.gap_band_m = s.number("band_m", t.gap_band_m, 0.0, true);
    t.gap_band_duration_s = s.number("duration_s", t.gap_band_duration_s, 0.0, false);
  }
  if (trips.has("over_current")) {
    const auto s = section(trips, "over_current", file);
    s.reject_unknown({"limit_a", "duration_s"});
    if (s.has("limit_a")) t.over_current_a = s.number("limit_a", 0.0, 0.0, true);
    t.over_current_duration_s = s.number("duration_s", t.over_current_duration_s, 0.0, false);
  }
  if (trips.has("saturation")) {
    const auto s = section(trips, "saturation", file);
    s.reject_unknown({"duration_s"});
    t.saturation_duration_s = s.number("duration_s", t.saturation_duration_s, 0.0, false);
  }
  if (trips.has("deadline_miss")) {
    const auto s = section(trips, "deadline_miss", file);
    s.reject_unknown({"max_rate"});
    t.deadline_miss_rate = s.number("max_rate", t.deadline_miss_rate, 0.0, false);
    if (t.deadline_miss_rate > 1.0) {
      s.fail(s.child("max_rate"), "max_rate", "is a fraction of ticks and must be <= 1");
    }
  }
  if (trips.has("controller_lost")) {
    const auto s = section(trips, "controller_lost", file);
    s.reject_unknown({"timeout_s"});
    t.controller_lost_timeout_s = s.number("timeout_s", t.controller_lost_timeout_s, 0.0, true);
  }
  if (trips.has("plant_stale")) {
    const auto s = section(trips, "plant_stale", file);
    s.reject_unknown({"timeout_s"});
    t.plant_stale_timeout_s = s.number("timeout_s", t.plant_stale_timeout_s, 0.0, true);
  }
}

}  // namespace

SupervisorConfig parse_supervisor_config(const std::string& text, const std::string& file_name) {
  YAML::Node doc;
  try {
    doc = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(file_name + ":" + std::to_string(e.mark.line + 1) + ": " +
                      "(document): " + e.msg);
  }
  if (!doc.IsMap()) {
    throw ConfigError(file_name + ":" + std::to_string(doc.Mark().line + 1) +
                      ": (document): must be a map of supervisor settings");
  }
  const MapReader root(doc, file_name, "");
  root.reject_unknown({"rig", "recordings_dir", "operating_gap_m", "reference_rate_m_s",
                       "step_rate_m_s", "switch_lead_ticks", "default_controller",
                       "backup_controller", "heartbeat_period_s", "trips"});
  SupervisorConfig c;
  c.rig = root.text("rig", false, c.rig);
  c.recordings_dir = root.text("recordings_dir", false, c.recordings_dir);
  if (root.has("operating_gap_m"))
    c.operating_gap_m = root.number("operating_gap_m", 0.0, 0.0, true);
  c.reference_rate_m_s = root.number("reference_rate_m_s", c.reference_rate_m_s, 0.0, false);
  c.step_rate_m_s = root.number("step_rate_m_s", c.step_rate_m_s, 0.0, false);
  c.switch_lead_ticks = root.count("switch_lead_ticks", c.switch_lead_ticks);
  if (c.switch_lead_ticks == 0) {
    root.fail(root.child("switch_lead_ticks"), "switch_lead_ticks",
              "must be >= 1 (a switch needs at least one tick of notice)");
  }
  c.default_controller = root.text("default_controller", true, "");
  if (c.default_controller.size() > 31) {
    root.fail(root.child("default_controller"), "default_controller",
              "is longer than 31 characters");
  }
  if (root.has("backup_controller")) {
    c.backup_controller = root.text("backup_controller", false, "");
    if (*c.backup_controller == c.default_controller) {
      root.fail(root.child("backup_controller"), "backup_controller",
                "must differ from default_controller");
    }
  }
  c.heartbeat_period_s = root.number("heartbeat_period_s", c.heartbeat_period_s, 0.0, true);
  read_trips(root, file_name, c.trips);
  c.source_path = file_name;
  c.source_text = text;
  return c;
}

SupervisorConfig load_supervisor_config(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ":0: (file): cannot be read");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parse_supervisor_config(buffer.str(), path);
}

}  // namespace maglev::supervisor
