#include "core/layout/superpose.h"

#include <algorithm>
#include <cmath>

namespace maglev::core::layout {

namespace {

constexpr int kBlock = 512;  // 4 KiB of out: stays in L1 while the columns stream past
constexpr int kLanes = 8;

}  // namespace

// An AVX2 clone where the CPU has it (ifunc, chosen at load time): twice the SSE2 baseline's
// throughput on this loop. "avx2" does not enable FMA, so both clones round every product and sum
// alike and give the same bits; -O3 (CMakeLists) lets GCC vectorise the loops.
__attribute__((target_clones("avx2", "default"))) DeflectionMeasures superpose_and_measure(
    const double* base, std::span<const double> coefficient, std::span<const double* const> column,
    double* out, int n) {
  double sum[kLanes] = {0, 0, 0, 0, 0, 0, 0, 0};
  double peak[kLanes] = {0, 0, 0, 0, 0, 0, 0, 0};
  const std::size_t columns = coefficient.size();
  for (int first = 0; first < n; first += kBlock) {
    const int count = std::min(kBlock, n - first);
    double* __restrict y = out + first;
    if (y != base + first) std::copy(base + first, base + first + count, y);
    for (std::size_t k = 0; k < columns; ++k) {
      const double a = coefficient[k];
      const double* __restrict x = column[k] + first;
      for (int i = 0; i < count; ++i) y[i] += a * x[i];
    }
    int i = 0;
    for (; i + kLanes <= count; i += kLanes) {
      for (int j = 0; j < kLanes; ++j) {
        const double v = std::abs(y[i + j]);
        sum[j] += v;
        peak[j] = std::max(peak[j], v);
      }
    }
    for (; i < count; ++i) {
      const double v = std::abs(y[i]);
      sum[0] += v;
      peak[0] = std::max(peak[0], v);
    }
  }
  double total = 0.0, largest = 0.0;
  for (int j = 0; j < kLanes; ++j) {
    total += sum[j];
    largest = std::max(largest, peak[j]);
  }
  return {total / n, largest};
}

}  // namespace maglev::core::layout
