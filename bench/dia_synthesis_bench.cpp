// Cost of one H∞ DIA synthesis (paper 001, reconstructed generalized plant, γ = 1) and of a γ
// bisection on it, next to the baseline that dominates them: one LQR solve_care of the same
// state dimension, so the ratio says how much the two indefinite Riccati equations, (A3), (A4)
// and the controller assembly cost on top of a plain Riccati solve.
#include <benchmark/benchmark.h>

#include <Eigen/Dense>

#include "core/design/care.h"
#include "core/design/hinf.h"

namespace {

using maglev::core::design::GeneralizedPlant;

// Per magnet of Steel Plate 1 (Table 3, force-balanced Kx = 2mg/(X+x0), Ki = 2mg/I), state
// [x, ẋ, x_v], W_v = 5e3/(s + 0.01), W_w = 0.5, Θ = diag(1e-2, 1e-4), ρ = 1e-6.
GeneralizedPlant dia_plant() {
  const double m = 0.134, g = 9.8, d = 7.8e-3, current = 0.309;
  const double kx = 2 * m * g / d, ki = 2 * m * g / current;
  GeneralizedPlant p;
  p.A.resize(3, 3);
  p.A << 0, 1, 0, kx / m, 0, 5e3 / m, 0, 0, -1e-2;
  p.B1 = Eigen::MatrixXd::Zero(3, 2);
  p.B1(2, 1) = 1;
  p.B2 = Eigen::Vector3d(0, -ki / m, 0);
  p.C1 = Eigen::MatrixXd::Zero(3, 3);
  p.C1(0, 0) = 1e-2;
  p.C1(1, 1) = 1e-4;
  p.D11 = Eigen::MatrixXd::Zero(3, 2);
  p.D12 = Eigen::Vector3d(0, 0, 1e-6);
  p.C2 = Eigen::RowVector3d(1, 0, 0);
  p.D21 = Eigen::RowVector2d(0.5, 0);
  p.D22 = Eigen::MatrixXd::Zero(1, 1);
  return p;
}

// The baseline is an LQR of the same plant with Q = I, R = 1: solve_care on the DIA weights
// themselves (Q = C1ᵀC1 ~ 1e-4, B2·R⁻¹·B2ᵀ ~ 4e15) reports a false imaginary-axis eigenvalue,
// because its axis test is relative to ‖H‖; solve_are_stabilising balances the blocks first.
void BM_CareBaselineSameSize(benchmark::State& state) {
  const GeneralizedPlant p = dia_plant();
  const Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(3, 3);
  const Eigen::MatrixXd R = Eigen::MatrixXd::Identity(1, 1);
  for (auto _ : state) {
    benchmark::DoNotOptimize(maglev::core::design::solve_care(p.A, p.B2, Q, R));
  }
}
BENCHMARK(BM_CareBaselineSameSize)->Unit(benchmark::kMicrosecond);

void BM_DiaSynthesisGamma1(benchmark::State& state) {
  const GeneralizedPlant p = dia_plant();
  maglev::core::design::HinfOptions options;
  options.dia_weight_N = 1.013e-2 * Eigen::MatrixXd::Identity(3, 3);
  for (auto _ : state) {
    benchmark::DoNotOptimize(maglev::core::design::hinf_central(p, 1.0, options));
  }
}
BENCHMARK(BM_DiaSynthesisGamma1)->Unit(benchmark::kMicrosecond);

void BM_DiaBisection(benchmark::State& state) {
  const GeneralizedPlant p = dia_plant();
  std::size_t steps = 0;
  for (auto _ : state) {
    const auto b = maglev::core::design::hinf_bisect(p, 1e-3, 10.0, 1e-3);
    steps = b.log.size();
    benchmark::DoNotOptimize(b.gamma);
  }
  state.counters["steps"] = static_cast<double>(steps);
}
BENCHMARK(BM_DiaBisection)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
