// The input sensitivity measured on the running loop (ISO 14839-3): a recording made under a
// scenario with a multisine injection (core/injection.h) gives, at each excited line,
// S(jω) = V(jω)/D(jω) with V the voltage at the coil (the recorded applied voltage plus the
// injection) and D the injection — 1/(1 + L) at the plant input, equal to the output
// sensitivity of a SISO loop.
#pragma once

#include <complex>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/design/margins.h"
#include "core/injection.h"
#include "tools/review/recording.h"
#include "tools/review/sensitivity_model.h"

namespace maglev::review {

/// X(h)/Y(h) at each harmonic h of a period of N samples, from sequences that hold a whole number
/// of periods (their common length a multiple of N): the DFT bins at those lines, where a
/// periodic steady state has all its power and a non-periodic remainder leaks least. Throws
/// std::invalid_argument for lengths that are not whole periods or a line where Y is 0.
std::vector<std::complex<double>> line_ratios(std::span<const double> x, std::span<const double> y,
                                              std::size_t period_samples,
                                              const std::vector<int>& harmonics);

struct SensitivityOptions {
  std::optional<int> channel;  ///< whose coil voltage V is; default the injected channel
  double settle_s = 0.5;       ///< skipped from the start of the steady stretch, whole periods
};

struct SensitivityEstimate {
  int channel = 0;            ///< V's channel
  int injected_channel = 0;   ///< D's channel (S_cross when they differ)
  core::Multisine injection;  ///< rebuilt from the recorded scenario text
  std::size_t period_samples = 0;
  std::size_t periods_used = 0;
  std::size_t periods_skipped = 0;  ///< steady periods dropped as settling
  std::uint64_t first_seq = 0;      ///< first tick of the periods used
  std::uint64_t end_seq = 0;        ///< one past the last
  std::vector<double> frequency_hz;
  std::vector<std::complex<double>> s;
  /// Largest relative difference of one period's S from the mean over all lines: ~0 in a
  /// lockstep simulation in steady state, noise and drift on a real rig.
  double period_spread = 0.0;
  double peak = 0.0;  ///< max |S| over the lines
  double peak_hz = 0.0;
  core::design::SensitivityZone zone = core::design::SensitivityZone::A;
};

/// Picks whole periods (ticks k ≡ 0 … N−1 mod N of plant time) in which every tick was
/// LEVITATE with the injection on, the reference constant, no hold or guard clamp, and u + d
/// inside the guard's voltage limits and the scenario's actuator rails (so the coil had exactly
/// u + d); takes the longest run of consecutive ones, skips settle_s from its start, and
/// estimates S over the rest. D comes from the recorded scenario text (plant/info), rebuilt by
/// the same code that drove the plant, so it is exact; there is no per-tick record of it.
/// Throws std::runtime_error naming what is missing (no scenario, no injection, no steady
/// stretch long enough).
SensitivityEstimate estimate_sensitivity(const Recording& recording,
                                         const SensitivityOptions& options = {});

/// The table: line, |S| (and dB), phase; with a prediction the model's |S| and the difference in
/// %; then |S|max, its frequency and zone, measured and (when given) predicted.
std::string sensitivity_report(const SensitivityEstimate& estimate,
                               const SensitivityPrediction* prediction = nullptr);

/// |S| in dB over frequency (log axis): the measured lines, the model's curve when given, and
/// the ISO 14839-3 zone limits (3, 4, 5 → 9.5, 12, 14 dB). Returns the SVG document.
std::string sensitivity_svg(const SensitivityEstimate& estimate,
                            const SensitivityPrediction* prediction = nullptr);

}  // namespace maglev::review
