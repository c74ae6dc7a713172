// The multisine test voltage: periodic to the bit, its power exactly on the requested lines with
// the requested amplitude, a Schroeder crest factor, its window, and its allocation-free tick.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>

#include "core/injection.h"
#include "tests/common/limit_malloc.h"

namespace maglev::core {
namespace {

constexpr double kTs = 1e-4;

MultisineInjection forty_lines() {
  MultisineInjection spec;
  spec.channel = 0;
  spec.amplitude_v = 0.1;
  spec.period_s = 0.2;  // 2000 samples, lines at multiples of 5 Hz
  spec.harmonics = harmonics_in_band(spec.period_s, 5.0, 200.0);
  return spec;
}

std::complex<double> dft_bin(const std::vector<double>& x, std::size_t h) {
  std::complex<double> sum = 0.0;
  const double n = static_cast<double>(x.size());
  for (std::size_t k = 0; k < x.size(); ++k) {
    sum +=
        x[k] * std::polar(1.0, -2.0 * std::numbers::pi * static_cast<double>(h * k % x.size()) / n);
  }
  return sum;
}

TEST(Multisine, RepeatsExactlyEveryPeriodFromTickZero) {
  const Multisine m(forty_lines(), kTs);
  ASSERT_EQ(m.period_samples(), 2000u);
  ASSERT_EQ(m.spec().harmonics.size(), 40u);
  for (std::uint64_t k = 0; k < 2000; k += 7) {
    EXPECT_EQ(m.value_v(k), m.value_v(k + 2000));
    EXPECT_EQ(m.value_v(k), m.value_v(k + 2000 * 5000));  // after 1000 s of plant time too
  }
  // The table is the closed form Σ a·cos(2π h k/N + φ) with Schroeder's phases.
  const double k_lines = 40.0;
  for (std::uint64_t k : {0ull, 1ull, 333ull, 1999ull}) {
    double expected = 0.0;
    for (int i = 0; i < 40; ++i) {
      const double phase = -std::numbers::pi * i * (i + 1.0) / k_lines;
      expected +=
          0.1 *
          std::cos(2.0 * std::numbers::pi * (i + 1.0) * static_cast<double>(k) / 2000.0 + phase);
    }
    EXPECT_NEAR(m.value_v(k), expected, 1e-12) << "k = " << k;
  }
}

TEST(Multisine, PowerSitsOnTheRequestedLinesOnly) {
  MultisineInjection spec = forty_lines();
  spec.harmonics = {1, 3, 4, 10, 57};
  const Multisine m(spec, kTs);
  const std::vector<double>& x = m.period();
  const double n = static_cast<double>(x.size());
  for (std::size_t h = 0; h < 200; ++h) {
    const double magnitude = std::abs(dft_bin(x, h)) * 2.0 / n;  // the line's amplitude
    const bool excited = h == 1 || h == 3 || h == 4 || h == 10 || h == 57;
    EXPECT_NEAR(magnitude, excited ? 0.1 : 0.0, 1e-12) << "harmonic " << h;
  }
  EXPECT_NEAR(m.line_frequency_hz(4), 57 / 0.2, 1e-12);
}

TEST(Multisine, SchroederPhasesKeepTheCrestFactorLow) {
  const Multisine m(forty_lines(), kTs);
  double sum2 = 0.0;
  for (const double v : m.period()) sum2 += v * v;
  const double rms = std::sqrt(sum2 / static_cast<double>(m.period_samples()));
  EXPECT_NEAR(rms, m.rms_v(), 1e-12);
  EXPECT_NEAR(rms, 0.1 * std::sqrt(20.0), 1e-12);
  const double crest = m.peak_v() / rms;
  std::printf("40-line Schroeder multisine: crest factor %.3f (all phases zero: %.3f)\n", crest,
              40 * 0.1 / rms);
  // Zero phases would peak at K·a = 4 V, a crest of √(2K) = 8.9.
  EXPECT_LT(crest, 2.0);
  EXPECT_GT(crest, std::sqrt(2.0));  // no multisine beats a single sine's
}

TEST(Multisine, OnlyInsideItsWindow) {
  MultisineInjection spec = forty_lines();
  spec.start_s = 1.0;
  spec.stop_s = 2.0;
  const Multisine m(spec, kTs);
  EXPECT_FALSE(m.window_holds(9999));
  EXPECT_TRUE(m.window_holds(10000));
  EXPECT_TRUE(m.window_holds(19999));
  EXPECT_FALSE(m.window_holds(20000));
  EXPECT_EQ(m.value_v(9999), 0.0);
  // Inside the window the phase still refers to tick 0 (k mod N), not to start_s.
  EXPECT_EQ(m.value_v(10001), m.period()[10001 % 2000]);
  EXPECT_TRUE(Multisine().empty());
  EXPECT_EQ(Multisine().value_v(5), 0.0);
}

TEST(Multisine, InvalidSpecsAreRefused) {
  const auto refused = [](auto change) {
    MultisineInjection spec = forty_lines();
    change(spec);
    EXPECT_THROW(Multisine(spec, kTs), std::invalid_argument);
  };
  refused([](MultisineInjection& s) { s.period_s = 0.20003; });  // not whole samples
  refused([](MultisineInjection& s) { s.amplitude_v = 0.0; });
  refused([](MultisineInjection& s) { s.amplitude_v = NAN; });
  refused([](MultisineInjection& s) { s.harmonics.clear(); });
  refused([](MultisineInjection& s) { s.harmonics = {3, 2}; });
  refused([](MultisineInjection& s) { s.harmonics = {0}; });
  refused([](MultisineInjection& s) { s.harmonics = {1000}; });  // N/2: Nyquist
  refused([](MultisineInjection& s) { s.channel = -1; });
  refused([](MultisineInjection& s) { s.stop_s = s.start_s; });
  EXPECT_THROW(harmonics_in_band(0.2, 1.0, 4.0), std::invalid_argument);
}

TEST(Multisine, LogSpacedLinesAreDistinctHarmonicsInTheBand) {
  const std::vector<int> lines = harmonics_in_band(0.5, 2.0, 1000.0, 12);  // 2 Hz steps
  ASSERT_GE(lines.size(), 25u);
  EXPECT_EQ(lines.front(), 1);
  EXPECT_EQ(lines.back(), 500);
  for (std::size_t i = 1; i < lines.size(); ++i) EXPECT_GT(lines[i], lines[i - 1]);
}

TEST(Multisine, TheTickAllocatesNothing) {
  const Multisine m(forty_lines(), kTs);
  double sum = 0.0;
  {
    maglev::testing::LimitMalloc guard;
    for (std::uint64_t k = 0; k < 100000; ++k) sum += m.value_v(k);
  }
  EXPECT_NEAR(sum, 0.0, 1e-9);  // 50 whole periods of a signal without DC
}

}  // namespace
}  // namespace maglev::core
