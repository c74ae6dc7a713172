#include "tools/review/foxglove_layout.h"

#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "tools/review/recording.h"
#include "transport/mcap/mcap_reader.h"

namespace maglev::review {
namespace {

using nlohmann::json;

std::vector<std::string> split_names(const std::string& text) {
  std::vector<std::string> names;
  std::stringstream in(text);
  for (std::string name; std::getline(in, name, ',');) names.push_back(name);
  return names;
}

json path(const std::string& value, const std::string& label) {
  return {
      {"value", value}, {"enabled", true}, {"timestampMethod", "receiveTime"}, {"label", label}};
}

json plot(const std::string& title, json paths) {
  return {
      {"foxglovePanelTitle", title},     {"paths", std::move(paths)}, {"showXAxisLabels", true},
      {"showYAxisLabels", true},         {"showLegend", true},        {"legendDisplay", "floating"},
      {"showPlotValuesInLegend", false}, {"isSynced", true},          {"xAxisVal", "timestamp"},
      {"sidebarDimension", 240}};
}

json split(const std::string& direction, json first, json second, double percent) {
  return {{"direction", direction},
          {"first", std::move(first)},
          {"second", std::move(second)},
          {"splitPercentage", percent}};
}

}  // namespace

LayoutSubject layout_subject_of(const std::string& path) {
  mcap::Reader reader;
  try {
    reader.open(path);
  } catch (const std::exception& e) {
    const std::string what = e.what();  // the reader's messages name the file already
    throw NotARecording(what.find(path) == std::string::npos ? path + ": " + what : what);
  }
  LayoutSubject s;
  bool has_samples = false;
  std::set<std::string> ids;
  for (const auto& [id, channel] : reader.channels()) {
    const std::string& t = channel.topic;
    if (t == "plant/sample") has_samples = true;
    if (t == "plant/scenario") s.scenario = true;
    constexpr std::string_view kPrefix = "controller/", kSuffix = "/command";
    if (t.size() > kPrefix.size() + kSuffix.size() && t.starts_with(kPrefix) &&
        t.ends_with(kSuffix)) {
      ids.insert(t.substr(kPrefix.size(), t.size() - kPrefix.size() - kSuffix.size()));
    }
  }
  if (!has_samples) {
    throw NotARecording(path +
                        ": no plant/sample channel (not a maglev-hil recording, or one made "
                        "before every tick was recorded as a message of its own)");
  }
  s.controller_ids.assign(ids.begin(), ids.end());
  for (const auto& m : reader.metadata()) {
    if (m.name != "rig") continue;
    if (const auto it = m.metadata.find("rig"); it != m.metadata.end()) s.rig = it->second;
    if (const auto it = m.metadata.find("channel_names"); it != m.metadata.end()) {
      s.channel_names = split_names(it->second);
    }
  }
  if (s.channel_names.empty()) s.channel_names = {"channel 0"};  // PlantInfo never came
  return s;
}

std::string foxglove_layout_json(const LayoutSubject& subject) {
  json gap = json::array(), current = json::array(), voltage = json::array(), truth = json::array();
  for (std::size_t c = 0; c < subject.channel_names.size(); ++c) {
    const std::string i = "[" + std::to_string(c) + "]";
    // One channel needs no name on every line; several are told apart by theirs.
    const std::string name =
        subject.channel_names.size() == 1 ? "" : subject.channel_names[c] + " ";
    gap.push_back(path("plant/sample.gap_m" + i, name + "gap"));
    gap.push_back(path("plant/sample.reference_m" + i, name + "reference"));
    current.push_back(path("plant/sample.coil_current_a" + i, name + "current"));
    voltage.push_back(path("plant/sample.applied_voltage_v" + i, name + "applied"));
    for (const auto& id : subject.controller_ids) {
      voltage.push_back(path("controller/" + id + "/command.voltage_v" + i, name + id));
    }
    if (subject.scenario) {
      truth.push_back(path("plant/scenario.true_gap_m" + i, name + "true gap"));
      truth.push_back(path("plant/scenario.disturbance_force_n" + i, name + "disturbance [N]"));
    }
  }
  json config = {
      {"Plot!gap", plot("gap and reference [m]", gap)},
      {"Plot!current", plot("coil current [A]", current)},
      {"Plot!voltage", plot("voltage [V]: applied and each controller's command", voltage)},
      {"StateTransitions!modes",
       {{"foxglovePanelTitle", "plant mode, active controller key, supervisor state"},
        {"paths",
         {path("plant/sample.plant_mode", "plant mode"),
          path("plant/sample.active_controller_key", "active controller key"),
          path("supervisor/state.state", "supervisor state")}},
        {"isSynced", true}}},
      {"RawMessages!events",
       {{"foxglovePanelTitle", "supervisor events"},
        {"topicPath", "supervisor/event"},
        {"diffEnabled", false},
        {"diffMethod", "custom"},
        {"diffTopicPath", ""},
        {"showFullMessageForDiff", false}}}};
  json right = split("column", "StateTransitions!modes", "RawMessages!events", 40);
  json plots = split("column", "Plot!gap", split("column", "Plot!current", "Plot!voltage", 50), 40);
  if (subject.scenario) {
    config["Plot!scenario"] = plot("scenario: true gap [m] and disturbance force [N]", truth);
    right = split("column", "Plot!scenario", right, 40);
  }
  const json layout = {{"configById", config},
                       {"globalVariables", json::object()},
                       {"userNodes", json::object()},
                       {"playbackConfig", {{"speed", 1.0}}},
                       {"layout", split("row", plots, right, 65)}};
  return layout.dump(2) + "\n";
}

}  // namespace maglev::review
