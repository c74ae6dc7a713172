#include "tools/experiment/report.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "config/controller_config.h"
#include "config/rig_config.h"
#include "tools/review/sensitivity.h"
#include "tools/review/sensitivity_model.h"
#include "tools/review/step_metrics.h"
#include "tools/review/summary.h"
#include "tools/review/svg_panel.h"

namespace maglev::experiment {
namespace {

namespace wire = transport::wire;
using review::PlantSeries;

/// A reference jump larger than this in one tick is a step (the supervisor steps, it does not
/// ramp); the same threshold as maglev-review's summary.
constexpr double kStepThreshold_m = 5e-6;

std::size_t index_of_seq(const PlantSeries& p, std::uint64_t seq) {
  return static_cast<std::size_t>(std::lower_bound(p.seq.begin(), p.seq.end(), seq) -
                                  p.seq.begin());
}

double value_of(const PlantSeries& p, const std::string& signal, std::size_t i, int c) {
  if (signal == "gap_m") return p.gap(i, c);
  if (signal == "gap_error_m") return p.gap(i, c) - p.reference(i, c);
  if (signal == "coil_current_a") return p.current(i, c);
  return p.voltage(i, c);
}

/// The labels' ticks in order, for "the response ends at the next labelled step".
std::uint64_t next_label_after(const std::map<std::string, std::uint64_t>& labels,
                               std::uint64_t seq) {
  std::uint64_t next = ~0ull;
  for (const auto& [name, s] : labels) {
    if (s > seq) next = std::min(next, s);
  }
  return next;
}

void measure_step(ReportRow& row, const PlantSeries& p, std::uint64_t label, std::uint64_t next) {
  const ReportItem& item = *row.item;
  const int c = item.channel;
  std::size_t i = std::max<std::size_t>(index_of_seq(p, label), 1);
  while (i < p.size() && std::abs(p.reference(i, c) - p.reference(i - 1, c)) <= kStepThreshold_m)
    ++i;
  if (i >= p.size()) {
    row.why_not = "no reference step recorded after tick " + std::to_string(label);
    return;
  }
  std::size_t end = i + 1;
  while (end < p.size() && p.plant_mode[end] == wire::PLANT_MODE_LEVITATE &&
         std::abs(p.reference(end, c) - p.reference(end - 1, c)) <= kStepThreshold_m &&
         p.seq[end] < next)
    ++end;
  std::vector<double> t, y;
  for (std::size_t j = i; j < end; ++j) {
    t.push_back(p.t_s[j] - p.t_s[i]);
    y.push_back(p.gap(j, c));
  }
  const auto m =
      review::analyse_step(t, y, p.reference(i - 1, c), p.reference(i, c), item.band_fraction);
  if (item.quantity == "settling_time_s") {
    if (!m.settled) {
      row.why_not = "did not settle within the " + std::to_string(t.back()) + " s recorded";
      return;
    }
    row.ours = m.settling_time_s;
  } else if (item.quantity == "overshoot_pct") {
    row.ours = 100.0 * m.overshoot_fraction;
  } else if (item.quantity == "rise_time_s") {
    row.ours = m.rise_time_s;
  } else {
    row.ours = m.steady_state_error;
  }
  row.measured = true;
}

void measure_switch(ReportRow& row, const review::Recording& r, std::uint64_t label) {
  const auto summary = review::summarise(r);
  for (const auto& sw : summary.switches) {
    if (sw.seq + 1 < label) continue;  // the label is the tick the request was accepted at
    row.ours = sw.voltage_jump_v;
    row.measured = true;
    if (!sw.contiguous) {
      row.measured = false;
      row.why_not = "the ticks around the switch are not both recorded";
    }
    return;
  }
  row.why_not = "no controller switch recorded after tick " + std::to_string(label);
}

void measure_window(ReportRow& row, const PlantSeries& p, std::uint64_t label, double ts) {
  const ReportItem& item = *row.item;
  const auto first = label + static_cast<std::uint64_t>(std::llround(item.after_s / ts));
  const auto count = static_cast<std::uint64_t>(std::llround(item.for_s / ts));
  const std::size_t i0 = index_of_seq(p, first);
  if (i0 + count > p.size() || p.seq[i0] != first || p.seq[i0 + count - 1] != first + count - 1) {
    row.why_not = "ticks " + std::to_string(first) + ".." + std::to_string(first + count - 1) +
                  " are not all in the recording";
    return;
  }
  std::vector<double> x(count);
  for (std::size_t k = 0; k < count; ++k) {
    if (p.plant_mode[i0 + k] != wire::PLANT_MODE_LEVITATE) {
      row.why_not = "the window leaves levitation at tick " + std::to_string(p.seq[i0 + k]);
      return;
    }
    x[k] = value_of(p, item.quantity, i0 + k, item.channel);
  }
  double mean = 0;
  for (double v : x) mean += v;
  mean /= static_cast<double>(count);
  double var = 0, lo = x[0], hi = x[0], ms = 0;
  for (double v : x) {
    var += (v - mean) * (v - mean);
    ms += v * v;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  switch (item.statistic) {
    case ReportItem::Statistic::kMean:
      row.ours = mean;
      break;
    case ReportItem::Statistic::kStd:
      row.ours = std::sqrt(var / static_cast<double>(count));
      break;
    case ReportItem::Statistic::kRms:
      row.ours = std::sqrt(ms / static_cast<double>(count));
      break;
    case ReportItem::Statistic::kPeakToPeak:
      row.ours = hi - lo;
      break;
    case ReportItem::Statistic::kAmplitude: {
      // One DFT line under a Hann window (leakage from other lines stays below 1 %, whatever
      // the window's length in periods), scaled so a sine of amplitude A reads A.
      std::complex<double> sum = 0;
      double weights = 0;
      const double w = 2 * std::numbers::pi * item.frequency_hz * ts;
      for (std::size_t k = 0; k < count; ++k) {
        const double hann = 0.5 - 0.5 * std::cos(2 * std::numbers::pi * static_cast<double>(k) /
                                                 static_cast<double>(count));
        sum += hann * (x[k] - mean) * std::polar(1.0, -w * static_cast<double>(k));
        weights += hann;
      }
      row.ours = 2.0 * std::abs(sum) / weights;
      break;
    }
  }
  row.measured = true;
}

std::string number(double v, int digits = 4) {
  if (!std::isfinite(v)) return "—";
  // Rounding noise of an exact result (1e-13 % overshoot) reads as what it is: nothing.
  if (std::abs(v) < 1e-9) return "0";
  std::ostringstream out;
  out << std::setprecision(digits) << v;
  return out.str();
}

std::string tolerance_text(const ReportItem& item) {
  if (item.tolerance) return "±" + number(*item.tolerance, 3);
  if (item.tolerance_pct) return "±" + number(*item.tolerance_pct, 3) + " %";
  return "—";
}

std::string verdict(const ReportRow& row) {
  if (!row.measured) return "NOT MEASURED";
  if (!row.within) return "";
  return *row.within ? "within" : "OUTSIDE";
}

void measure_sensitivity(ReportRow& row, const ExperimentFile& e, const review::Recording& r,
                         std::map<std::string, std::string>& figures) {
  const ReportItem& item = *row.item;
  try {
    review::SensitivityOptions options;
    options.channel = item.channel;
    const auto estimate = review::estimate_sensitivity(r, options);
    std::optional<review::SensitivityPrediction> model;
    if (!item.model_controller.empty()) {
      const auto rig = config::load_rig(e.rig_path);
      for (const auto& path : e.controller_paths) {
        const auto controller = config::load_controller(path);
        if (controller.id != item.model_controller) continue;
        model =
            review::predict_sensitivity(rig, controller, estimate.injected_channel,
                                        estimate.frequency_hz, estimate.frequency_hz.front() / 2.0);
      }
    }
    const bool peak = item.quantity == "peak_sensitivity";
    row.ours = peak ? estimate.peak : estimate.peak_hz;
    row.note = std::string("zone ") + core::design::to_string(estimate.zone);
    if (model) {
      row.reference = peak ? model->margins.peak_sensitivity
                           : model->margins.peak_sensitivity_rad_s / (2 * std::numbers::pi);
      row.note += std::string(", model zone ") + core::design::to_string(model->margins.zone);
      if (model->margins.zone != estimate.zone) row.within = false;
    }
    row.note += ", " + std::to_string(estimate.periods_used) + " periods";
    figures["sensitivity_ch" + std::to_string(item.channel) + ".svg"] =
        review::sensitivity_svg(estimate, model ? &*model : nullptr);
    row.measured = true;
  } catch (const std::exception& error) {
    row.why_not = error.what();
  }
}

}  // namespace

ExperimentReport measure(const ExperimentFile& e, const review::Recording& r,
                         const std::map<std::string, std::uint64_t>& labels) {
  ExperimentReport report;
  report.samples = r.plant.size();
  report.missing_samples = r.missing_samples;
  for (const auto& t : review::summarise(r).trips) report.trips.push_back(t);
  const double ts = r.info ? r.info->sample_period_s() : 1e-4;
  for (const auto& item : e.report) {
    ReportRow row;
    row.item = &item;
    const auto label = labels.find(item.label);
    if (label == labels.end()) {
      row.why_not = "the run never reached '" + item.label + "'";
    } else if (item.source == ReportItem::Source::kStep) {
      measure_step(row, r.plant, label->second, next_label_after(labels, label->second));
    } else if (item.source == ReportItem::Source::kSwitch) {
      measure_switch(row, r, label->second);
    } else if (item.source == ReportItem::Source::kSensitivity) {
      measure_sensitivity(row, e, r, report.figures);
    } else {
      measure_window(row, r.plant, label->second, ts);
    }
    if (row.measured) {
      row.ours *= item.scale;
      if (item.paper) row.reference = *item.paper;
      if (row.reference) row.difference = row.ours - *row.reference;
      const bool zone_ok = !row.within || *row.within;  // a sensitivity row's zones
      if (item.tolerance) row.within = zone_ok && std::abs(*row.difference) <= *item.tolerance;
      if (item.tolerance_pct)
        row.within = zone_ok && std::abs(*row.difference) <=
                                    *item.tolerance_pct / 100.0 * std::abs(*row.reference);
    }
    if (!row.measured || (row.within && !*row.within)) report.passed = false;
    report.rows.push_back(row);
  }
  if (report.missing_samples > 0 || !report.trips.empty() || report.samples == 0)
    report.passed = false;
  return report;
}

std::string format_text(const ExperimentFile& e, const ExperimentReport& report) {
  std::ostringstream out;
  out << "experiment " << e.name << " (paper " << e.paper << "): " << report.samples
      << " ticks recorded, " << report.missing_samples << " missing, "
      << (report.trips.empty() ? "no trip" : std::to_string(report.trips.size()) + " trip(s)")
      << "\n";
  for (const auto& t : report.trips) out << "  trip: " << t << "\n";
  std::size_t width = 8;
  for (const auto& row : report.rows) width = std::max(width, row.item->name.size());
  out << std::left << std::setw(static_cast<int>(width)) << "quantity"
      << "  " << std::right << std::setw(10) << "ours" << std::setw(12) << "paper|model"
      << std::setw(10) << "diff" << std::setw(10) << "tol"
      << "  unit  verdict\n";
  for (const auto& row : report.rows) {
    const auto& item = *row.item;
    out << std::left << std::setw(static_cast<int>(width)) << item.name << "  " << std::right
        << std::setw(10) << (row.measured ? number(row.ours) : "—") << std::setw(12)
        << (row.reference ? number(*row.reference) : "—") << std::setw(10)
        << (row.difference ? number(*row.difference, 3) : "—") << std::setw(10)
        << tolerance_text(item) << "  " << std::left << std::setw(4) << item.unit << "  "
        << verdict(row);
    if (!row.note.empty()) out << " (" << row.note << ")";
    if (!row.measured) out << ": " << row.why_not;
    out << "\n";
  }
  out << (report.passed ? "PASSED" : "FAILED")
      << ": every measured row within its tolerance, no sample lost, no trip\n";
  return out.str();
}

std::string format_markdown(const ExperimentFile& e, const ExperimentReport& report,
                            const std::string& clock_mode) {
  std::ostringstream out;
  out << "### " << e.name << " (paper " << e.paper << ")\n\n";
  if (!e.description.empty()) out << e.description << "\n\n";
  out << "Plant " << clock_mode << ", " << report.samples << " ticks recorded, "
      << report.missing_samples << " missing, "
      << (report.trips.empty() ? "no trip" : std::to_string(report.trips.size()) + " trip(s)")
      << ".\n\n| quantity | ours | paper (or model) | difference | tolerance | unit | | source |\n"
      << "|---|---:|---:|---:|---:|---|---|---|\n";
  for (const auto& row : report.rows) {
    const auto& item = *row.item;
    // A cell's own '|' (|S|max) would split it.
    const auto cell = [](std::string text) {
      for (std::size_t at = text.find('|'); at != std::string::npos; at = text.find('|', at + 2))
        text.replace(at, 1, "\\|");
      return text;
    };
    out << "| " << cell(item.name) << " | " << (row.measured ? number(row.ours) : "—") << " | "
        << (row.reference ? number(*row.reference) : "—") << " | "
        << (row.difference ? number(*row.difference, 3) : "—") << " | " << tolerance_text(item)
        << " | " << item.unit << " | " << verdict(row)
        << (row.note.empty() ? "" : " (" + row.note + ")")
        << (row.measured ? "" : ": " + cell(row.why_not)) << " | " << cell(item.paper_source)
        << " |\n";
  }
  return out.str();
}

std::string format_json(const ExperimentFile& e, const ExperimentReport& report,
                        const std::string& recording_path, const std::string& clock_mode) {
  nlohmann::json j;
  j["experiment"] = e.name;
  j["paper"] = e.paper;
  j["recording"] = recording_path;
  j["clock_mode"] = clock_mode;
  j["samples"] = report.samples;
  j["missing_samples"] = report.missing_samples;
  j["trips"] = report.trips;
  j["passed"] = report.passed;
  j["rows"] = nlohmann::json::array();
  for (const auto& row : report.rows) {
    nlohmann::json r;
    r["name"] = row.item->name;
    r["unit"] = row.item->unit;
    r["measured"] = row.measured;
    if (row.measured)
      r["ours"] = row.ours;
    else
      r["why_not"] = row.why_not;
    if (row.item->paper) r["paper"] = *row.item->paper;
    if (row.reference) r["reference"] = *row.reference;
    if (!row.item->model_controller.empty()) r["model"] = row.item->model_controller;
    if (!row.note.empty()) r["note"] = row.note;
    if (row.item->tolerance) r["tolerance"] = *row.item->tolerance;
    if (row.item->tolerance_pct) r["tolerance_pct"] = *row.item->tolerance_pct;
    if (row.difference) r["difference"] = *row.difference;
    if (row.within) r["within"] = *row.within;
    r["source"] = row.item->paper_source;
    j["rows"].push_back(r);
  }
  return j.dump(2) + "\n";
}

std::string plot(const PlotSpec& spec, const review::Recording& r,
                 const std::map<std::string, std::uint64_t>& labels) {
  const PlantSeries& p = r.plant;
  const double ts = r.info ? r.info->sample_period_s() : 1e-4;
  std::size_t i0 = 0, i1 = p.size();
  if (!spec.label.empty() && labels.count(spec.label)) {
    const auto at = labels.at(spec.label);
    const auto back = static_cast<std::uint64_t>(std::llround(spec.before_s / ts));
    i0 = index_of_seq(p, at > back ? at - back : 0);
    i1 = index_of_seq(p, at + static_cast<std::uint64_t>(std::llround(spec.for_s / ts)));
  } else {
    // The whole levitation, from the first levitating tick for for_s.
    while (i0 < p.size() && p.plant_mode[i0] != wire::PLANT_MODE_LEVITATE) ++i0;
    i1 = std::min(p.size(), i0 + static_cast<std::size_t>(std::llround(spec.for_s / ts)));
  }
  const int width = 900, panel_h = 200, top = 50, gap = 40, left = 80;
  const int height = top + static_cast<int>(spec.signals.size()) * (panel_h + gap) + 20;
  std::ostringstream out;
  out << "<svg xmlns='http://www.w3.org/2000/svg' width='" << width << "' height='" << height
      << "' font-family='sans-serif'>\n<rect width='100%' height='100%' fill='white'/>\n"
      << "<text x='" << left << "' y='24' font-size='15'>" << spec.title << "</text>\n";
  if (i1 <= i0 + 1) {
    out << "<text x='20' y='60'>no ticks in this window of " << r.path << "</text></svg>\n";
    return out.str();
  }
  static const char* colours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd",
                                  "#ff7f0e", "#8c564b", "#e377c2", "#17becf"};
  const double t0 = p.t_s[i0];
  for (std::size_t k = 0; k < spec.signals.size(); ++k) {
    const auto& signal = spec.signals[k];
    const double scale = signal == "gap_m" ? 1e3 : 1.0;
    review::SvgPanel panel{double(left),
                           double(top + k * (panel_h + gap)),
                           double(width - left - 20),
                           double(panel_h),
                           0.0,
                           p.t_s[i1 - 1] - t0,
                           1e300,
                           -1e300};
    for (int c : spec.channels) {
      for (std::size_t i = i0; i < i1; ++i) {
        const double v = value_of(p, signal, i, c) * scale;
        panel.v_min = std::min(panel.v_min, v);
        panel.v_max = std::max(panel.v_max, v);
        if (signal == "gap_m") {
          panel.v_min = std::min(panel.v_min, p.reference(i, c) * scale);
          panel.v_max = std::max(panel.v_max, p.reference(i, c) * scale);
        }
      }
    }
    review::pad_range(panel.v_min, panel.v_max);
    const std::string axis = signal == "gap_m"            ? "gap [mm]"
                             : signal == "coil_current_a" ? "current [A]"
                                                          : "voltage [V]";
    review::svg_axes(out, panel, axis);
    for (std::size_t n = 0; n < spec.channels.size(); ++n) {
      const int c = spec.channels[n];
      const char* colour = colours[n % 8];
      if (signal == "gap_m") {
        review::svg_trace(
            out, panel, i1 - i0,
            [&](std::size_t i, double& t, double& v) {
              t = p.t_s[i0 + i] - t0;
              v = p.reference(i0 + i, c) * scale;
              return true;
            },
            "#999", "stroke-dasharray='5 3'");
      }
      review::svg_trace(
          out, panel, i1 - i0,
          [&](std::size_t i, double& t, double& v) {
            t = p.t_s[i0 + i] - t0;
            v = value_of(p, signal, i0 + i, c) * scale;
            return true;
          },
          colour);
      out << "<text x='" << panel.x0 + panel.w - 120 + 0 << "' y='" << panel.y0 + 14 + 14 * n
          << "' font-size='11' fill='" << colour << "'>channel " << c
          << (r.info && c < static_cast<int>(r.info->channel_names().size())
                  ? " (" + r.info->channel_names()[c].to_string() + ")"
                  : std::string())
          << "</text>\n";
    }
    // Labelled ticks inside the window, e.g. the step and the switch.
    for (const auto& [name, seq] : labels) {
      if (seq < p.seq[i0] || seq > p.seq[i1 - 1]) continue;
      const double x = panel.px(static_cast<double>(seq - p.seq[i0]) * ts);
      out << "<line x1='" << x << "' x2='" << x << "' y1='" << panel.y0 << "' y2='"
          << panel.y0 + panel.h << "' stroke='#2ca02c' stroke-dasharray='4 3'/>\n";
      if (k == 0)
        out << "<text x='" << x + 3 << "' y='" << panel.y0 - 4 << "' font-size='11' fill='#2ca02c'>"
            << name << "</text>\n";
    }
    for (int g = 0; g <= 5; ++g) {
      const double t = panel.t_max * g / 5.0;
      out << "<text x='" << panel.px(t) << "' y='" << panel.y0 + panel.h + 15
          << "' font-size='11' text-anchor='middle'>" << std::round(t * 1000) / 1000
          << " s</text>\n";
    }
  }
  out << "</svg>\n";
  return out.str();
}

}  // namespace maglev::experiment
