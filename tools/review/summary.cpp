#include "tools/review/summary.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

namespace maglev::review {

namespace wire = transport::wire;

namespace {
constexpr double kStepThreshold_m = 5e-6;
constexpr double kMaxStepWindow_s = 1.0;

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}
}  // namespace

Summary summarise(const Recording& r) {
  Summary s;
  s.path = r.path;
  s.rig = r.info ? std::string(r.info->rig()) : "?";
  s.clock_mode = r.info ? std::string(r.info->mode()) : "?";
  const PlantSeries& p = r.plant;
  s.samples = p.size();
  s.missing_samples = r.missing_samples;
  s.seq_gaps = r.seq_gaps;
  if (p.size() >= 2) s.duration_s = p.t_s.back() - p.t_s.front();

  for (std::size_t i = 1; i < p.size(); ++i) {
    const bool levitating = p.plant_mode[i] == wire::PLANT_MODE_LEVITATE;
    if (levitating && std::abs(p.reference(i) - p.reference(i - 1)) > kStepThreshold_m) {
      // The window ends at the next step, a mode change or kMaxStepWindow_s.
      std::size_t end = i + 1;
      while (end < p.size() && p.plant_mode[end] == wire::PLANT_MODE_LEVITATE &&
             std::abs(p.reference(end) - p.reference(end - 1)) <= kStepThreshold_m &&
             p.t_s[end] - p.t_s[i] < kMaxStepWindow_s) {
        ++end;
      }
      if (end - i < 10) continue;
      std::vector<double> t(p.t_s.begin() + static_cast<std::ptrdiff_t>(i),
                            p.t_s.begin() + static_cast<std::ptrdiff_t>(end));
      std::vector<double> y;
      for (std::size_t j = i; j < end; ++j) y.push_back(p.gap(j));
      StepReport step;
      step.seq = p.seq[i];
      step.t_s = p.t_s[i];
      step.from_m = p.reference(i - 1);
      step.to_m = p.reference(i);
      step.controller = r.controller_name(p.active_key[i]);
      step.metrics = analyse_step(t, y, step.from_m, step.to_m);
      s.steps.push_back(step);
    }
    if (p.active_key[i] != p.active_key[i - 1] && p.active_key[i] != 0 &&
        p.active_key[i - 1] != 0) {
      SwitchReport sw;
      sw.seq = p.seq[i];
      sw.from = r.controller_name(p.active_key[i - 1]);
      sw.to = r.controller_name(p.active_key[i]);
      sw.voltage_jump_v = std::abs(p.voltage(i) - p.voltage(i - 1));
      sw.contiguous = p.seq[i] == p.seq[i - 1] + 1;
      s.switches.push_back(sw);
    }
  }

  std::vector<double> p50s;
  for (const auto& st : r.stats) {
    if (st.round_trip_p50_ns() > 0) p50s.push_back(st.round_trip_p50_ns());
    s.loop.round_trip_p99_us = std::max(s.loop.round_trip_p99_us, st.round_trip_p99_ns() * 1e-3);
    s.loop.round_trip_max_us = std::max(s.loop.round_trip_max_us, st.round_trip_max_ns() * 1e-3);
    s.loop.lateness_max_us = std::max(s.loop.lateness_max_us, st.lateness_max_ns() * 1e-3);
  }
  s.loop.round_trip_p50_us = median(p50s) * 1e-3;
  if (!r.stats.empty()) {
    const auto& last = r.stats.back();
    s.loop.ticks = last.ticks_total();
    s.loop.deadline_misses = last.deadline_misses_total();
    s.loop.guard_engagements = last.guard_engagements();
    s.loop.commands_ignored = last.commands_ignored_unknown();
    s.loop.trace_dropped = last.trace_dropped_total();
  }
  for (const auto& e : r.events) {
    if (e.kind() == wire::EVENT_TRIP) s.trips.push_back(e.text().to_string());
    if (e.kind() == wire::EVENT_NOTE) {
      s.notes.push_back(e.subject().to_string() + ": " + e.text().to_string());
    }
  }
  if (r.info) s.scenario = r.info->scenario_name().to_string();
  if (const auto it = r.metadata.find("software"); it != r.metadata.end()) {
    const auto& m = it->second;
    s.software = (m.count("name") ? m.at("name") : std::string("?")) + " " +
                 (m.count("version") ? m.at("version") : std::string("?"));
  }
  if (const auto it = r.metadata.find("experiment"); it != r.metadata.end()) {
    if (it->second.count("operator")) s.operator_name = it->second.at("operator");
    if (it->second.count("tags")) s.tags = it->second.at("tags");
  }
  return s;
}

std::string format_text(const Summary& s) {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(3);
  out << "recording   " << s.path << "\n";
  out << "rig         " << s.rig << " (" << s.clock_mode << " clock), " << s.duration_s
      << " s plant time, " << s.samples << " samples, " << s.missing_samples << " lost ("
      << s.seq_gaps << " gaps)\n";
  if (!s.scenario.empty()) out << "scenario    " << s.scenario << "\n";
  for (const auto& st : s.steps) {
    out.precision(3);
    out << "step        " << st.from_m * 1e3 << " -> " << st.to_m * 1e3 << " mm at t = " << st.t_s
        << " s (" << st.controller << "): ";
    if (st.metrics.settled) {
      out << "2 % settling " << st.metrics.settling_time_s << " s";
    } else {
      out << "not settled within the window";
    }
    out.precision(2);
    out << ", overshoot " << st.metrics.overshoot_fraction * 100 << " %, rise "
        << st.metrics.rise_time_s * 1e3 << " ms, steady-state error "
        << st.metrics.steady_state_error * 1e6 << " um\n";
  }
  out.precision(3);
  for (const auto& sw : s.switches) {
    out << "switch      " << sw.from << " -> " << sw.to << " at seq " << sw.seq << ", voltage jump "
        << sw.voltage_jump_v << " V, " << (sw.contiguous ? "no tick skipped" : "TICKS SKIPPED")
        << "\n";
  }
  out.precision(1);
  out << "loop        " << s.loop.ticks << " ticks, " << s.loop.deadline_misses
      << " deadline misses, round trip p50 " << s.loop.round_trip_p50_us << " us, p99 "
      << s.loop.round_trip_p99_us << " us, max " << s.loop.round_trip_max_us
      << " us; guard engaged " << s.loop.guard_engagements << "x, trace drops "
      << s.loop.trace_dropped << "\n";
  if (s.trips.empty()) {
    out << "trips       none\n";
  } else {
    for (const auto& t : s.trips) out << "trip        " << t << "\n";
  }
  if (!s.operator_name.empty() || !s.tags.empty()) {
    out << "experiment  operator " << (s.operator_name.empty() ? "-" : s.operator_name) << ", tags "
        << (s.tags.empty() ? "-" : s.tags) << "\n";
  }
  for (const auto& n : s.notes) out << "note        " << n << "\n";
  if (!s.software.empty()) out << "software    " << s.software << "\n";
  return out.str();
}

std::string format_json(const Summary& s) {
  nlohmann::json j;
  j["path"] = s.path;
  j["rig"] = s.rig;
  j["clock_mode"] = s.clock_mode;
  j["scenario"] = s.scenario;
  j["duration_s"] = s.duration_s;
  j["samples"] = s.samples;
  j["missing_samples"] = s.missing_samples;
  j["seq_gaps"] = s.seq_gaps;
  j["steps"] = nlohmann::json::array();
  for (const auto& st : s.steps) {
    j["steps"].push_back(
        {{"seq", st.seq},
         {"t_s", st.t_s},
         {"from_m", st.from_m},
         {"to_m", st.to_m},
         {"controller", st.controller},
         {"settled", st.metrics.settled},
         {"settling_time_s", st.metrics.settled ? st.metrics.settling_time_s : -1.0},
         {"overshoot_fraction", st.metrics.overshoot_fraction},
         {"rise_time_s", st.metrics.rise_time_s},
         {"steady_state_error_m", st.metrics.steady_state_error}});
  }
  j["switches"] = nlohmann::json::array();
  for (const auto& sw : s.switches) {
    j["switches"].push_back({{"seq", sw.seq},
                             {"from", sw.from},
                             {"to", sw.to},
                             {"voltage_jump_v", sw.voltage_jump_v},
                             {"contiguous", sw.contiguous}});
  }
  j["loop"] = nlohmann::json::parse(format_loop_json(s.loop));
  j["trips"] = s.trips;
  j["notes"] = s.notes;
  j["operator"] = s.operator_name;
  j["tags"] = s.tags;
  j["software"] = s.software;
  return j.dump(2);
}

std::string format_loop_json(const LoopReport& loop) {
  return nlohmann::json{{"ticks", loop.ticks},
                        {"deadline_misses", loop.deadline_misses},
                        {"guard_engagements", loop.guard_engagements},
                        {"trace_dropped", loop.trace_dropped},
                        {"round_trip_p50_us", loop.round_trip_p50_us},
                        {"round_trip_p99_us", loop.round_trip_p99_us},
                        {"round_trip_max_us", loop.round_trip_max_us},
                        {"lateness_max_us", loop.lateness_max_us}}
      .dump();
}

}  // namespace maglev::review
