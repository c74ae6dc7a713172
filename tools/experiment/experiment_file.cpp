#include "tools/experiment/experiment_file.h"

#include <algorithm>
#include <map>
#include <set>

#include "config/controller_config.h"
#include "config/controller_registry.h"
#include "config/rig_config.h"
#include "config/scenario.h"
#include "config/yaml_map.h"
#include "supervisor/config.h"

namespace maglev::experiment {
namespace {

using config::ConfigError;
using config::YamlMap;

std::string indexed(const std::string& key, std::size_t i) {
  return key + "[" + std::to_string(i) + "]";
}

std::filesystem::path resolve(const std::filesystem::path& file, const std::string& name) {
  const std::filesystem::path p(name);
  return p.is_absolute() ? p : file.parent_path() / p;
}

SequenceStep parse_step(const YAML::Node& node, const std::string& file, const std::string& key) {
  SequenceStep step;
  step.line = config::line_of(node);
  // A bare word for the steps that need nothing else: "- levitate", "- land".
  if (node.IsScalar()) {
    const auto word = node.as<std::string>();
    if (word == "levitate")
      step.kind = SequenceStep::Kind::kLevitate;
    else if (word == "land")
      step.kind = SequenceStep::Kind::kLand;
    else
      throw ConfigError(file, step.line, key,
                        "'" + word + "' needs its keys: write {do: " + word + ", ...}");
    return step;
  }
  YamlMap m(node, file, key, step.line);
  const std::string what = m.text("do");
  if (auto label = m.optional_text("label")) step.label = *label;
  if (what == "levitate") {
    step.kind = SequenceStep::Kind::kLevitate;
    if (auto t = m.optional_number("timeout_s")) step.timeout_s = *t;
  } else if (what == "land") {
    step.kind = SequenceStep::Kind::kLand;
    if (auto t = m.optional_number("timeout_s")) step.timeout_s = *t;
  } else if (what == "step") {
    step.kind = SequenceStep::Kind::kStep;
    step.offset_m = m.number("offset_m");
  } else if (what == "activate") {
    step.kind = SequenceStep::Kind::kActivate;
    step.controller = m.text("controller");
  } else if (what == "hold") {
    step.kind = SequenceStep::Kind::kHold;
    const bool relative = m.has("for_s"), absolute = m.has("until_plant_s");
    if (relative == absolute) m.fail("for_s", "a hold needs exactly one of for_s, until_plant_s");
    if (relative) step.for_s = m.positive_number("for_s");
    if (absolute) step.until_plant_s = m.positive_number("until_plant_s", true);
  } else if (what == "settle") {
    step.kind = SequenceStep::Kind::kSettle;
    step.band_m = m.positive_number("band_m");
    step.for_s = m.positive_number("for_s");
    if (auto t = m.optional_number("timeout_s")) step.timeout_s = *t;
  } else if (what == "note") {
    step.kind = SequenceStep::Kind::kNote;
    step.text = m.text("text");
  } else {
    m.fail("do",
           "unknown step '" + what + "' (levitate, land, step, activate, hold, settle, note)");
  }
  if (step.timeout_s <= 0) m.fail("timeout_s", "must be > 0");
  m.finish();
  return step;
}

struct QuantityInfo {
  std::string unit;
  double scale;
};

/// Rows print in the units people read off the papers' plots: mm, µm, %.
QuantityInfo unit_of(const ReportItem& item) {
  if (item.source == ReportItem::Source::kStep) {
    if (item.quantity == "settling_time_s" || item.quantity == "rise_time_s") return {"s", 1.0};
    if (item.quantity == "overshoot_pct") return {"%", 1.0};
    return {"um", 1e6};  // steady_state_error_m
  }
  if (item.source == ReportItem::Source::kSwitch) return {"V", 1.0};
  if (item.source == ReportItem::Source::kSensitivity)
    return {item.quantity == "peak_sensitivity" ? "1" : "Hz", 1.0};
  if (item.quantity == "gap_m" && item.statistic == ReportItem::Statistic::kMean)
    return {"mm", 1e3};
  if (item.quantity == "gap_m" || item.quantity == "gap_error_m") return {"um", 1e6};
  if (item.quantity == "coil_current_a") return {"mA", 1e3};
  return {"V", 1.0};
}

ReportItem parse_report_item(const YAML::Node& node, const std::string& file,
                             const std::string& key) {
  ReportItem item;
  item.line = config::line_of(node);
  YamlMap m(node, file, key, item.line);
  item.name = m.text("name");
  const bool step = m.has("step"), sw = m.has("switch"), window = m.has("window"),
             sensitivity = m.has("sensitivity");
  if (step + sw + window + sensitivity != 1)
    m.fail("name", "a report row measures exactly one of: step, switch, window, sensitivity");
  if (step) {
    item.source = ReportItem::Source::kStep;
    item.label = m.text("step");
    item.quantity = m.text("quantity");
    static const std::set<std::string> known{"settling_time_s", "overshoot_pct", "rise_time_s",
                                             "steady_state_error_m"};
    if (!known.count(item.quantity))
      m.fail("quantity",
             "a step's quantity is settling_time_s, overshoot_pct, rise_time_s or "
             "steady_state_error_m");
    if (auto band = m.optional_number("band_fraction")) {
      if (*band <= 0 || *band >= 1) m.fail("band_fraction", "must be in (0, 1)");
      item.band_fraction = *band;
    }
  } else if (sw) {
    item.source = ReportItem::Source::kSwitch;
    item.label = m.text("switch");
    item.quantity = m.text("quantity");
    if (item.quantity != "voltage_jump_v")
      m.fail("quantity", "a switch's quantity is voltage_jump_v");
  } else if (sensitivity) {
    // The estimate takes the longest clean stretch of whole multisine periods in the recording
    // (tools/review/sensitivity.h); the label says after which step it is expected.
    item.source = ReportItem::Source::kSensitivity;
    item.label = m.text("sensitivity");
    item.quantity = m.text("quantity");
    if (item.quantity != "peak_sensitivity" && item.quantity != "peak_frequency_hz")
      m.fail("quantity", "a sensitivity's quantity is peak_sensitivity or peak_frequency_hz");
    item.channel = static_cast<int>(m.integer("channel", 0, 7));
    if (auto model = m.optional_text("model")) item.model_controller = *model;
  } else {
    item.source = ReportItem::Source::kWindow;
    YamlMap w = m.map("window");
    item.label = w.text("from");
    item.after_s = w.positive_number("after_s", true);
    item.for_s = w.positive_number("for_s");
    w.finish();
    item.quantity = m.text("signal");
    static const std::set<std::string> signals{"gap_m", "gap_error_m", "coil_current_a",
                                               "applied_voltage_v"};
    if (!signals.count(item.quantity))
      m.fail("signal",
             "is gap_m, gap_error_m (gap − reference), coil_current_a or applied_voltage_v");
    item.channel = static_cast<int>(m.integer("channel", 0, 7));
    const std::string statistic = m.text("statistic");
    static const std::map<std::string, ReportItem::Statistic> statistics{
        {"mean", ReportItem::Statistic::kMean},
        {"std", ReportItem::Statistic::kStd},
        {"rms", ReportItem::Statistic::kRms},
        {"peak_to_peak", ReportItem::Statistic::kPeakToPeak},
        {"amplitude", ReportItem::Statistic::kAmplitude}};
    const auto it = statistics.find(statistic);
    if (it == statistics.end())
      m.fail("statistic", "is mean, std, rms, peak_to_peak or amplitude (at frequency_hz)");
    item.statistic = it->second;
    if (item.statistic == ReportItem::Statistic::kAmplitude)
      item.frequency_hz = m.positive_number("frequency_hz");
  }
  item.paper = m.optional_number("paper");
  if (item.paper && !item.model_controller.empty())
    m.fail("paper", "a row compares with the paper or with the model, not both");
  item.tolerance = m.optional_number("tolerance");
  item.tolerance_pct = m.optional_number("tolerance_pct");
  const bool reference = item.paper || !item.model_controller.empty();
  if (item.tolerance && item.tolerance_pct)
    m.fail("tolerance_pct", "give tolerance or tolerance_pct");
  if (item.tolerance && !reference) m.fail("tolerance", "needs the paper's value (paper:)");
  if (item.tolerance_pct && !reference) m.fail("tolerance_pct", "needs the paper's value (paper:)");
  if (item.tolerance && *item.tolerance < 0) m.fail("tolerance", "must be >= 0");
  if (item.tolerance_pct && *item.tolerance_pct < 0) m.fail("tolerance_pct", "must be >= 0");
  if (auto source = m.optional_text("source")) item.paper_source = *source;
  m.finish();
  const auto unit = unit_of(item);
  item.unit = unit.unit;
  item.scale = unit.scale;
  return item;
}

PlotSpec parse_plot(const YAML::Node& node, const std::string& file, const std::string& key) {
  PlotSpec plot;
  plot.line = config::line_of(node);
  YamlMap m(node, file, key, plot.line);
  plot.file = m.text("file");
  if (plot.file.find('/') != std::string::npos || plot.file.size() < 5 ||
      plot.file.substr(plot.file.size() - 4) != ".svg")
    m.fail("file", "is a file name ending in .svg (written into the output directory)");
  plot.title = m.text("title");
  if (auto label = m.optional_text("from")) plot.label = *label;
  if (auto b = m.optional_number("before_s")) plot.before_s = *b;
  plot.for_s = m.positive_number("for_s");
  const YAML::Node signals = m.node("signals");
  if (!signals.IsSequence() || signals.size() == 0)
    m.fail("signals", "is a list of gap_m, coil_current_a, applied_voltage_v");
  for (std::size_t i = 0; i < signals.size(); ++i) {
    const auto s = signals[i].as<std::string>();
    if (s != "gap_m" && s != "coil_current_a" && s != "applied_voltage_v")
      m.fail_at(signals[i], m.key_path("signals") + indexed("", i),
                "'" + s + "' is not gap_m, coil_current_a or applied_voltage_v");
    plot.signals.push_back(s);
  }
  const YAML::Node channels = m.node("channels");
  if (!channels.IsSequence() || channels.size() == 0)
    m.fail("channels", "is a list of channel indices");
  for (std::size_t i = 0; i < channels.size(); ++i) plot.channels.push_back(channels[i].as<int>());
  m.finish();
  return plot;
}

const char* state_name(int s) {
  switch (s) {
    case 0:
      return "ARMED";
    case 1:
      return "LEVITATING";
    default:
      return "?";
  }
}

}  // namespace

ExperimentFile parse_experiment(const std::string& yaml_text, const std::filesystem::path& path) {
  const std::string file = path.string();
  const YAML::Node root = config::parse_yaml_text(yaml_text, file);
  ExperimentFile e;
  e.path = path;
  e.yaml_text = yaml_text;
  YamlMap top(root, file, "", 1);
  {
    YamlMap head = top.map("experiment");
    e.name = head.text("name");
    for (char c : e.name) {
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-')
        head.fail("name", "letters, digits, '_' and '-' only (it names the output directory)");
    }
    e.paper = head.text("paper");
    if (auto d = head.optional_text("description")) e.description = *d;
    head.finish();
  }
  e.rig_path = resolve(path, top.text("rig"));
  e.supervisor_path = resolve(path, top.text("supervisor"));
  if (auto s = top.optional_text("scenario")) e.scenario_path = resolve(path, *s);
  if (auto mode = top.optional_text("mode")) {
    if (*mode != "lockstep" && *mode != "paced" && *mode != "realtime")
      top.fail("mode", "is lockstep, paced or realtime");
    e.mode = *mode;
  }
  if (top.has("attach")) e.attach = top.boolean("attach");
  const YAML::Node controllers = top.node("controllers");
  if (!controllers.IsSequence() || controllers.size() == 0)
    top.fail("controllers", "is a list of controller files (at least one)");
  for (std::size_t i = 0; i < controllers.size(); ++i) {
    if (!controllers[i].IsScalar())
      top.fail_at(controllers[i], indexed("controllers", i), "is a controller file's path");
    e.controller_paths.push_back(resolve(path, controllers[i].as<std::string>()));
  }
  const YAML::Node sequence = top.node("sequence");
  if (!sequence.IsSequence() || sequence.size() == 0)
    top.fail("sequence", "is a list of steps (levitate, step, activate, hold, settle, note, land)");
  for (std::size_t i = 0; i < sequence.size(); ++i)
    e.sequence.push_back(parse_step(sequence[i], file, indexed("sequence", i)));
  if (top.has("report")) {
    const YAML::Node report = top.node("report");
    if (!report.IsSequence()) top.fail("report", "is a list of rows");
    for (std::size_t i = 0; i < report.size(); ++i)
      e.report.push_back(parse_report_item(report[i], file, indexed("report", i)));
  }
  if (top.has("plots")) {
    const YAML::Node plots = top.node("plots");
    if (!plots.IsSequence()) top.fail("plots", "is a list of plots");
    for (std::size_t i = 0; i < plots.size(); ++i)
      e.plots.push_back(parse_plot(plots[i], file, indexed("plots", i)));
  }
  top.finish();
  return e;
}

CheckedExperiment check_experiment(const ExperimentFile& e) {
  const std::string file = e.path.string();
  const auto fail = [&](int line, const std::string& key, const std::string& what) {
    throw ConfigError(file, line, key, what);
  };
  const auto line_of_key = [&](const std::string& key) {
    // The top-level keys' lines, for errors found in the files they name.
    const YAML::Node root = config::parse_yaml_text(e.yaml_text, file);
    return root[key] ? config::line_of(root[key]) : 0;
  };
  CheckedExperiment checked;
  // The files it names: their own errors already say file:line: key; say which key named them.
  const auto named = [&](const std::string& key, auto load) {
    try {
      return load();
    } catch (const ConfigError& error) {
      fail(line_of_key(key), key, error.what());
    }
    throw;  // unreachable: fail() throws
  };
  const auto rig = named("rig", [&] { return config::load_rig(e.rig_path); });
  checked.rig_name = rig.name;
  checked.channel_count = rig.channel_count();
  checked.sample_period_s = rig.sample_period_s;
  const auto supervisor_config = named(
      "supervisor", [&] { return supervisor::load_supervisor_config(e.supervisor_path.string()); });
  if (supervisor_config.rig != rig.name)
    fail(line_of_key("supervisor"), "supervisor",
         "guards rig '" + supervisor_config.rig + "', the experiment's rig is '" + rig.name + "'");
  if (e.scenario_path) {
    const auto scenario = named("scenario", [&] {
      return config::load_scenario(*e.scenario_path, rig.channel_count(), rig.sample_period_s);
    });
    if (!scenario.rotor_speed.empty() && rig.model != "amb_rotor")
      fail(line_of_key("scenario"), "scenario",
           scenario.path.string() + " changes a rotor's speed; rig '" + rig.name + "' is a '" +
               rig.model + "' model");
  }
  std::set<std::string> ids;
  for (const auto& path : e.controller_paths) {
    const auto controller = named("controllers", [&] { return config::load_controller(path); });
    if (!ids.insert(controller.id).second)
      fail(line_of_key("controllers"), "controllers",
           "two files name controller '" + controller.id + "'");
    // Built on its design rig as controller_node builds it: a design that fails its conditions
    // ((A1)–(A4) of an H∞ design, unreachable poles) fails here, before anything starts.
    named("controllers", [&] {
      const auto design_rig = config::load_design_rig(controller);
      if (design_rig.channel_count() != rig.channel_count())
        throw ConfigError(path.string(), 0, "rig",
                          "is designed for " + std::to_string(design_rig.channel_count()) +
                              " channels, the experiment's rig '" + rig.name + "' has " +
                              std::to_string(rig.channel_count()));
      config::make_controller(controller, design_rig);
      for (const auto& w : config::controller_warnings(controller, design_rig))
        checked.warnings.push_back(controller.id + ": " + w);
      return 0;
    });
    checked.controller_ids.push_back(controller.id);
  }

  // The supervisor's states as the sequence will see them: the runner arms first (every
  // controller tracks in shadow), so the sequence starts ARMED.
  enum { kArmed = 0, kLevitating = 1 };
  int state = kArmed;
  double offset_m = 0.0;  // the reference's offset from the operating gap
  std::set<std::string> labels;
  for (std::size_t i = 0; i < e.sequence.size(); ++i) {
    const auto& s = e.sequence[i];
    const std::string key = indexed("sequence", i);
    if (!s.label.empty() && !labels.insert(s.label).second)
      fail(s.line, key + ".label", "'" + s.label + "' labels two steps");
    const auto need = [&](int wanted, const std::string& what) {
      if (state != wanted)
        fail(s.line, key,
             what + " cannot happen here: the rig is " + state_name(state) +
                 " at this point of the sequence (it must be " + state_name(wanted) + ")");
    };
    switch (s.kind) {
      case SequenceStep::Kind::kLevitate:
        need(kArmed, "levitate");
        state = kLevitating;
        offset_m = 0.0;
        break;
      case SequenceStep::Kind::kLand:
        need(kLevitating, "land");
        state = kArmed;
        break;
      case SequenceStep::Kind::kStep:
        need(kLevitating, "a reference step");
        // At the step instant the gap error is the whole jump: one as large as the supervisor's
        // gap band trips the rig unless the object follows within the band's duration.
        if (std::abs(s.offset_m - offset_m) >= supervisor_config.trips.gap_band_m)
          fail(s.line, key + ".offset_m",
               "jumps the reference by " + config::format_number(s.offset_m - offset_m) +
                   " m, as much as the supervisor's gap band (" +
                   config::format_number(supervisor_config.trips.gap_band_m) + " m, " +
                   e.supervisor_path.string() + "): the rig would trip");
        offset_m = s.offset_m;
        break;
      case SequenceStep::Kind::kActivate:
        if (!ids.count(s.controller)) {
          std::string known;
          for (const auto& id : checked.controller_ids) known += (known.empty() ? "" : ", ") + id;
          fail(s.line, key + ".controller",
               "'" + s.controller + "' is not one of the experiment's controllers (" + known + ")");
        }
        break;
      case SequenceStep::Kind::kSettle:
        need(kLevitating, "waiting for settling");
        break;
      case SequenceStep::Kind::kHold:
      case SequenceStep::Kind::kNote:
        break;
    }
  }
  if (state == kLevitating)
    fail(e.sequence.back().line, indexed("sequence", e.sequence.size() - 1),
         "the sequence ends with the object levitating: end it with land");
  for (std::size_t i = 0; i < e.report.size(); ++i) {
    const auto& r = e.report[i];
    if (!labels.count(r.label))
      fail(r.line, indexed("report", i), "refers to '" + r.label + "', which labels no step");
    const auto& step = *std::find_if(e.sequence.begin(), e.sequence.end(),
                                     [&](const auto& s) { return s.label == r.label; });
    if (r.source == ReportItem::Source::kStep && step.kind != SequenceStep::Kind::kStep)
      fail(r.line, indexed("report", i) + ".step", "'" + r.label + "' is not a reference step");
    if (r.source == ReportItem::Source::kSwitch && step.kind != SequenceStep::Kind::kActivate)
      fail(r.line, indexed("report", i) + ".switch", "'" + r.label + "' is not an activate step");
    if (r.source == ReportItem::Source::kSensitivity && !r.model_controller.empty() &&
        !ids.count(r.model_controller))
      fail(r.line, indexed("report", i) + ".model",
           "'" + r.model_controller + "' is not one of the experiment's controllers");
    if (r.source == ReportItem::Source::kSensitivity && !e.scenario_path)
      fail(r.line, indexed("report", i) + ".sensitivity",
           "needs a scenario with an injection: (the multisine it measures with)");
    if (r.channel >= rig.channel_count())
      fail(r.line, indexed("report", i) + ".channel",
           "rig '" + rig.name + "' has " + std::to_string(rig.channel_count()) + " channels");
    if (r.statistic == ReportItem::Statistic::kAmplitude &&
        r.frequency_hz >= 0.5 / rig.sample_period_s)
      fail(r.line, indexed("report", i) + ".frequency_hz", "is above the Nyquist frequency");
  }
  for (std::size_t i = 0; i < e.plots.size(); ++i) {
    const auto& p = e.plots[i];
    if (!p.label.empty() && !labels.count(p.label))
      fail(p.line, indexed("plots", i) + ".from", "'" + p.label + "' labels no step");
    for (int c : p.channels) {
      if (c < 0 || c >= rig.channel_count())
        fail(p.line, indexed("plots", i) + ".channels",
             "channel " + std::to_string(c) + ": rig '" + rig.name + "' has " +
                 std::to_string(rig.channel_count()) + " channels");
    }
  }
  return checked;
}

ExperimentFile load_experiment(const std::filesystem::path& path) {
  return parse_experiment(config::read_text_file(path), path);
}

}  // namespace maglev::experiment
