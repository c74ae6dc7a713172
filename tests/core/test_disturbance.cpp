// Disturbance sources, sensor and actuator models: closed forms for the deterministic ones,
// statistical bounds derived from the sample count for the random ones, a Welch PSD estimate for
// the noise band, reference outputs for the generators, and no allocation on the per-tick path.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <vector>

#include "core/disturbance.h"
// GCC 12 inlines the counting operator new/delete into this file's vectors and flags the
// malloc/free pair inside them as mismatched (a false positive: both sides are replaced together).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#include "tests/common/limit_malloc.h"
#pragma GCC diagnostic pop

namespace maglev::core {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTs = 1e-4;  // the plant tick
constexpr double kFs = 1.0 / kTs;

// ---- generators -------------------------------------------------------------------------------

TEST(Generators, SplitMix64MatchesReferenceOutputs) {
  // Reference values of splitmix64 seeded with 0 (Vigna's splitmix64.c; Java SplittableRandom).
  SplitMix64 mix(0);
  EXPECT_EQ(mix.next(), 0xe220a8397b1dcdafULL);
  EXPECT_EQ(mix.next(), 0x6e789e6aa1b965f4ULL);
  EXPECT_EQ(mix.next(), 0x06c45d188009454fULL);
}

TEST(Generators, Xoshiro256StarStarMatchesReferenceOutputs) {
  // xoshiro256** 1.0 from state {1, 2, 3, 4}: the first outputs of the reference C code.
  Xoshiro256 rng;
  rng.set_state({1, 2, 3, 4});
  EXPECT_EQ(rng.next(), 11520ULL);  // rotl(2·5, 7)·9, by hand
  EXPECT_EQ(rng.next(), 0ULL);
  EXPECT_EQ(rng.next(), 1509978240ULL);
  EXPECT_EQ(rng.next(), 1215971899390074240ULL);
}

TEST(Generators, GaussianHasUnitVarianceWithinTheSampleBound) {
  // For N iid N(0,1) draws: std(mean) = 1/√N, std(s²) = √(2/(N−1)); 5σ bounds.
  Xoshiro256 rng(42);
  const int n = 1000000;
  double sum = 0.0, sum2 = 0.0, sum4 = 0.0;
  for (int i = 0; i < n; ++i) {
    const double x = rng.gaussian();
    sum += x;
    sum2 += x * x;
    sum4 += x * x * x * x;
  }
  const double mean = sum / n;
  const double variance = sum2 / n - mean * mean;
  EXPECT_LT(std::abs(mean), 5.0 / std::sqrt(n));
  EXPECT_LT(std::abs(variance - 1.0), 5.0 * std::sqrt(2.0 / (n - 1)));
  // Fourth moment 3 (Gaussian, not merely unit-variance): std of the estimate is √(96/N).
  EXPECT_LT(std::abs(sum4 / n - 3.0), 5.0 * std::sqrt(96.0 / n));
}

TEST(Generators, UniformIsOpenIntervalWithMeanHalf) {
  Xoshiro256 rng(7);
  const int n = 200000;
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.uniform();
    ASSERT_GT(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
  }
  EXPECT_LT(std::abs(sum / n - 0.5), 5.0 * std::sqrt(1.0 / 12.0 / n));
}

// ---- Butterworth design -----------------------------------------------------------------------

/// |H|² of the prewarped bilinear Butterworth low-pass, written independently of the design code.
double lowpass_gain2(double f, double fc, int order) {
  const double ratio = std::tan(kPi * f / kFs) / std::tan(kPi * fc / kFs);
  return 1.0 / (1.0 + std::pow(ratio, 2 * order));
}

/// |H|² of the band-pass: the low-pass prototype at (Ω² − ω0²)/(B·Ω), Ω = 2fs·tan(πf/fs).
double bandpass_gain2(double f, double lo, double hi, int order) {
  const auto warp = [](double x) { return 2.0 * kFs * std::tan(kPi * x / kFs); };
  const double w = warp(f), wl = warp(lo), wh = warp(hi);
  const double x = (w * w - wl * wh) / ((wh - wl) * w);
  return 1.0 / (1.0 + std::pow(x * x, order));
}

TEST(Butterworth, LowPassMatchesTheClosedFormMagnitudeForEveryOrder) {
  for (int order = 1; order <= 8; ++order) {
    const IirCascade lp = design_butterworth_lowpass(order, 20.0, kFs);
    EXPECT_EQ(lp.section_count(), (order + 1) / 2);
    for (double f : {0.0, 1.0, 5.0, 10.0, 19.0, 20.0, 21.0, 40.0, 100.0, 1000.0}) {
      const double expected = lowpass_gain2(f, 20.0, order);
      EXPECT_NEAR(std::norm(lp.response(f, kFs)), expected, 1e-9 + 1e-7 * expected)
          << "order " << order << " at " << f << " Hz";
    }
    EXPECT_NEAR(std::norm(lp.response(20.0, kFs)), 0.5, 1e-9);  // −3 dB at the cutoff
  }
}

TEST(Butterworth, BandPassMatchesTheClosedFormMagnitudeForEveryOrder) {
  for (int order = 1; order <= 8; ++order) {
    const IirCascade bp = design_butterworth_bandpass(order, 5.0, 20.0, kFs);
    EXPECT_EQ(bp.section_count(), order);
    for (double f : {0.5, 2.0, 5.0, 8.0, 10.0, 15.0, 20.0, 40.0, 200.0}) {
      const double expected = bandpass_gain2(f, 5.0, 20.0, order);
      EXPECT_NEAR(std::norm(bp.response(f, kFs)), expected, 1e-9 + 1e-7 * expected)
          << "order " << order << " at " << f << " Hz";
    }
    EXPECT_NEAR(std::norm(bp.response(5.0, kFs)), 0.5, 1e-9);
    EXPECT_NEAR(std::norm(bp.response(20.0, kFs)), 0.5, 1e-9);
  }
}

TEST(Butterworth, RejectsBandsTheSampleRateCannotCarry) {
  EXPECT_THROW(design_butterworth_lowpass(4, 0.0, kFs), std::invalid_argument);
  EXPECT_THROW(design_butterworth_lowpass(4, 4600.0, kFs), std::invalid_argument);
  EXPECT_THROW(design_butterworth_lowpass(0, 20.0, kFs), std::invalid_argument);
  EXPECT_THROW(design_butterworth_lowpass(9, 20.0, kFs), std::invalid_argument);
  EXPECT_THROW(design_butterworth_bandpass(4, 20.0, 5.0, kFs), std::invalid_argument);
  EXPECT_THROW(design_butterworth_bandpass(4, 0.0, 5.0, kFs), std::invalid_argument);
}

TEST(Butterworth, NoisePowerGainIsParsevalOfTheResponse) {
  // Σh² = (1/M)·Σ_m |H(e^{j2πm/M})|², an independent way to the same number.
  const IirCascade lp = design_butterworth_lowpass(4, 20.0, kFs);
  const int m = 1 << 20;
  double sum = 0.0;
  for (int i = 0; i < m; ++i) sum += std::norm(lp.response(kFs * i / m, kFs));
  EXPECT_NEAR(lp.noise_power_gain(), sum / m, 1e-9 * sum / m);
  // ENBW of an analogue 4th-order Butterworth is fc·(π/8)/sin(π/8) = 1.0262·fc; Σh² = 2·ENBW/fs.
  EXPECT_NEAR(lp.noise_power_gain(), 2.0 * 20.0 * (kPi / 8.0) / std::sin(kPi / 8.0) / kFs,
              1e-3 * lp.noise_power_gain());
}

// ---- deterministic sources --------------------------------------------------------------------

TEST(DisturbanceProgram, StepIsZeroBeforeAtAndAmplitudeUntilTheEnd) {
  DisturbanceProgram program(1, kTs, {StepForce{0, 0.5, 0.2, 0.3}});
  EXPECT_EQ(program.force_at(0.0)[0], 0.0);
  EXPECT_EQ(program.force_at(0.1999)[0], 0.0);
  EXPECT_EQ(program.force_at(0.2)[0], 0.5);
  EXPECT_EQ(program.force_at(0.2999)[0], 0.5);
  EXPECT_EQ(program.force_at(0.3)[0], 0.0);
  for (std::size_t c = 1; c < program.last_force_n().size(); ++c) {
    EXPECT_EQ(program.last_force_n()[c], 0.0);
  }
}

/// Amplitude and phase of the f_hz component of x sampled at k·Ts (whole periods assumed):
/// x ≈ a·sin(ωt) + b·cos(ωt) = A·sin(ωt + φ), A = √(a² + b²), φ = atan2(b, a).
std::pair<double, double> sine_fit(const std::vector<double>& x, double f_hz, int first) {
  double a = 0.0, b = 0.0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    const double wt = 2.0 * kPi * f_hz * (first + static_cast<double>(k)) * kTs;
    a += x[k] * std::sin(wt);
    b += x[k] * std::cos(wt);
  }
  a *= 2.0 / static_cast<double>(x.size());
  b *= 2.0 / static_cast<double>(x.size());
  return {std::hypot(a, b), std::atan2(b, a)};
}

TEST(DisturbanceProgram, SineHasItsAmplitudeAndPhaseInsideItsWindowOnly) {
  DisturbanceProgram program(2, kTs, {SineForce{1, 0.1, 5.0, 0.7, 0.5, 1.5}});
  std::vector<double> window;
  for (int k = 0; k < 20000; ++k) {
    const double t = k * kTs;
    const ChannelArray& f = program.force_at(t);
    EXPECT_EQ(f[0], 0.0);
    if (t < 0.5 || t >= 1.5) {
      EXPECT_EQ(f[1], 0.0) << t;
    } else {
      EXPECT_NEAR(f[1], 0.1 * std::sin(2.0 * kPi * 5.0 * t + 0.7), 1e-12);
      window.push_back(f[1]);
    }
  }
  ASSERT_EQ(window.size(), 10000u);  // five whole periods
  const auto [amplitude, phase] = sine_fit(window, 5.0, 5000);
  EXPECT_NEAR(amplitude, 0.1, 1e-9);
  EXPECT_NEAR(phase, 0.7, 1e-9);
}

TEST(DisturbanceProgram, UnbalanceIsMEpsilonOmegaSquaredInQuadrature) {
  const double me = 1e-5, w = 300.0, gamma = 0.4;
  DisturbanceProgram program(2, kTs, {RotatingUnbalance{0, 1, me, w, gamma, 0.0}});
  const double amplitude = me * w * w;  // 0.9 N
  std::vector<double> fx, fy;
  for (int k = 0; k < 20944; ++k) {  // ≈ 100 revolutions at 300 rad/s
    const double t = k * kTs;
    const ChannelArray& f = program.force_at(t);
    EXPECT_NEAR(f[0], amplitude * std::cos(w * t + gamma), 1e-12);
    EXPECT_NEAR(f[1], amplitude * std::sin(w * t + gamma), 1e-12);
    EXPECT_NEAR(std::hypot(f[0], f[1]), amplitude, 1e-12);  // a rotating vector of fixed length
  }
}

TEST(DisturbanceProgram, UnbalanceSpeedChangeKeepsTheRotationAngleContinuous) {
  const double me = 1e-5, w1 = 300.0, w2 = 500.0, gamma = 0.4, t1 = 0.123;
  DisturbanceProgram program(2, kTs,
                             {StepForce{0, 0.0, 0.0}, RotatingUnbalance{0, 1, me, w1, gamma, 0.0}});
  EXPECT_FALSE(program.set_unbalance_speed(0, w2, t1));  // source 0 is a step
  EXPECT_FALSE(program.set_unbalance_speed(5, w2, t1));
  program.force_at(t1);
  const double angle_before = std::atan2(program.last_force_n()[1], program.last_force_n()[0]);
  ASSERT_TRUE(program.set_unbalance_speed(1, w2, t1));
  program.force_at(t1);
  const double angle_after = std::atan2(program.last_force_n()[1], program.last_force_n()[0]);
  EXPECT_NEAR(angle_after, angle_before, 1e-12);  // direction unchanged at the switch…
  EXPECT_NEAR(std::hypot(program.last_force_n()[0], program.last_force_n()[1]), me * w2 * w2,
              1e-12);  // …magnitude at the new speed
  for (double t : {0.2, 0.5, 1.0, 3.0}) {
    const double theta = gamma + w1 * t1 + w2 * (t - t1);
    const ChannelArray& f = program.force_at(t);
    EXPECT_NEAR(f[0], me * w2 * w2 * std::cos(theta), 1e-9) << t;
    EXPECT_NEAR(f[1], me * w2 * w2 * std::sin(theta), 1e-9) << t;
  }
  program.reset();  // back to the configured speed and phase
  EXPECT_NEAR(program.force_at(0.0)[0], me * w1 * w1 * std::cos(gamma), 1e-12);
}

TEST(DisturbanceProgram, SourcesOnOneChannelAdd) {
  DisturbanceProgram program(
      2, kTs, {StepForce{0, 0.5, 0.0}, StepForce{0, -0.2, 0.0}, SineForce{1, 1.0, 0.0, kPi / 2}});
  const ChannelArray& f = program.force_at(1.0);
  EXPECT_NEAR(f[0], 0.3, 1e-15);
  EXPECT_NEAR(f[1], 1.0, 1e-15);  // 0 Hz sine with phase π/2: a constant
}

TEST(DisturbanceProgram, RejectsBadSourcesNamingIndexAndField) {
  const auto message = [](const std::vector<DisturbanceSpec>& specs) -> std::string {
    try {
      DisturbanceProgram(2, kTs, specs);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(message({StepForce{2, 1.0, 0.0}}).find("disturbance[0].channel"), std::string::npos);
  EXPECT_NE(message({StepForce{0, 1.0, 0.0}, SineForce{0, 1.0, 6000.0}})
                .find("disturbance[1].frequency_hz"),
            std::string::npos);
  EXPECT_NE(message({RotatingUnbalance{1, 1, 1e-5, 300.0}}).find("disturbance[0].channel_y"),
            std::string::npos);
  BandLimitedNoise both;
  both.rms_n = 1.0;
  both.psd_n2_per_hz = 1.0;
  EXPECT_NE(message({both}).find("disturbance[0].rms_n"), std::string::npos);
  BandLimitedNoise too_wide;
  too_wide.rms_n = 1.0;
  too_wide.high_hz = 5000.0;
  EXPECT_NE(message({too_wide}).find("disturbance[0].high_hz"), std::string::npos);
  EXPECT_THROW(DisturbanceProgram(0, kTs, {}), std::invalid_argument);
  EXPECT_THROW(DisturbanceProgram(9, kTs, {}), std::invalid_argument);
}

// ---- band-limited noise -----------------------------------------------------------------------

std::vector<double> noise_sequence(const BandLimitedNoise& spec, int n) {
  DisturbanceProgram program(1, kTs, {spec});
  std::vector<double> x(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) x[static_cast<std::size_t>(k)] = program.force_at(k * kTs)[0];
  return x;
}

TEST(BandLimitedNoise, VarianceIsRmsSquaredWithinTheBoundOfTheEffectiveSampleCount) {
  BandLimitedNoise spec;
  spec.rms_n = 0.05;  // paper 003's 0–20 Hz noise, at the level of the example scenario
  spec.low_hz = 0.0;
  spec.high_hz = 20.0;
  spec.filter_order = 4;
  spec.seed = 11;
  const int n = 2000000;  // 200 s of plant time
  const std::vector<double> x = noise_sequence(spec, n);
  double sum = 0.0, sum2 = 0.0;
  for (double v : x) {
    sum += v;
    sum2 += v * v;
  }
  const double mean = sum / n;
  const double variance = sum2 / n - mean * mean;
  // The samples are correlated (ρ_k of the filter). For a Gaussian process the estimators obey
  //   var(mean) = σ²/N·Σ_k ρ_k,   var(s²) = 2σ⁴/N·Σ_k ρ_k²   (sums over all lags k ∈ ℤ),
  // and with R(e^{jω}) = |H|²: Σρ = |H(1)|²/Σh², Σρ² = (1/M)Σ|H|⁴ / (Σh²)², both from the design.
  const IirCascade lp = design_butterworth_lowpass(4, 20.0, kFs);
  const int m = 1 << 20;
  double h2 = 0.0, h4 = 0.0;
  for (int i = 0; i < m; ++i) {
    const double g = std::norm(lp.response(kFs * i / m, kFs));
    h2 += g;
    h4 += g * g;
  }
  h2 /= m;
  h4 /= m;
  const double sum_rho = 1.0 / h2;
  const double sum_rho2 = h4 / (h2 * h2);
  const double sigma2 = spec.rms_n * spec.rms_n;
  const double variance_bound = 4.0 * sigma2 * std::sqrt(2.0 * sum_rho2 / n);  // 4σ
  const double mean_bound = 4.0 * std::sqrt(sigma2 * sum_rho / n);
  std::printf(
      "noise variance: measured %.6g, expected %.6g, error %.2f %% (4-sigma bound %.2f %%,"
      " effective samples %.0f)\n",
      variance, sigma2, 100.0 * (variance / sigma2 - 1.0), 100.0 * variance_bound / sigma2,
      n / sum_rho2);
  EXPECT_LT(std::abs(variance - sigma2), variance_bound);
  EXPECT_LT(std::abs(mean), mean_bound);
}

/// In-place radix-2 FFT (size a power of two).
void fft(std::vector<std::complex<double>>& a) {
  const std::size_t n = a.size();
  for (std::size_t i = 1, j = 0; i < n; ++i) {
    std::size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(a[i], a[j]);
  }
  for (std::size_t len = 2; len <= n; len <<= 1) {
    const std::complex<double> wl = std::polar(1.0, -2.0 * kPi / static_cast<double>(len));
    for (std::size_t i = 0; i < n; i += len) {
      std::complex<double> w = 1.0;
      for (std::size_t k = 0; k < len / 2; ++k) {
        const std::complex<double> u = a[i + k], v = a[i + k + len / 2] * w;
        a[i + k] = u + v;
        a[i + k + len / 2] = u - v;
        w *= wl;
      }
    }
  }
}

/// Welch one-sided PSD [unit²/Hz]: Hann window, 50 % overlap, segments of `segment` samples.
/// Returns the PSD per bin (bin i at i·fs/segment) and the number of segments averaged.
std::vector<double> welch_psd(const std::vector<double>& x, std::size_t segment, int* segments) {
  std::vector<double> window(segment), psd(segment / 2 + 1, 0.0);
  double window_power = 0.0;
  for (std::size_t i = 0; i < segment; ++i) {
    window[i] =
        0.5 - 0.5 * std::cos(2.0 * kPi * static_cast<double>(i) / static_cast<double>(segment));
    window_power += window[i] * window[i];
  }
  std::vector<std::complex<double>> buffer(segment);
  int count = 0;
  for (std::size_t start = 0; start + segment <= x.size(); start += segment / 2, ++count) {
    for (std::size_t i = 0; i < segment; ++i) buffer[i] = x[start + i] * window[i];
    fft(buffer);
    for (std::size_t i = 0; i < psd.size(); ++i) psd[i] += std::norm(buffer[i]);
  }
  for (std::size_t i = 0; i < psd.size(); ++i) {
    const double one_sided = (i == 0 || i == segment / 2) ? 1.0 : 2.0;
    psd[i] *= one_sided / (kFs * window_power * count);
  }
  *segments = count;
  return psd;
}

struct PsdCase {
  double low_hz;
  int order;
};

/// The noise's Welch PSD is flat at the set level in band and attenuated at 2·f_hi = 40 Hz as
/// the filter's closed form says. (Plain TESTs below, not TEST_P: gtest's parameter registry
/// inlines new/delete pairs that GCC flags against the counting allocator of this binary.)
void check_noise_psd(const PsdCase c) {
  BandLimitedNoise spec;
  spec.psd_n2_per_hz = 1e-4;
  spec.low_hz = c.low_hz;
  spec.high_hz = 20.0;
  spec.filter_order = c.order;
  spec.seed = 5;
  const std::size_t segment = 16384;                            // 0.61 Hz bins
  const std::vector<double> x = noise_sequence(spec, 1 << 21);  // 210 s
  int segments = 0;
  const std::vector<double> psd = welch_psd(x, segment, &segments);
  const double bin_hz = kFs / static_cast<double>(segment);
  const auto expected_gain2 = [&](double f) {
    return c.low_hz > 0.0 ? bandpass_gain2(f, c.low_hz, 20.0, c.order)
                          : lowpass_gain2(f, 20.0, c.order);
  };
  // Each Welch bin of a Gaussian process is ≈ S·χ²_{2K'}/(2K'): relative std 1/√K', with
  // K' = K/1.056 for a Hann window at 50 % overlap. An average over B adjacent bins (≈
  // independent) has relative std 1/√(K'·B). Bounds are 5σ.
  const double bin_rel_std = 1.0 / std::sqrt(segments / 1.056);
  // Flat band: the bins (above DC) where the closed-form |H|² is within 2 % (0.09 dB) of 1.
  double band_sum = 0.0;
  int band_bins = 0;
  double worst_db = 0.0;
  for (std::size_t i = 1; i < psd.size(); ++i) {
    const double f = static_cast<double>(i) * bin_hz;
    const double gain2 = expected_gain2(f);
    if (gain2 < 0.98) continue;
    EXPECT_LT(std::abs(psd[i] / (spec.psd_n2_per_hz * gain2) - 1.0), 5.0 * bin_rel_std)
        << f << " Hz";
    EXPECT_LT(std::abs(psd[i] / spec.psd_n2_per_hz - 1.0), 5.0 * bin_rel_std + 0.02) << f << " Hz";
    worst_db = std::max(worst_db, std::abs(10.0 * std::log10(psd[i] / spec.psd_n2_per_hz)));
    band_sum += psd[i] / gain2;
    ++band_bins;
  }
  ASSERT_GE(band_bins, 5);
  const double band_level = band_sum / band_bins;
  EXPECT_LT(std::abs(band_level / spec.psd_n2_per_hz - 1.0),
            5.0 * bin_rel_std / std::sqrt(band_bins));
  // Out of band: the bins around 2·f_hi = 40 Hz, against the design's closed-form attenuation.
  double stop_sum = 0.0, expected_sum = 0.0;
  int stop_bins = 0;
  for (std::size_t i = 1; i < psd.size(); ++i) {
    const double f = static_cast<double>(i) * bin_hz;
    if (f < 38.0 || f > 42.0) continue;
    stop_sum += psd[i];
    expected_sum += spec.psd_n2_per_hz * expected_gain2(f);
    ++stop_bins;
  }
  const double attenuation_db = 10.0 * std::log10(band_level / (stop_sum / stop_bins));
  const double expected_db = -10.0 * std::log10(expected_gain2(40.0));
  const double stop_rel = 5.0 * bin_rel_std / std::sqrt(stop_bins);
  std::printf(
      "noise PSD (low %.0f Hz, order %d): %d segments, in-band level %.4g (target %.4g,"
      " %d bins, worst bin %.2f dB off flat), attenuation at 40 Hz %.2f dB (closed form "
      "%.2f dB)\n",
      c.low_hz, c.order, segments, band_level, spec.psd_n2_per_hz, band_bins, worst_db,
      attenuation_db, expected_db);
  EXPECT_NEAR(stop_sum / expected_sum, 1.0, stop_rel);
  EXPECT_NEAR(attenuation_db, expected_db, -10.0 * std::log10(1.0 - stop_rel) + 0.1);
}

TEST(NoisePsd, LowPassOrder4FlatInBandAnd24DbDownAtTwiceTheEdge) { check_noise_psd({0.0, 4}); }
TEST(NoisePsd, LowPassOrder2FlatInBandAnd12DbDownAtTwiceTheEdge) { check_noise_psd({0.0, 2}); }
TEST(NoisePsd, BandPassOrder2FlatInBandAndDownAtTwiceTheUpperEdge) { check_noise_psd({5.0, 2}); }

TEST(BandLimitedNoise, SameSeedReplaysAndDifferentSeedsDiffer) {
  BandLimitedNoise spec;
  spec.rms_n = 1.0;
  spec.seed = 3;
  const std::vector<double> a = noise_sequence(spec, 50000);
  const std::vector<double> b = noise_sequence(spec, 50000);
  EXPECT_EQ(a, b);  // bit for bit
  spec.seed = 4;
  const std::vector<double> c = noise_sequence(spec, 50000);
  int equal = 0;
  for (std::size_t k = 1; k < a.size(); ++k) equal += a[k] == c[k] ? 1 : 0;
  EXPECT_EQ(equal, 0);
  // Correlation between the two seeds' sequences ≈ 0 (bound 5/√N_eff, N_eff ≈ 50000/240).
  double ac = 0.0, aa = 0.0, cc = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    ac += a[k] * c[k];
    aa += a[k] * a[k];
    cc += c[k] * c[k];
  }
  EXPECT_LT(std::abs(ac / std::sqrt(aa * cc)), 5.0 / std::sqrt(50000.0 / 240.0));
}

TEST(BandLimitedNoise, IsAFunctionOfPlantTimeWindowedAndReplayedAfterTimeGoesBack) {
  BandLimitedNoise spec;
  spec.rms_n = 1.0;
  spec.seed = 9;
  spec.start_s = 0.5;
  spec.stop_s = 1.0;
  const std::vector<double> reference = noise_sequence(spec, 12000);
  DisturbanceProgram program(1, kTs, {spec});
  EXPECT_EQ(program.force_at(0.25)[0], 0.0);              // before the window
  EXPECT_EQ(program.force_at(0.75)[0], reference[7500]);  // jumped ahead: same value
  EXPECT_EQ(program.force_at(0.75)[0], reference[7500]);  // held within a tick
  EXPECT_EQ(program.force_at(0.6)[0], reference[6000]);   // back in time: replayed
  EXPECT_EQ(program.force_at(1.0)[0], 0.0);               // window closed
  EXPECT_NE(reference[5000], 0.0);                        // open at start_s…
  EXPECT_EQ(reference[4999], 0.0);                        // …not before
}

// ---- sensors and actuator ---------------------------------------------------------------------

TEST(Quantiser, StepIsFullScaleOverTwoToTheBitsAndErrorAtMostHalfAStep) {
  const Quantiser adc{12, 0.0, 0.005};
  const double q = 0.005 / 4096.0;
  EXPECT_DOUBLE_EQ(adc.step(), q);
  double worst = 0.0;
  for (int i = 0; i <= 100000; ++i) {
    const double x = -q / 2 + (0.005 - q) * i / 100000.0;  // [−q/2, FS − q/2]
    const double y = adc.apply(x);
    worst = std::max(worst, std::abs(y - x));
    const double code = y / q;
    EXPECT_NEAR(code, std::round(code), 1e-9) << x;  // always on a level
  }
  EXPECT_LE(worst, q / 2 * (1.0 + 1e-9));
  EXPECT_GT(worst, 0.49 * q);      // and the bound is reached
  EXPECT_EQ(adc.apply(0.0), 0.0);  // mid-tread: zero is a level
  EXPECT_EQ(adc.apply(0.4 * q), 0.0);
  EXPECT_NEAR(adc.apply(0.6 * q), q, 1e-18);
  EXPECT_EQ(adc.apply(-1.0), 0.0);                // clipped at the bottom…
  EXPECT_NEAR(adc.apply(1.0), 0.005 - q, 1e-15);  // …and at full scale
  EXPECT_NEAR(adc.apply(0.005), 0.005 - q, 1e-15);
  const Quantiser bipolar{12, -3.0, 3.0};
  EXPECT_EQ(bipolar.apply(0.0), 0.0);
  EXPECT_DOUBLE_EQ(bipolar.step(), 6.0 / 4096.0);
  EXPECT_EQ(Quantiser{}.apply(1.2345), 1.2345);  // bits = 0: pass-through
}

TEST(SensorModel, NoiseHasItsSigmaAndOffsetItsMeanOnGapAndCurrent) {
  MeasurementModel gap{1e-6, 2e-6, {}};
  MeasurementModel current{1e-3, -5e-3, {}};
  SensorModel sensors(gap, current, 17);
  const int n = 200000;
  double g1 = 0.0, g2 = 0.0, c1 = 0.0, c2 = 0.0;
  PlantSignals s;
  for (int k = 0; k < n; ++k) {
    s.channel_count = 2;
    s.gap_m = {1.6e-3, 1.5e-3};
    s.coil_current_a = {0.93, 0.8};
    sensors.apply(s);
    const double dg = s.gap_m[0] - 1.6e-3, dc = s.coil_current_a[0] - 0.93;
    g1 += dg;
    g2 += dg * dg;
    c1 += dc;
    c2 += dc * dc;
    ASSERT_EQ(s.gap_m[2], 0.0);  // beyond channel_count: untouched
  }
  const double gm = g1 / n, gs = std::sqrt(g2 / n - gm * gm);
  const double cm = c1 / n, cs = std::sqrt(c2 / n - cm * cm);
  // 5σ: mean ± 5σ/√N, std within 5·σ/√(2N).
  EXPECT_NEAR(gm, 2e-6, 5.0 * 1e-6 / std::sqrt(n));
  EXPECT_NEAR(gs, 1e-6, 5.0 * 1e-6 / std::sqrt(2.0 * n));
  EXPECT_NEAR(cm, -5e-3, 5.0 * 1e-3 / std::sqrt(n));
  EXPECT_NEAR(cs, 1e-3, 5.0 * 1e-3 / std::sqrt(2.0 * n));
  // Same seed, same readings; reset() replays.
  SensorModel again(gap, current, 17);
  PlantSignals a, b;
  a.channel_count = b.channel_count = 1;
  sensors.reset();
  sensors.apply(a);
  again.apply(b);
  EXPECT_EQ(a.gap_m[0], b.gap_m[0]);
  EXPECT_EQ(a.coil_current_a[0], b.coil_current_a[0]);
}

TEST(SensorModel, ReadingsWithAnAdcAreOnItsLevels) {
  SensorModel sensors({1e-6, 0.0, {12, 0.0, 0.005}}, {1e-3, 0.0, {10, -3.0, 3.0}}, 1);
  PlantSignals s;
  for (int k = 0; k < 1000; ++k) {
    s.channel_count = 1;
    s.gap_m[0] = 1.6e-3 + 1e-7 * k;
    s.coil_current_a[0] = 0.9;
    sensors.apply(s);
    const double gap_code = s.gap_m[0] / (0.005 / 4096);
    const double current_code = (s.coil_current_a[0] + 3.0) / (6.0 / 1024);
    ASSERT_NEAR(gap_code, std::round(gap_code), 1e-9);
    ASSERT_NEAR(current_code, std::round(current_code), 1e-9);
  }
  EXPECT_THROW(SensorModel({-1.0, 0.0, {}}, {}, 1), std::invalid_argument);
  EXPECT_THROW(SensorModel({}, {0.0, 0.0, {12, 1.0, 1.0}}, 1), std::invalid_argument);
}

TEST(ActuatorSaturation, ClipsToItsOwnLimitsAndSaysSo) {
  const ActuatorSaturation stage{true, -24.0, 24.0};
  std::array<double, 3> v{30.0, -30.0, 5.0};
  EXPECT_TRUE(stage.apply(v));
  EXPECT_EQ(v[0], 24.0);
  EXPECT_EQ(v[1], -24.0);
  EXPECT_EQ(v[2], 5.0);
  EXPECT_FALSE(stage.apply(v));  // already inside
  std::array<double, 1> nan{std::nan("")};
  EXPECT_FALSE(stage.apply(nan));  // NaN is the guard's to reject, not a clip
  EXPECT_TRUE(std::isnan(nan[0]));
  std::array<double, 1> big{100.0};
  EXPECT_FALSE(ActuatorSaturation{}.apply(big));  // disabled: pass-through
  EXPECT_EQ(big[0], 100.0);
  EXPECT_THROW((ActuatorSaturation{true, 1.0, -1.0}.validate()), std::invalid_argument);
}

// ---- the per-tick path ------------------------------------------------------------------------

TEST(DisturbanceRealTimePath, AllocatesNothing) {
  BandLimitedNoise noise;
  noise.channel = 4;
  noise.rms_n = 0.05;
  BandLimitedNoise band = noise;
  band.low_hz = 2.0;
  band.psd_n2_per_hz = 0.0;
  DisturbanceProgram program(5, kTs,
                             {noise, band, StepForce{0, 0.5, 0.1}, SineForce{1, 0.1, 5.0},
                              RotatingUnbalance{2, 3, 1e-5, 300.0}});
  SensorModel sensors({1e-6, 0.0, {12, 0.0, 0.005}}, {1e-3, 0.0, {12, -3.0, 3.0}}, 3);
  const ActuatorSaturation stage{true, -24.0, 24.0};
  PlantSignals s;
  std::array<double, 5> v{};
  double checksum = 0.0;
  {
    maglev::testing::LimitMalloc guard;
    for (int k = 0; k < 20000; ++k) {
      const ChannelArray& f = program.force_at(k * kTs);
      if (k == 10000) program.set_unbalance_speed(4, 400.0, k * kTs);
      if (k == 15000) program.force_at(0.5);  // time back: regenerates in place
      s.channel_count = 5;
      s.gap_m.fill(1.6e-3);
      s.coil_current_a.fill(0.9);
      sensors.apply(s);
      for (std::size_t c = 0; c < v.size(); ++c) v[c] = 10.0 * f[c];
      stage.apply(v);
      checksum += s.gap_m[0] + v[4];
    }
    program.reset();
  }
  EXPECT_TRUE(std::isfinite(checksum));
}

TEST(RotorSpeedProfile, HoldsRampsAndStepsInPlantTime) {
  const RotorSpeedProfile p(314.0, {{1.0, 280.0, 0.5}, {3.0, 300.0, 0.0}});
  EXPECT_EQ(p.at(0.0), 314.0);
  EXPECT_EQ(p.at(0.999), 314.0);
  EXPECT_DOUBLE_EQ(p.at(1.25), 297.0);  // half way down the ramp
  EXPECT_EQ(p.at(1.5), 280.0);
  EXPECT_EQ(p.at(2.9), 280.0);
  EXPECT_EQ(p.at(3.0), 300.0);  // a step
  EXPECT_EQ(p.at(1e6), 300.0);
  EXPECT_TRUE(RotorSpeedProfile().empty());
  EXPECT_THROW(RotorSpeedProfile(314.0, {{1.0, 280.0, 2.0}, {2.0, 300.0, 0.0}}),
               std::invalid_argument);  // starts inside the previous ramp
  EXPECT_THROW(RotorSpeedProfile(314.0, {{1.0, std::nan(""), 0.0}}), std::invalid_argument);
}

}  // namespace
}  // namespace maglev::core
