#include "supervisor/config.h"

#include <yaml-cpp/yaml.h>

#include "config/yaml_map.h"
#include "transport/wire_types.h"

namespace maglev::supervisor {
namespace {

using config::YamlMap;

// Keys of the supervisor file are optional with defaults (unlike a rig, whose physics
// must be stated); the shared reader still rejects unknown keys and names the line.
double optional_at_least(YamlMap& m, std::string_view key, double fallback, double min,
                         bool strict) {
  if (!m.has(key)) return fallback;
  const double value = m.number(key);
  if (strict ? !(value > min) : !(value >= min)) {
    m.fail(key, std::string("must be ") + (strict ? "> " : ">= ") + config::format_number(min) +
                    ", got " + config::format_number(value));
  }
  return value;
}

// Reads the optional block `key` of `parent` with `read`, then rejects its unknown keys.
template <class Read>
void read_block(YamlMap& parent, std::string_view key, Read read) {
  if (!parent.has(key)) return;
  YamlMap block = parent.map(key);
  read(block);
  block.finish();
}

void read_trips(YamlMap& root, TripThresholds& t) {
  read_block(root, "trips", [&t](YamlMap& trips) {
    read_block(trips, "gap_band", [&t](YamlMap& s) {
      t.gap_band_m = optional_at_least(s, "band_m", t.gap_band_m, 0.0, true);
      t.gap_band_duration_s = optional_at_least(s, "duration_s", t.gap_band_duration_s, 0.0, false);
    });
    read_block(trips, "over_current", [&t](YamlMap& s) {
      if (s.has("limit_a")) t.over_current_a = optional_at_least(s, "limit_a", 0.0, 0.0, true);
      t.over_current_duration_s =
          optional_at_least(s, "duration_s", t.over_current_duration_s, 0.0, false);
    });
    read_block(trips, "saturation", [&t](YamlMap& s) {
      t.saturation_duration_s =
          optional_at_least(s, "duration_s", t.saturation_duration_s, 0.0, false);
    });
    read_block(trips, "deadline_miss", [&t](YamlMap& s) {
      t.deadline_miss_rate = optional_at_least(s, "max_rate", t.deadline_miss_rate, 0.0, false);
      if (t.deadline_miss_rate > 1.0) s.fail("max_rate", "is a fraction of ticks and must be <= 1");
    });
    read_block(trips, "controller_lost", [&t](YamlMap& s) {
      t.controller_lost_timeout_s =
          optional_at_least(s, "timeout_s", t.controller_lost_timeout_s, 0.0, true);
    });
    read_block(trips, "plant_stale", [&t](YamlMap& s) {
      t.plant_stale_timeout_s =
          optional_at_least(s, "timeout_s", t.plant_stale_timeout_s, 0.0, true);
    });
  });
}

}  // namespace

SupervisorConfig parse_supervisor_config(const std::string& text, const std::string& file_name) {
  YamlMap root(config::parse_yaml_text(text, file_name), file_name, "", 1);
  SupervisorConfig c;
  if (root.has("rig")) c.rig = root.text("rig");
  if (root.has("recordings_dir")) c.recordings_dir = root.text("recordings_dir");
  if (root.has("recording_required")) c.recording_required = root.boolean("recording_required");
  if (root.has("record_every_tick")) c.record_every_tick = root.boolean("record_every_tick");
  if (root.has("recorder")) {
    try {
      c.recorder = parse_recorder_placement(root.text("recorder"));
    } catch (const std::invalid_argument& e) {
      root.fail("recorder", e.what());
    }
  }
  c.recorder_lost_timeout_s =
      optional_at_least(root, "recorder_lost_timeout_s", c.recorder_lost_timeout_s, 0.0, true);
  if (root.has("operating_gap_m"))
    c.operating_gap_m = optional_at_least(root, "operating_gap_m", 0.0, 0.0, true);
  c.reference_rate_m_s =
      optional_at_least(root, "reference_rate_m_s", c.reference_rate_m_s, 0.0, false);
  c.step_rate_m_s = optional_at_least(root, "step_rate_m_s", c.step_rate_m_s, 0.0, false);
  if (root.has("switch_lead_ticks")) {
    // At least one tick of notice, so the plant can switch exactly where announced.
    c.switch_lead_ticks =
        static_cast<std::uint64_t>(root.integer("switch_lead_ticks", 1, 1'000'000));
  }
  c.default_controller = root.text("default_controller");
  // It travels as SupervisorDirective.active_controller_id: a longer id would be cut.
  if (c.default_controller.size() > msg::MAX_ID_LENGTH) {
    root.fail("default_controller",
              "is longer than " + std::to_string(msg::MAX_ID_LENGTH) + " characters");
  }
  if (root.has("backup_controller")) {
    c.backup_controller = root.text("backup_controller");
    if (*c.backup_controller == c.default_controller) {
      root.fail("backup_controller", "must differ from default_controller");
    }
    // A longer id could never match a live controller: failover would silently never happen.
    if (c.backup_controller->size() > msg::MAX_ID_LENGTH) {
      root.fail("backup_controller",
                "is longer than " + std::to_string(msg::MAX_ID_LENGTH) + " characters");
    }
  }
  c.heartbeat_period_s =
      optional_at_least(root, "heartbeat_period_s", c.heartbeat_period_s, 0.0, true);
  read_trips(root, c.trips);
  root.finish();
  c.source_path = file_name;
  c.source_text = text;
  return c;
}

RecorderPlacement parse_recorder_placement(const std::string& text) {
  if (text == "supervisor") return RecorderPlacement::kSupervisor;
  if (text == "process") return RecorderPlacement::kProcess;
  throw std::invalid_argument("must be 'supervisor' or 'process', got '" + text + "'");
}

std::string_view recorder_placement_name(RecorderPlacement placement) {
  return placement == RecorderPlacement::kProcess ? "process" : "supervisor";
}

SupervisorConfig load_supervisor_config(const std::string& path) {
  return parse_supervisor_config(config::read_text_file(path), path);
}

}  // namespace maglev::supervisor
