#include "tools/review/compare.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>

#include "tools/review/summary.h"
#include "tools/review/svg_panel.h"

namespace maglev::review {

namespace wire = transport::wire;

namespace {

const char* kSignals[] = {"gap_m", "reference_m", "coil_current_a", "applied_voltage_v"};

const std::vector<double>& series(const PlantSeries& p, const std::string& base) {
  if (base == "gap_m") return p.gap_m;
  if (base == "reference_m") return p.reference_m;
  if (base == "coil_current_a") return p.coil_current_a;
  return p.applied_voltage_v;
}

const char* align_name(AlignOn a) {
  switch (a) {
    case AlignOn::kStep:
      return "the first reference step";
    case AlignOn::kLevitate:
      return "the first LEVITATE tick";
    case AlignOn::kSwitch:
      return "the first controller switch";
    case AlignOn::kTrip:
      return "the first trip";
    case AlignOn::kStart:
      return "the first recorded tick";
  }
  return "?";
}

/// Index of the tick with `seq`, or the first one after it.
std::size_t index_of_seq(const PlantSeries& p, std::uint64_t seq) {
  return static_cast<std::size_t>(std::lower_bound(p.seq.begin(), p.seq.end(), seq) -
                                  p.seq.begin());
}

double align_time(const Recording& r, const Summary& s, AlignOn align) {
  const PlantSeries& p = r.plant;
  auto missing = [&](const char* what) {
    return NotARecording(r.path + ": has no " + std::string(what) +
                         " to align on (choose another with --align)");
  };
  if (p.size() < 2) throw NotARecording(r.path + ": holds no plant samples to compare");
  switch (align) {
    case AlignOn::kStart:
      return p.t_s.front();
    case AlignOn::kLevitate:
      for (std::size_t i = 0; i < p.size(); ++i) {
        if (p.plant_mode[i] == wire::PLANT_MODE_LEVITATE) return p.t_s[i];
      }
      throw missing("LEVITATE tick");
    case AlignOn::kStep:
      if (s.steps.empty()) throw missing("reference step");
      return s.steps.front().t_s;
    case AlignOn::kSwitch: {
      if (s.switches.empty()) throw missing("controller switch");
      const std::size_t i = index_of_seq(p, s.switches.front().seq);
      if (i >= p.size()) throw missing("controller switch");
      return p.t_s[i];
    }
    case AlignOn::kTrip:
      for (const auto& e : r.events) {
        if (e.kind() != wire::EVENT_TRIP) continue;
        const std::size_t i = index_of_seq(p, e.plant_seq());
        if (i < p.size()) return p.t_s[i];
      }
      throw missing("trip");
  }
  throw missing("event");
}

std::string shown(const std::string& value) {
  if (value.size() <= 60 && value.find('\n') == std::string::npos) return value;
  std::uint64_t h = 1469598103934665603ULL;  // FNV-1a 64: a stable digest to tell texts apart
  for (const unsigned char c : value) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  std::ostringstream out;
  out << "<" << value.size() << " bytes, fnv1a " << std::hex << std::setw(16) << std::setfill('0')
      << h << ">";
  return out.str();
}

std::vector<MetadataDifference> metadata_diff(const Recording& a, const Recording& b) {
  std::vector<MetadataDifference> out;
  std::set<std::string> records;
  for (const auto& [name, _] : a.metadata) records.insert(name);
  for (const auto& [name, _] : b.metadata) records.insert(name);
  static const std::map<std::string, std::map<std::string, std::string>> kNone;
  for (const auto& record : records) {
    // Counts of this very run and where a file was recovered from differ for every two runs.
    if (record == "recording_summary" || record == "recovery") continue;
    const auto ia = a.metadata.find(record);
    const auto ib = b.metadata.find(record);
    const std::map<std::string, std::string> none;
    const auto& ka = ia == a.metadata.end() ? none : ia->second;
    const auto& kb = ib == b.metadata.end() ? none : ib->second;
    std::set<std::string> keys;
    for (const auto& [k, _] : ka) keys.insert(k);
    for (const auto& [k, _] : kb) keys.insert(k);
    for (const auto& key : keys) {
      const auto va = ka.count(key) ? ka.at(key) : std::string("(absent)");
      const auto vb = kb.count(key) ? kb.at(key) : std::string("(absent)");
      if (va != vb) out.push_back({record, key, shown(va), shown(vb)});
    }
  }
  std::set<std::string> ids_a, ids_b;
  for (const auto& [k, id] : a.controller_ids) ids_a.insert(id);
  for (const auto& [k, id] : b.controller_ids) ids_b.insert(id);
  if (ids_a != ids_b) {
    auto text = [](const std::set<std::string>& ids) {
      std::string t;
      for (const auto& id : ids) t += (t.empty() ? "" : ",") + id;
      return t.empty() ? std::string("(none)") : t;
    };
    out.push_back({"controllers", "ids", text(ids_a), text(ids_b)});
  }
  return out;
}

struct Window {
  double start_s, end_s;  // aligned time
};

RunFigures figures_of(const Recording& r, const Summary& s, double align_t, double offset_s,
                      const Window& w) {
  RunFigures f;
  f.path = r.path;
  f.rig = s.rig;
  f.clock_mode = s.clock_mode;
  f.align_t_s = align_t;
  f.offset_s = offset_s;
  const PlantSeries& p = r.plant;
  const double t0 = align_t + offset_s;
  double sum_sq = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double tau = p.t_s[i] - t0;
    if (tau < w.start_s - 1e-9 || tau > w.end_s + 1e-9) continue;
    const std::string name = r.controller_name(p.active_key[i]);
    if (p.active_key[i] != 0 &&
        std::find(f.controllers.begin(), f.controllers.end(), name) == f.controllers.end())
      f.controllers.push_back(name);
    if (p.plant_mode[i] == wire::PLANT_MODE_LEVITATE) {
      const double e = p.gap(i) - p.reference(i);
      sum_sq += e * e;
      ++n;
    }
    for (int c = 0; c < p.channel_count; ++c) {
      f.peak_current_a = std::max(f.peak_current_a, std::abs(p.current(i, c)));
      f.peak_voltage_v = std::max(f.peak_voltage_v, std::abs(p.voltage(i, c)));
    }
  }
  f.rms_gap_error_m = n == 0 ? 0.0 : std::sqrt(sum_sq / static_cast<double>(n));
  for (const auto& step : s.steps) {
    const double tau = step.t_s - t0;
    if (tau < std::max(0.0, w.start_s) - 1e-9 || tau > w.end_s) continue;
    f.has_step = true;
    f.settling_time_s = step.metrics.settling_time_s;
    f.overshoot_fraction = step.metrics.overshoot_fraction;
    f.rise_time_s = step.metrics.rise_time_s;
    f.steady_state_error_m = step.metrics.steady_state_error;
    break;
  }
  f.deadline_misses = s.loop.deadline_misses;
  f.round_trip_p50_us = s.loop.round_trip_p50_us;
  f.round_trip_p99_us = s.loop.round_trip_p99_us;
  f.trips = s.trips;
  return f;
}

SignalComparison compare_signal(const Recording& a, double t0a, const Recording& b, double t0b,
                                const std::string& base, int channel, const Tolerance& tol,
                                const Window& w) {
  SignalComparison out;
  out.name = base + "_" + std::to_string(channel);
  out.tolerance = tol;
  const PlantSeries& pa = a.plant;
  const PlantSeries& pb = b.plant;
  const auto& va = series(pa, base);
  const auto& vb = series(pb, base);
  const auto ca = static_cast<std::size_t>(pa.channel_count);
  const auto cb = static_cast<std::size_t>(pb.channel_count);
  const auto ch = static_cast<std::size_t>(channel);
  double worst_excess = -1.0;
  std::size_t j = 0;
  for (std::size_t i = 0; i < pa.size(); ++i) {
    const double tau = pa.t_s[i] - t0a;
    if (tau < w.start_s - 1e-9 || tau > w.end_s + 1e-9) continue;
    // b at the same aligned time, linearly between its two neighbouring ticks.
    while (j + 1 < pb.size() && pb.t_s[j + 1] - t0b <= tau + 1e-9) ++j;
    if (j + 1 >= pb.size() && pb.t_s[j] - t0b < tau - 1e-9) break;
    double value_b = vb[j * cb + ch];
    const double tb = pb.t_s[j] - t0b;
    if (j + 1 < pb.size() && tau > tb + 1e-9) {
      const double tb1 = pb.t_s[j + 1] - t0b;
      const double weight = (tau - tb) / (tb1 - tb);
      value_b += weight * (vb[(j + 1) * cb + ch] - value_b);
    }
    const double value_a = va[i * ca + ch];
    const double diff = std::abs(value_b - value_a);
    const double allowed = std::max(tol.abs, tol.rel * std::abs(value_a));
    ++out.points;
    out.max_abs_diff = std::max(out.max_abs_diff, diff);
    if (std::abs(value_a) > 0)
      out.max_rel_diff = std::max(out.max_rel_diff, diff / std::abs(value_a));
    if (diff > allowed) ++out.outside;
    const double excess = diff - allowed;
    if (excess > worst_excess) {
      worst_excess = excess;
      out.worst_at_s = tau;
    }
  }
  out.pass = out.outside == 0 && out.points > 0;
  return out;
}

void add_metric(std::vector<MetricComparison>& out, const char* name, double a, double b,
                double floor, double rel) {
  MetricComparison m{name, a, b, true};
  if (std::isnan(a) || std::isnan(b)) {
    m.pass = std::isnan(a) && std::isnan(b);
  } else {
    m.pass = std::abs(b - a) <= std::max(floor, rel * std::abs(a));
  }
  out.push_back(m);
}

}  // namespace

std::map<std::string, Tolerance> default_tolerances() {
  return {{"gap_m", {2e-6, 0.0}},
          {"reference_m", {1e-7, 0.0}},
          {"coil_current_a", {0.01, 0.0}},
          {"applied_voltage_v", {0.1, 0.0}}};
}

AlignOn parse_align(const std::string& text) {
  if (text == "step") return AlignOn::kStep;
  if (text == "levitate") return AlignOn::kLevitate;
  if (text == "switch") return AlignOn::kSwitch;
  if (text == "trip") return AlignOn::kTrip;
  if (text == "start") return AlignOn::kStart;
  throw std::invalid_argument("--align " + text +
                              ": expected step, levitate, switch, trip or start");
}

void parse_tolerance(const std::string& text, std::map<std::string, Tolerance>& tolerances) {
  const auto eq = text.find('=');
  auto bad = [&] {
    return std::invalid_argument("--tol " + text +
                                 ": expected SIGNAL=ABS[,REL] with SIGNAL one of gap, reference, "
                                 "current, voltage (or gap_m, …)");
  };
  if (eq == std::string::npos) throw bad();
  std::string name = text.substr(0, eq);
  static const std::map<std::string, std::string> kShort = {{"gap", "gap_m"},
                                                            {"reference", "reference_m"},
                                                            {"current", "coil_current_a"},
                                                            {"voltage", "applied_voltage_v"}};
  if (kShort.count(name)) name = kShort.at(name);
  if (!tolerances.count(name)) throw bad();
  const std::string values = text.substr(eq + 1);
  const auto comma = values.find(',');
  try {
    std::size_t used = 0;
    Tolerance t;
    const std::string abs_text = values.substr(0, comma);
    t.abs = std::stod(abs_text, &used);
    if (used != abs_text.size()) throw bad();
    if (comma != std::string::npos) {
      const std::string rel_text = values.substr(comma + 1);
      t.rel = std::stod(rel_text, &used);
      if (used != rel_text.size()) throw bad();
    }
    if (!(t.abs >= 0) || !(t.rel >= 0)) throw bad();
    tolerances[name] = t;
  } catch (const std::invalid_argument&) {
    throw bad();
  } catch (const std::out_of_range&) {
    throw bad();
  }
}

Comparison compare_runs(const std::vector<const Recording*>& runs, const CompareOptions& options) {
  if (runs.size() < 2) throw NotARecording("compare: give at least two recordings");
  Comparison c;
  c.align = align_name(options.align);
  std::vector<Summary> summaries;
  std::vector<double> t0;  // plant time of each run's aligned zero
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const Recording& r = *runs[k];
    summaries.push_back(summarise(r));
    const Summary& s = summaries.back();
    if (k > 0) {
      const Summary& base = summaries.front();
      if (s.rig != base.rig) {
        throw NotARecording("compare: runs of different rigs: " + runs[0]->path + " is '" +
                            base.rig + "', " + r.path + " is '" + s.rig + "'");
      }
      if (r.plant.channel_count != runs[0]->plant.channel_count) {
        throw NotARecording("compare: " + r.path + " has " + std::to_string(r.plant.channel_count) +
                            " channel(s), " + runs[0]->path + " " +
                            std::to_string(runs[0]->plant.channel_count));
      }
    }
    const double offset =
        k == 0 || k - 1 >= options.offsets_s.size() ? 0.0 : options.offsets_s[k - 1];
    t0.push_back(align_time(r, s, options.align) + offset);
  }
  Window w{-std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  for (std::size_t k = 0; k < runs.size(); ++k) {
    w.start_s = std::max(w.start_s, runs[k]->plant.t_s.front() - t0[k]);
    w.end_s = std::min(w.end_s, runs[k]->plant.t_s.back() - t0[k]);
  }
  w.start_s = std::max(w.start_s, -options.pre_s) + 0.0;  // + 0.0: -0 becomes 0
  if (options.window_s > 0) w.end_s = std::min(w.end_s, options.window_s);
  if (!(w.end_s > w.start_s)) {
    throw NotARecording("compare: the aligned runs do not overlap in time (check --offset)");
  }
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const double offset = t0[k] - align_time(*runs[k], summaries[k], options.align);
    c.runs.push_back(figures_of(*runs[k], summaries[k], t0[k] - offset, offset, w));
  }
  for (std::size_t k = 1; k < runs.size(); ++k) {
    RunComparison rc;
    rc.window_start_s = w.start_s;
    rc.window_end_s = w.end_s;
    for (const char* base : kSignals) {
      for (int ch = 0; ch < runs[0]->plant.channel_count; ++ch) {
        rc.signals.push_back(compare_signal(*runs[0], t0[0], *runs[k], t0[k], base, ch,
                                            options.tolerances.at(base), w));
      }
    }
    const RunFigures& a = c.runs[0];
    const RunFigures& b = c.runs[k];
    const double rel = options.metric_rel;
    if (a.has_step != b.has_step) {
      rc.metrics.push_back({"step", a.has_step ? 1.0 : 0.0, b.has_step ? 1.0 : 0.0, false});
    } else if (a.has_step) {
      add_metric(rc.metrics, "settling_time_s", a.settling_time_s, b.settling_time_s, 1e-3, rel);
      add_metric(rc.metrics, "overshoot_fraction", a.overshoot_fraction, b.overshoot_fraction,
                 0.005, rel);
      add_metric(rc.metrics, "rise_time_s", a.rise_time_s, b.rise_time_s, 1e-3, rel);
      add_metric(rc.metrics, "steady_state_error_m", a.steady_state_error_m, b.steady_state_error_m,
                 1e-6, rel);
    }
    add_metric(rc.metrics, "rms_gap_error_m", a.rms_gap_error_m, b.rms_gap_error_m, 1e-6, rel);
    add_metric(rc.metrics, "peak_current_a", a.peak_current_a, b.peak_current_a, 0.01, rel);
    add_metric(rc.metrics, "peak_voltage_v", a.peak_voltage_v, b.peak_voltage_v, 0.1, rel);
    add_metric(rc.metrics, "trips", static_cast<double>(a.trips.size()),
               static_cast<double>(b.trips.size()), 0.0, 0.0);
    rc.metadata = metadata_diff(*runs[0], *runs[k]);
    // The controller in charge at the event, and its YAML (controller/info, recorded as
    // "controller/<id>"): a changed gain under the same id shows here.
    const std::string id_a = a.controllers.empty() ? "(none)" : a.controllers.front();
    const std::string id_b = b.controllers.empty() ? "(none)" : b.controllers.front();
    auto yaml_of = [](const Recording& r, const std::string& id) {
      const auto it = r.metadata.find("controller/" + id);
      if (it == r.metadata.end() || !it->second.count("yaml")) return std::string("(not recorded)");
      return it->second.at("yaml");
    };
    if (id_a != id_b) rc.metadata.push_back({"active controller", "id", id_a, id_b});
    const std::string yaml_a = yaml_of(*runs[0], id_a), yaml_b = yaml_of(*runs[k], id_b);
    if (yaml_a != yaml_b) {
      rc.metadata.push_back({"active controller", "yaml", shown(yaml_a), shown(yaml_b)});
    }
    for (const auto& s : rc.signals) rc.agree = rc.agree && s.pass;
    for (const auto& m : rc.metrics) rc.agree = rc.agree && m.pass;
    c.agree = c.agree && rc.agree;
    c.against_baseline.push_back(std::move(rc));
  }
  return c;
}

Comparison compare_runs(const std::vector<Recording>& runs, const CompareOptions& options) {
  std::vector<const Recording*> pointers;
  for (const auto& r : runs) pointers.push_back(&r);
  return compare_runs(pointers, options);
}

std::string format_comparison_text(const Comparison& c) {
  std::ostringstream out;
  out << "aligned on " << c.align << "\n\n";
  // Side by side: one column per run.
  std::vector<std::vector<std::string>> rows;
  auto num = [](double v, int precision) {
    if (std::isnan(v)) return std::string("-");
    std::ostringstream s;
    s << std::setprecision(precision) << v + 0.0;  // + 0.0: no "-0"
    return s.str();
  };
  std::vector<std::string> header{""};
  for (std::size_t k = 0; k < c.runs.size(); ++k) {
    header.push_back(k == 0 ? "baseline" : "run " + std::to_string(k));
  }
  rows.push_back(header);
  auto row = [&](const std::string& name, auto value) {
    std::vector<std::string> r{name};
    for (const auto& f : c.runs) r.push_back(value(f));
    rows.push_back(r);
  };
  row("file", [](const RunFigures& f) { return f.path; });
  row("clock", [](const RunFigures& f) { return f.clock_mode; });
  row("controllers", [](const RunFigures& f) {
    std::string t;
    for (const auto& id : f.controllers) t += (t.empty() ? "" : ",") + id;
    return t.empty() ? std::string("-") : t;
  });
  row("settling [s]", [&](const RunFigures& f) {
    return f.has_step ? num(f.settling_time_s, 4) : std::string("-");
  });
  row("overshoot [%]", [&](const RunFigures& f) {
    return f.has_step ? num(100 * f.overshoot_fraction, 3) : std::string("-");
  });
  row("rise [s]",
      [&](const RunFigures& f) { return f.has_step ? num(f.rise_time_s, 4) : std::string("-"); });
  row("steady-state error [um]", [&](const RunFigures& f) {
    return f.has_step ? num(1e6 * f.steady_state_error_m, 3) : std::string("-");
  });
  row("RMS gap error [um]", [&](const RunFigures& f) { return num(1e6 * f.rms_gap_error_m, 3); });
  row("peak current [A]", [&](const RunFigures& f) { return num(f.peak_current_a, 4); });
  row("peak voltage [V]", [&](const RunFigures& f) { return num(f.peak_voltage_v, 4); });
  row("deadline misses", [](const RunFigures& f) { return std::to_string(f.deadline_misses); });
  row("round trip p50/p99 [us]", [&](const RunFigures& f) {
    return num(f.round_trip_p50_us, 3) + "/" + num(f.round_trip_p99_us, 3);
  });
  row("trips", [](const RunFigures& f) {
    std::string t;
    for (const auto& trip : f.trips) t += (t.empty() ? "" : "; ") + trip;
    return t.empty() ? std::string("none") : t;
  });
  std::vector<std::size_t> width(header.size(), 0);
  for (const auto& r : rows) {
    for (std::size_t i = 0; i < r.size(); ++i) width[i] = std::max(width[i], r[i].size());
  }
  for (const auto& r : rows) {
    for (std::size_t i = 0; i < r.size(); ++i) {
      out << r[i];
      if (i + 1 < r.size()) out << std::string(width[i] - r[i].size() + 2, ' ');
    }
    out << "\n";
  }
  for (std::size_t k = 0; k < c.against_baseline.size(); ++k) {
    const RunComparison& rc = c.against_baseline[k];
    out << "\nrun " << k + 1 << " against the baseline, aligned time " << num(rc.window_start_s, 4)
        << " .. " << num(rc.window_end_s, 4) << " s: " << (rc.agree ? "AGREE" : "DIFFER") << "\n";
    for (const auto& s : rc.signals) {
      out << "  " << (s.pass ? "pass " : "FAIL ") << std::left << std::setw(20) << s.name
          << std::right << " max |diff| " << num(s.max_abs_diff, 4) << " (tolerance "
          << num(s.tolerance.abs, 3) << " abs, " << num(s.tolerance.rel, 3) << " rel)";
      if (!s.pass) {
        out << ", " << s.outside << " of " << s.points << " points outside, worst at "
            << num(s.worst_at_s, 5) << " s";
      }
      out << "\n";
    }
    for (const auto& m : rc.metrics) {
      out << "  " << (m.pass ? "pass " : "FAIL ") << std::left << std::setw(20) << m.name
          << std::right << " " << num(m.a, 5) << " -> " << num(m.b, 5) << "\n";
    }
    if (rc.metadata.empty()) out << "  metadata: the same\n";
    for (const auto& d : rc.metadata) {
      out << "  metadata " << d.record << "." << d.key << ": " << d.a << " -> " << d.b << "\n";
    }
  }
  out << "\n" << (c.agree ? "runs agree within tolerances" : "runs DIFFER") << "\n";
  return out.str();
}

std::string format_comparison_json(const Comparison& c) {
  nlohmann::json j;
  j["align"] = c.align;
  j["agree"] = c.agree;
  auto number = [](double v) {
    return std::isnan(v) ? nlohmann::json(nullptr) : nlohmann::json(v);
  };
  for (const auto& f : c.runs) {
    nlohmann::json r;
    r["file"] = f.path;
    r["rig"] = f.rig;
    r["clock_mode"] = f.clock_mode;
    r["controllers"] = f.controllers;
    r["align_t_s"] = f.align_t_s;
    if (f.has_step) {
      r["settling_time_s"] = number(f.settling_time_s);
      r["overshoot_fraction"] = number(f.overshoot_fraction);
      r["rise_time_s"] = number(f.rise_time_s);
      r["steady_state_error_m"] = number(f.steady_state_error_m);
    }
    r["rms_gap_error_m"] = f.rms_gap_error_m;
    r["peak_current_a"] = f.peak_current_a;
    r["peak_voltage_v"] = f.peak_voltage_v;
    r["deadline_misses"] = f.deadline_misses;
    r["round_trip_p50_us"] = f.round_trip_p50_us;
    r["round_trip_p99_us"] = f.round_trip_p99_us;
    r["trips"] = f.trips;
    j["runs"].push_back(r);
  }
  for (const auto& rc : c.against_baseline) {
    nlohmann::json r;
    r["agree"] = rc.agree;
    r["window_s"] = {rc.window_start_s, rc.window_end_s};
    for (const auto& s : rc.signals) {
      r["signals"].push_back({{"name", s.name},
                              {"pass", s.pass},
                              {"points", s.points},
                              {"outside", s.outside},
                              {"max_abs_diff", s.max_abs_diff},
                              {"max_rel_diff", s.max_rel_diff},
                              {"worst_at_s", s.worst_at_s},
                              {"abs_tol", s.tolerance.abs},
                              {"rel_tol", s.tolerance.rel}});
    }
    for (const auto& m : rc.metrics) {
      r["metrics"].push_back(
          {{"name", m.name}, {"baseline", number(m.a)}, {"run", number(m.b)}, {"pass", m.pass}});
    }
    r["metadata"] = nlohmann::json::array();
    for (const auto& d : rc.metadata) {
      r["metadata"].push_back(
          {{"record", d.record}, {"key", d.key}, {"baseline", d.a}, {"run", d.b}});
    }
    j["against_baseline"].push_back(r);
  }
  return j.dump(2) + "\n";
}

std::string comparison_svg(const std::vector<Recording>& runs, const Comparison& c, int width_px,
                           int height_px) {
  static const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c",
                                   "#9467bd", "#ff7f0e", "#8c564b"};
  std::ostringstream out;
  out << "<svg xmlns='http://www.w3.org/2000/svg' width='" << width_px << "' height='" << height_px
      << "' font-family='sans-serif'>\n<rect width='100%' height='100%' fill='white'/>\n";
  const double left = 80, right = 20, top = 40, gap = 40;
  const double panel_h = (height_px - top - gap - 40 - 13 * static_cast<double>(runs.size())) / 2.0;
  const double plot_w = width_px - left - right;
  const auto& window = c.against_baseline.front();
  const double t_min = window.window_start_s, t_max = window.window_end_s;
  // Ranges over the window, every run.
  double g_lo = 1e300, g_hi = -1e300, v_lo = 1e300, v_hi = -1e300;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const PlantSeries& p = runs[k].plant;
    const double t0 = c.runs[k].align_t_s + c.runs[k].offset_s;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double tau = p.t_s[i] - t0;
      if (tau < t_min || tau > t_max) continue;
      g_lo = std::min({g_lo, p.gap(i) * 1e3, p.reference(i) * 1e3});
      g_hi = std::max({g_hi, p.gap(i) * 1e3, p.reference(i) * 1e3});
      v_lo = std::min(v_lo, p.voltage(i));
      v_hi = std::max(v_hi, p.voltage(i));
    }
  }
  pad_range(g_lo, g_hi);
  pad_range(v_lo, v_hi);
  const double lower_y0 = top + panel_h + gap;
  const SvgPanel upper{left, top, plot_w, panel_h, t_min, t_max, g_lo, g_hi};
  const SvgPanel lower{left, lower_y0, plot_w, panel_h, t_min, t_max, v_lo, v_hi};
  auto px = [&](double t) { return upper.px(t); };
  svg_axes(out, upper, "gap [mm]");
  svg_axes(out, lower, "voltage [V]");
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const PlantSeries& p = runs[k].plant;
    const double t0 = c.runs[k].align_t_s + c.runs[k].offset_s;
    const char* colour = kColours[k % 6];
    for (int which = 0; which < 2; ++which) {
      svg_trace(
          out, which == 0 ? upper : lower, p.size(),
          [&](std::size_t i, double& t, double& v) {
            t = p.t_s[i] - t0;
            v = which == 0 ? p.gap(i) * 1e3 : p.voltage(i);
            return t >= t_min && t <= t_max;
          },
          colour, "opacity='0.8'");
    }
    // Events of this run: switches and trips, in its colour.
    const Summary s = summarise(runs[k]);
    auto marker = [&](double tau, const std::string& label) {
      if (tau < t_min || tau > t_max) return;
      const double x = px(tau);
      out << "<line x1='" << x << "' x2='" << x << "' y1='" << top << "' y2='" << lower_y0 + panel_h
          << "' stroke='" << colour << "' stroke-dasharray='4 3'/>\n"
          << "<text x='" << x + 3 << "' y='" << top + 12 + 12 * static_cast<double>(k)
          << "' font-size='11' fill='" << colour << "'>" << label << "</text>\n";
    };
    for (const auto& step : s.steps) marker(step.t_s - t0, "step");
    for (const auto& sw : s.switches) {
      const std::size_t i = index_of_seq(p, sw.seq);
      if (i < p.size()) marker(p.t_s[i] - t0, "switch to " + sw.to);
    }
    for (const auto& e : runs[k].events) {
      if (e.kind() != wire::EVENT_TRIP) continue;
      const std::size_t i = index_of_seq(p, e.plant_seq());
      if (i < p.size()) marker(p.t_s[i] - t0, "trip");
    }
    out << "<text x='" << left << "' y='" << height_px - 34 + 13 * static_cast<double>(k)
        << "' font-size='11' fill='" << colour << "'>"
        << (k == 0 ? "baseline: " : "run " + std::to_string(k) + ": ") << runs[k].path
        << "</text>\n";
  }
  for (int i = 0; i <= 5; ++i) {
    const double t = t_min + (t_max - t_min) * i / 5.0;
    out << "<text x='" << px(t) << "' y='" << lower_y0 + panel_h + 14
        << "' font-size='11' text-anchor='middle'>" << std::round(t * 1000) / 1000 << " s</text>\n";
  }
  out << "<text x='" << left << "' y='22' font-size='14'>aligned on " << c.align << " — "
      << (c.agree ? "agree" : "DIFFER") << "</text>\n</svg>\n";
  return out.str();
}

}  // namespace maglev::review
