#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <span>

namespace maglev::core::layout {

/// The GA's random numbers, the same on every platform: std::mt19937_64 and std::seed_seq are
/// specified to the bit by the C++ standard, but the standard distributions are not (libstdc++
/// and libc++ differ), so the few distributions the GA needs are written here on the raw 64-bit
/// stream with integer arithmetic (uniform() is an exact scaling). Seeded from a list of integers
/// (the study's seed, weighting, gap and run indices), so every run has its own stream whatever
/// thread runs it.
class RandomStream {
 public:
  explicit RandomStream(std::span<const std::uint32_t> seed_words) {
    std::seed_seq seq(seed_words.begin(), seed_words.end());
    engine_.seed(seq);
  }

  std::uint64_t bits() { return engine_(); }
  /// Uniform on [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  /// Uniform integer in [0, n) (n > 0), unbiased (rejection of the short last bucket).
  std::uint64_t below(std::uint64_t n) {
    const std::uint64_t limit = UINT64_MAX - UINT64_MAX % n;
    std::uint64_t x;
    do {
      x = engine_();
    } while (x >= limit);
    return x % n;
  }
  /// The threshold for chance(): p in [0, 1] as a fraction of 2³² (resolution 2.3e-10).
  static std::uint64_t threshold(double p) {
    return static_cast<std::uint64_t>(std::llround(std::clamp(p, 0.0, 1.0) * 0x1.0p32));
  }
  /// True with probability threshold/2³², from 32 random bits (half a draw: per-gene trials such
  /// as a 1 % mutation cost a draw per two genes, and no floating point).
  bool chance(std::uint64_t threshold_2_32) {
    if (!half_ready_) {
      half_ = engine_();
      half_ready_ = true;
      return (half_ & 0xffffffffu) < threshold_2_32;
    }
    half_ready_ = false;
    return (half_ >> 32) < threshold_2_32;
  }

 private:
  std::mt19937_64 engine_;
  std::uint64_t half_ = 0;
  bool half_ready_ = false;
};

}  // namespace maglev::core::layout
