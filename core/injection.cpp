#include "core/injection.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace maglev::core {
namespace {

void require(bool ok, const std::string& field, const std::string& what) {
  if (!ok) throw std::invalid_argument("multisine injection: " + field + " " + what);
}

}  // namespace

Multisine::Multisine(const MultisineInjection& spec, double sample_period_s)
    : spec_(spec), sample_period_s_(sample_period_s) {
  require(sample_period_s > 0.0 && std::isfinite(sample_period_s), "sample_period_s",
          "must be > 0");
  require(spec.channel >= 0, "channel", "must be >= 0");
  require(std::isfinite(spec.amplitude_v) && spec.amplitude_v > 0.0, "amplitude_v",
          "must be finite and > 0");
  require(std::isfinite(spec.period_s) && spec.period_s > 0.0, "period_s", "must be > 0");
  const double samples = spec.period_s / sample_period_s;
  const double whole = std::round(samples);
  require(whole >= 4.0 && std::abs(samples - whole) <= 1e-9 * samples, "period_s",
          "must be a whole number (>= 4) of sample periods (" + std::to_string(sample_period_s) +
              " s), got " + std::to_string(samples));
  require(whole <= static_cast<double>(kMaxPeriodSamples), "period_s",
          "must be at most " + std::to_string(kMaxPeriodSamples) + " samples");
  const auto n = static_cast<std::size_t>(whole);
  require(!spec.harmonics.empty(), "harmonics", "must not be empty");
  for (std::size_t i = 0; i < spec.harmonics.size(); ++i) {
    const int h = spec.harmonics[i];
    require(
        h >= 1 && 2 * static_cast<std::size_t>(h) < n, "harmonics",
        "must be in [1, N/2) = [1, " + std::to_string((n + 1) / 2) + "), got " + std::to_string(h));
    require(i == 0 || h > spec.harmonics[i - 1], "harmonics", "must be strictly ascending");
  }
  require(std::isfinite(spec.start_s), "start_s", "must be finite");
  require(spec.stop_s > spec.start_s, "stop_s", "must be > start_s");

  // Whole-number phase arguments (h·k mod N) keep every period identical to the last bit,
  // however long the run.
  const double k_count = static_cast<double>(spec.harmonics.size());
  table_.assign(n, 0.0);
  for (std::size_t i = 0; i < spec.harmonics.size(); ++i) {
    const double line = static_cast<double>(i);
    const double phase_rad = -std::numbers::pi * line * (line + 1.0) / k_count;
    const auto h = static_cast<std::uint64_t>(spec.harmonics[i]);
    for (std::size_t k = 0; k < n; ++k) {
      const double cycles = static_cast<double>((h * k) % n) / static_cast<double>(n);
      table_[k] += spec.amplitude_v * std::cos(2.0 * std::numbers::pi * cycles + phase_rad);
    }
  }
  for (const double v : table_) peak_v_ = std::max(peak_v_, std::abs(v));
  rms_v_ = spec.amplitude_v * std::sqrt(0.5 * k_count);
}

double Multisine::line_frequency_hz(std::size_t i) const {
  return static_cast<double>(spec_.harmonics.at(i)) / spec_.period_s;
}

bool Multisine::window_holds(std::uint64_t k) const {
  if (table_.empty()) return false;
  const double t_s = static_cast<double>(k) * sample_period_s_;
  return t_s >= spec_.start_s && t_s < spec_.stop_s;
}

std::vector<int> harmonics_in_band(double period_s, double low_hz, double high_hz,
                                   int lines_per_decade) {
  if (!(period_s > 0.0) || !(low_hz > 0.0) || !(high_hz >= low_hz) || lines_per_decade < 0) {
    throw std::invalid_argument("harmonics_in_band: need period > 0, 0 < low <= high");
  }
  const int first = static_cast<int>(std::ceil(low_hz * period_s - 1e-9));
  const int last = static_cast<int>(std::floor(high_hz * period_s + 1e-9));
  if (last < first || last < 1) {
    throw std::invalid_argument("no harmonic of 1/period_s = " + std::to_string(1.0 / period_s) +
                                " Hz lies in the band");
  }
  std::vector<int> lines;
  if (lines_per_decade == 0) {
    for (int h = std::max(first, 1); h <= last; ++h) lines.push_back(h);
    return lines;
  }
  const double lo = std::max(first, 1), decades = std::log10(last / lo);
  const int points = static_cast<int>(std::ceil(decades * lines_per_decade));
  for (int j = 0; j <= points; ++j) {
    const double x = points == 0 ? lo : lo * std::pow(10.0, decades * j / points);
    const int h = std::clamp(static_cast<int>(std::lround(x)), std::max(first, 1), last);
    if (lines.empty() || h > lines.back()) lines.push_back(h);
  }
  return lines;
}

}  // namespace maglev::core
