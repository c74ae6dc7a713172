// A periodic test voltage added to the controller's command (ISO 14839-3 sensitivity
// measurement): a multisine with Schroeder phases whose period is a whole number of plant
// samples, so every whole period of a steady recording holds each line exactly, without leakage,
// whenever it started.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace maglev::core {

/// What a scenario asks for. Line i is the harmonic `harmonics[i]` of 1/period_s, every line has
/// the same amplitude, and the phases are Schroeder's, φ_i = −π·i·(i + 1)/K for i = 0 … K−1
/// (Schroeder 1970), which keeps the crest factor near 1.7 for any K instead of growing as √K.
/// The signal refers to tick 0 of plant time, d_k = Σ a·cos(2π·h_i·k/N + φ_i) with N the period
/// in samples, so it is a pure function of k: the review tool rebuilds it bit for bit from the
/// recorded scenario text. It is on for start_s ≤ k·Ts < stop_s (and only while the plant
/// levitates under a controller: plant_server/plant_loop.h).
struct MultisineInjection {
  int channel = 0;
  double amplitude_v = 0.0;    ///< amplitude of each line [V]
  double period_s = 0.0;       ///< a whole number of plant sample periods [s]
  std::vector<int> harmonics;  ///< ascending, each in [1, N/2)
  double start_s = 0.0;
  double stop_s = 1e300;
};

/// The injection evaluated once per period into a table at construction (allocation there
/// only); value_v(k) is then a lookup, so the 10 kHz tick allocates nothing and costs no sines.
class Multisine {
 public:
  static constexpr std::size_t kMaxPeriodSamples = std::size_t{1} << 20;

  Multisine() = default;  ///< no injection
  /// Throws std::invalid_argument naming the field: channel < 0, amplitude not finite and > 0,
  /// period not a whole number of samples (within 1e-9 relative) or over kMaxPeriodSamples,
  /// harmonics empty, not ascending, or outside [1, N/2), a window that is empty.
  Multisine(const MultisineInjection& spec, double sample_period_s);

  bool empty() const { return table_.empty(); }
  const MultisineInjection& spec() const { return spec_; }
  int channel() const { return spec_.channel; }
  double sample_period_s() const { return sample_period_s_; }
  std::size_t period_samples() const { return table_.size(); }
  /// Frequency of line i [Hz].
  double line_frequency_hz(std::size_t i) const;
  /// Whether plant tick k lies in [start_s, stop_s).
  bool window_holds(std::uint64_t k) const;
  /// One period of the signal from a tick k ≡ 0 (mod N) [V].
  const std::vector<double>& period() const { return table_; }
  /// d_k [V] inside the window, 0 outside it. Never allocates.
  double value_v(std::uint64_t k) const {
    return window_holds(k) ? table_[static_cast<std::size_t>(k % table_.size())] : 0.0;
  }
  double peak_v() const { return peak_v_; }
  /// √(K/2)·a, the RMS over a period.
  double rms_v() const { return rms_v_; }

 private:
  MultisineInjection spec_{};
  double sample_period_s_ = 1e-4;
  std::vector<double> table_;
  double peak_v_ = 0.0;
  double rms_v_ = 0.0;
};

/// Harmonics of 1/period_s in [low_hz, high_hz]: every one, or with lines_per_decade > 0 about
/// that many per decade on a log scale (the nearest harmonic to each log-spaced point, duplicates
/// dropped), which keeps the per-line amplitude up when a band spans decades. Throws
/// std::invalid_argument if none falls in the band.
std::vector<int> harmonics_in_band(double period_s, double low_hz, double high_hz,
                                   int lines_per_decade = 0);

}  // namespace maglev::core
