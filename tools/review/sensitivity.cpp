#include "tools/review/sensitivity.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "config/config_error.h"
#include "config/scenario.h"

namespace maglev::review {
namespace {

using Complex = std::complex<double>;
namespace wire = transport::wire;

double db(double magnitude) { return 20.0 * std::log10(magnitude); }

std::string fixed(double value, int digits) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", digits, value);
  return text;
}

/// DFT bins of x at the harmonics, over whole periods.
std::vector<Complex> bins(std::span<const double> x, const std::vector<Complex>& twiddle,
                          const std::vector<int>& harmonics) {
  const std::size_t n = twiddle.size();
  std::vector<Complex> out;
  out.reserve(harmonics.size());
  for (const int h : harmonics) {
    Complex sum = 0.0;
    const auto step = static_cast<std::size_t>(h);
    std::size_t index = 0;  // h·i mod N, kept exact
    for (const double value : x) {
      sum += value * twiddle[index];
      index = (index + step) % n;
    }
    out.push_back(sum);
  }
  return out;
}

std::vector<Complex> twiddles(std::size_t period_samples) {
  std::vector<Complex> t(period_samples);
  for (std::size_t i = 0; i < period_samples; ++i) {
    t[i] = std::polar(1.0, -2.0 * std::numbers::pi * static_cast<double>(i) /
                               static_cast<double>(period_samples));
  }
  return t;
}

}  // namespace

std::vector<Complex> line_ratios(std::span<const double> x, std::span<const double> y,
                                 std::size_t period_samples, const std::vector<int>& harmonics) {
  if (period_samples == 0 || x.size() != y.size() || x.empty() || x.size() % period_samples != 0) {
    throw std::invalid_argument("line_ratios: x and y must hold the same whole number of periods");
  }
  const std::vector<Complex> twiddle = twiddles(period_samples);
  const std::vector<Complex> xs = bins(x, twiddle, harmonics), ys = bins(y, twiddle, harmonics);
  std::vector<Complex> out;
  for (std::size_t i = 0; i < harmonics.size(); ++i) {
    if (std::abs(ys[i]) == 0.0) {
      throw std::invalid_argument("line_ratios: the denominator has no content at harmonic " +
                                  std::to_string(harmonics[i]));
    }
    out.push_back(xs[i] / ys[i]);
  }
  return out;
}

SensitivityEstimate estimate_sensitivity(const Recording& recording,
                                         const SensitivityOptions& options) {
  if (!(options.settle_s >= 0.0) || !std::isfinite(options.settle_s)) {
    throw std::runtime_error("the settling time must be >= 0 s");
  }
  if (!recording.info) throw std::runtime_error("the recording has no plant/info");
  const wire::PlantInfo& info = *recording.info;
  const std::string text = info.scenario_yaml().to_string();
  if (text.empty()) throw std::runtime_error("the recording ran no scenario (plant/info)");
  const PlantSeries& plant = recording.plant;
  const int channels = plant.channel_count;
  const double ts = info.sample_period_s();
  config::Scenario scenario;
  try {
    scenario = config::parse_scenario(text, "scenario '" + info.scenario_name().to_string() + "'",
                                      channels, ts);
  } catch (const config::ConfigError& e) {
    throw std::runtime_error(std::string("the recorded scenario does not load: ") + e.what());
  }
  if (!scenario.injection) {
    throw std::runtime_error("the recorded scenario '" + scenario.name +
                             "' has no injection: nothing to estimate a sensitivity from");
  }
  SensitivityEstimate est;
  est.injection = scenario.make_injection();
  const core::Multisine& d = est.injection;
  est.injected_channel = d.channel();
  est.channel = options.channel.value_or(d.channel());
  if (est.channel < 0 || est.channel >= channels) {
    throw std::runtime_error("--channel " + std::to_string(est.channel) + ": the rig has " +
                             std::to_string(channels) + " channel(s)");
  }
  const std::size_t n = d.period_samples();
  est.period_samples = n;
  const int ci = d.channel();
  const double v_min = info.voltage_min_v(), v_max = info.voltage_max_v();
  const core::ActuatorSaturation& rails = scenario.actuator;
  const double i_max = info.current_max_a();
  const std::uint32_t bad_flags = wire::SAMPLE_FLAG_CLAMPED | wire::SAMPLE_FLAG_HOLDING;

  // A tick counts when the coil had exactly u + d with the loop as designed.
  const auto tick_ok = [&](std::size_t t) {
    if (plant.plant_mode[t] != wire::PLANT_MODE_LEVITATE || (plant.flags[t] & bad_flags) != 0)
      return false;
    if (!d.window_holds(plant.seq[t])) return false;
    const double drive = plant.voltage(t, ci) + d.value_v(plant.seq[t]);
    if (drive < v_min || drive > v_max) return false;
    if (rails.enabled && (drive < rails.min_v || drive > rails.max_v)) return false;
    return std::abs(plant.current(t, ci)) <= i_max;
  };
  const auto same_reference = [&](std::size_t a, std::size_t b) {
    for (int c = 0; c < channels; ++c) {
      if (plant.reference(a, c) != plant.reference(b, c)) return false;
    }
    return true;
  };

  // Whole good periods, as the index of their first tick; runs of consecutive ones.
  struct Run {
    std::size_t first_tick = 0, periods = 0;
  };
  std::vector<Run> runs;
  std::size_t t = 0;
  const std::size_t size = plant.size();
  while (t < size) {
    if (plant.seq[t] % n != 0) {
      ++t;
      continue;
    }
    // A candidate period starts at tick t.
    bool good = t + n <= size && plant.seq[t + n - 1] == plant.seq[t] + n - 1;
    for (std::size_t i = t; good && i < t + n; ++i) good = tick_ok(i) && same_reference(i, t);
    if (!good) {
      ++t;
      continue;
    }
    const bool continues = !runs.empty() && runs.back().first_tick + runs.back().periods * n == t &&
                           same_reference(runs.back().first_tick, t);
    if (continues) {
      ++runs.back().periods;
    } else {
      runs.push_back({t, 1});
    }
    t += n;
  }
  if (runs.empty()) {
    throw std::runtime_error(
        "no whole injection period (" + fixed(d.spec().period_s, 4) +
        " s) while levitating with a constant reference, unclamped and on time");
  }
  const Run best = *std::max_element(
      runs.begin(), runs.end(), [](const Run& a, const Run& b) { return a.periods < b.periods; });
  est.periods_skipped =
      static_cast<std::size_t>(std::ceil(options.settle_s / d.spec().period_s - 1e-9));
  if (best.periods <= est.periods_skipped) {
    throw std::runtime_error("the longest steady stretch holds " + std::to_string(best.periods) +
                             " period(s) of " + fixed(d.spec().period_s, 4) + " s; " +
                             std::to_string(est.periods_skipped) +
                             " are skipped as settling (--settle), none is left");
  }
  est.periods_used = best.periods - est.periods_skipped;
  const std::size_t first = best.first_tick + est.periods_skipped * n;
  const std::size_t count = est.periods_used * n;
  est.first_seq = plant.seq[first];
  est.end_seq = est.first_seq + count;

  std::vector<double> v(count), dv(count);
  for (std::size_t i = 0; i < count; ++i) {
    const double di = d.value_v(plant.seq[first + i]);
    dv[i] = di;
    v[i] = plant.voltage(first + i, est.channel) + (est.channel == ci ? di : 0.0);
  }
  const std::vector<int>& lines = d.spec().harmonics;
  est.s = line_ratios(v, dv, n, lines);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    est.frequency_hz.push_back(d.line_frequency_hz(i));
    const double magnitude = std::abs(est.s[i]);
    if (magnitude > est.peak) {
      est.peak = magnitude;
      est.peak_hz = est.frequency_hz.back();
    }
  }
  est.zone = core::design::iso14839_zone(est.peak);
  if (est.periods_used > 1) {
    for (std::size_t p = 0; p < est.periods_used; ++p) {
      const std::span<const double> vp(v.data() + p * n, n), dp(dv.data() + p * n, n);
      const std::vector<Complex> sp = line_ratios(vp, dp, n, lines);
      for (std::size_t i = 0; i < lines.size(); ++i) {
        est.period_spread =
            std::max(est.period_spread, std::abs(sp[i] - est.s[i]) / std::abs(est.s[i]));
      }
    }
  }
  return est;
}

std::string sensitivity_report(const SensitivityEstimate& e, const SensitivityPrediction* model) {
  std::ostringstream out;
  const core::Multisine& d = e.injection;
  out << "injection   channel " << e.injected_channel << ", " << d.spec().harmonics.size()
      << " lines " << fixed(e.frequency_hz.front(), 2) << "-" << fixed(e.frequency_hz.back(), 2)
      << " Hz, " << d.spec().amplitude_v << " V per line (peak " << fixed(d.peak_v(), 3)
      << " V), period " << d.spec().period_s << " s\n";
  out << "window      seq " << e.first_seq << "-" << e.end_seq << ": " << e.periods_used
      << " period(s) after " << e.periods_skipped
      << " skipped as settling; period-to-period spread " << fixed(100.0 * e.period_spread, 4)
      << " %\n";
  out << (e.channel == e.injected_channel
              ? "S = V/D at the plant input of channel " + std::to_string(e.channel) +
                    " (V = applied + injection)\n"
              : "cross term V" + std::to_string(e.channel) + "/D" +
                    std::to_string(e.injected_channel) + "\n");
  const bool with_model = model != nullptr && model->lines.size() == e.s.size();
  out << "  freq_hz      |S|   |S|_db  phase_deg" << (with_model ? "  model|S|  diff_%" : "")
      << "\n";
  for (std::size_t i = 0; i < e.s.size(); ++i) {
    const double magnitude = std::abs(e.s[i]);
    char row[160];
    std::snprintf(row, sizeof row, "%9.3f %8.4f %8.3f %10.2f", e.frequency_hz[i], magnitude,
                  db(magnitude), std::arg(e.s[i]) * 180.0 / std::numbers::pi);
    out << row;
    if (with_model) {
      const double predicted = std::abs(model->lines[i].s);
      std::snprintf(row, sizeof row, " %9.4f %7.2f", predicted,
                    100.0 * (magnitude - predicted) / predicted);
      out << row;
    }
    out << "\n";
  }
  out << "|S|max measured  " << fixed(e.peak, 4) << " (" << fixed(db(e.peak), 2) << " dB) at "
      << fixed(e.peak_hz, 2) << " Hz, ISO 14839-3 zone " << core::design::to_string(e.zone) << "\n";
  if (model != nullptr) {
    const core::design::StabilityMargins& m = model->margins;
    const double hz = m.peak_sensitivity_rad_s / (2.0 * std::numbers::pi);
    out << "|S|max model     " << fixed(m.peak_sensitivity, 4) << " ("
        << fixed(db(m.peak_sensitivity), 2) << " dB) at " << fixed(hz, 2)
        << " Hz, ISO 14839-3 zone " << core::design::to_string(m.zone)
        << " (sampled loop: ZOH plant, one-sample delay, the registry's controller)\n";
    out << "difference       "
        << fixed(100.0 * (e.peak - m.peak_sensitivity) / m.peak_sensitivity, 2) << " %"
        << (e.zone == m.zone ? ", same zone" : ", OTHER ZONE") << "\n";
  }
  return out.str();
}

std::string sensitivity_svg(const SensitivityEstimate& e, const SensitivityPrediction* model) {
  constexpr double width = 900, height = 520, left = 70, right = 20, top = 40, bottom = 60;
  const double pw = width - left - right, ph = height - top - bottom;
  double f_lo = e.frequency_hz.front(), f_hi = e.frequency_hz.back();
  double db_lo = 0.0, db_hi = db(5.0);
  for (const Complex& s : e.s) {
    db_lo = std::min(db_lo, db(std::abs(s)));
    db_hi = std::max(db_hi, db(std::abs(s)));
  }
  if (model != nullptr) {
    for (const PredictedLine& p : model->curve) {
      if (p.frequency_hz < f_lo / 2 || p.frequency_hz > f_hi * 2) continue;
      db_lo = std::min(db_lo, db(std::abs(p.s)));
      db_hi = std::max(db_hi, db(std::abs(p.s)));
    }
  }
  f_lo = std::pow(10.0, std::floor(std::log10(f_lo)));
  f_hi = std::pow(10.0, std::ceil(std::log10(f_hi)));
  db_lo = 5.0 * std::floor(db_lo / 5.0) - 5.0;
  db_hi = 5.0 * std::ceil(db_hi / 5.0) + 5.0;
  const auto px = [&](double f) {
    return left + (std::log10(f) - std::log10(f_lo)) / (std::log10(f_hi) - std::log10(f_lo)) * pw;
  };
  const auto py = [&](double value_db) {
    return top + ph - (value_db - db_lo) / (db_hi - db_lo) * ph;
  };
  std::ostringstream out;
  out << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
      << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
      << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      << "<text x=\"" << left << "\" y=\"24\" font-size=\"15\">Input sensitivity |S| at channel "
      << e.channel << ": |S|max " << fixed(e.peak, 3) << " at " << fixed(e.peak_hz, 1)
      << " Hz, zone " << core::design::to_string(e.zone);
  if (model != nullptr) {
    out << " (model " << fixed(model->margins.peak_sensitivity, 3) << ", zone "
        << core::design::to_string(model->margins.zone) << ")";
  }
  out << "</text>\n<rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << pw << "\" height=\""
      << ph << "\" fill=\"none\" stroke=\"black\"/>\n";
  for (double decade = f_lo; decade <= f_hi * 1.0001; decade *= 10.0) {
    for (int k = 1; k < 10; ++k) {
      const double f = decade * k;
      if (f > f_hi * 1.0001) break;
      out << "<line x1=\"" << px(f) << "\" y1=\"" << top << "\" x2=\"" << px(f) << "\" y2=\""
          << top + ph << "\" stroke=\"#ddd\"/>\n";
      if (k == 1) {
        out << "<text x=\"" << px(f) << "\" y=\"" << top + ph + 16 << "\" text-anchor=\"middle\">"
            << f << "</text>\n";
      }
    }
  }
  for (double v = db_lo; v <= db_hi + 1e-9; v += 5.0) {
    out << "<line x1=\"" << left << "\" y1=\"" << py(v) << "\" x2=\"" << left + pw << "\" y2=\""
        << py(v) << "\" stroke=\"#eee\"/>\n<text x=\"" << left - 6 << "\" y=\"" << py(v) + 4
        << "\" text-anchor=\"end\">" << v << "</text>\n";
  }
  out << "<text x=\"" << left + pw / 2 << "\" y=\"" << height - 18
      << "\" text-anchor=\"middle\">frequency [Hz]</text>\n<text x=\"18\" y=\"" << top + ph / 2
      << "\" transform=\"rotate(-90 18 " << top + ph / 2
      << ")\" text-anchor=\"middle\">|S| [dB]</text>\n";
  const char* zone_names[] = {"A/B", "B/C", "C/D"};
  for (int z = 0; z < 3; ++z) {
    const double limit_db = db(core::design::kIso14839ZoneLimits[z]);
    out << "<line x1=\"" << left << "\" y1=\"" << py(limit_db) << "\" x2=\"" << left + pw
        << "\" y2=\"" << py(limit_db) << "\" stroke=\"#c33\" stroke-dasharray=\"6,4\"/>\n<text x=\""
        << left + pw - 4 << "\" y=\"" << py(limit_db) - 3
        << "\" text-anchor=\"end\" fill=\"#c33\">zone " << zone_names[z] << " "
        << fixed(limit_db, 1) << " dB</text>\n";
  }
  if (model != nullptr) {
    out << "<polyline fill=\"none\" stroke=\"#888\" stroke-width=\"1.5\" points=\"";
    for (const PredictedLine& p : model->curve) {
      if (p.frequency_hz < f_lo || p.frequency_hz > f_hi) continue;
      out << px(p.frequency_hz) << "," << py(db(std::abs(p.s))) << " ";
    }
    out << "\"/>\n";
  }
  out << "<polyline fill=\"none\" stroke=\"#1f77b4\" stroke-width=\"1\" points=\"";
  for (std::size_t i = 0; i < e.s.size(); ++i) {
    out << px(e.frequency_hz[i]) << "," << py(db(std::abs(e.s[i]))) << " ";
  }
  out << "\"/>\n";
  for (std::size_t i = 0; i < e.s.size(); ++i) {
    out << "<circle cx=\"" << px(e.frequency_hz[i]) << "\" cy=\"" << py(db(std::abs(e.s[i])))
        << "\" r=\"2.5\" fill=\"#1f77b4\"/>\n";
  }
  out << "<text x=\"" << left + 8 << "\" y=\"" << top + 16
      << "\" fill=\"#1f77b4\">measured lines</text>\n";
  if (model != nullptr) {
    out << "<text x=\"" << left + 8 << "\" y=\"" << top + 32
        << "\" fill=\"#888\">model: sampled loop with one-sample delay</text>\n";
  }
  out << "</svg>\n";
  return out.str();
}

}  // namespace maglev::review
