// Cost of one controller tick, track() + step(), for the laws controller_node runs at 10 kHz, next
// to baselines measured in the same run (an empty tick and a plain 3×3 matrix-vector product),
// (renormalised each time so it stays finite), so the figures are read against this machine rather
// than as absolutes. Targets: PID ≤ 50 ns, a third-order state-space law ≤ 200 ns. The applied
// voltage differs from each law's own output, so track() always takes its correcting (standby)
// path, the more expensive one.
#include <benchmark/benchmark.h>

#include <Eigen/Dense>
#include <array>
#include <cstdint>

#include "core/ball/ball_designs.h"
#include "core/ball/ball_plant.h"
#include "core/ball/pd_controller.h"
#include "core/pid_controller.h"
#include "core/servo_state_feedback.h"
#include "core/state_space_controller.h"

namespace {

using namespace maglev::core;

/// A tick's sample with a slowly moving gap, so nothing is constant-folded.
PlantSignals sample(std::uint64_t k, double applied_v) {
  PlantSignals s;
  s.channel_count = 1;
  s.seq = k;
  s.gap_m[0] = 1.6e-3 + 1e-9 * static_cast<double>(k & 1023U);
  s.reference_m[0] = 1.6e-3;
  s.coil_current_a[0] = 0.93;
  s.applied_voltage_v[0] = applied_v;
  return s;
}

void run_controller(benchmark::State& state, Controller& controller) {
  std::array<double, 1> u{9.3};
  std::uint64_t k = 0;
  for (auto _ : state) {
    const PlantSignals s = sample(k++, u[0] + 1e-3);
    controller.track(s);
    controller.step(s, u);
    benchmark::DoNotOptimize(u);
  }
}

PidControllerConfig pid_config() {
  PidControllerConfig c;
  c.gains[0] = {8437.87, 51793.9, 70.4734};
  c.bias_v[0] = 9.3255;
  c.anti_windup_gain_per_s = 1e4;
  return c;
}

/// The PID above as a third-order state-space law (states: integral, filter, previous input).
StateSpaceControllerConfig third_order_config() {
  const PidControllerConfig pid = pid_config();
  const double ts = pid.sample_period_s, tau = pid.derivative_time_constant_s;
  const double a = (2 * tau - ts) / (2 * tau + ts), b = 2 / (2 * tau + ts);
  const PidGains& g = pid.gains[0];
  StateSpaceControllerConfig c;
  c.Ad = Eigen::Matrix3d{{1, 0, 0}, {0, a, -b}, {0, 0, 0}};
  c.Bd = Eigen::Vector3d{ts * g.ki_v_per_m_s, b, 1};
  c.Cd = Eigen::RowVector3d{1, g.kd_v_s_per_m * a, -g.kd_v_s_per_m * b};
  c.Dd = Eigen::MatrixXd::Constant(1, 1, g.kp_v_per_m + g.kd_v_s_per_m * b);
  c.u_op = Eigen::VectorXd::Constant(1, pid.bias_v[0]);
  return c;
}

void BM_BaselineEmptyTick(benchmark::State& state) {
  std::array<double, 1> u{9.3};
  std::uint64_t k = 0;
  for (auto _ : state) {
    const PlantSignals s = sample(k++, u[0] + 1e-3);
    u[0] = s.gap_m[0];
    benchmark::DoNotOptimize(u);
  }
}
BENCHMARK(BM_BaselineEmptyTick);

void BM_BaselineMatVec3(benchmark::State& state) {
  const Eigen::Matrix3d a = Eigen::Matrix3d::Random();
  Eigen::Vector3d x = Eigen::Vector3d::Random();
  for (auto _ : state) {
    x = (a * x).normalized();
    benchmark::DoNotOptimize(x);
  }
}
BENCHMARK(BM_BaselineMatVec3);

void BM_PidTrackStep(benchmark::State& state) {
  PidController pid(pid_config());
  run_controller(state, pid);
}
BENCHMARK(BM_PidTrackStep);

void BM_StateSpace3TrackStep(benchmark::State& state) {
  StateSpaceController ss(third_order_config());
  run_controller(state, ss);
}
BENCHMARK(BM_StateSpace3TrackStep);

void BM_ServoTrackStep(benchmark::State& state) {
  ServoStateFeedbackController servo(design_ball_servo(BallParameters{}));
  run_controller(state, servo);
}
BENCHMARK(BM_ServoTrackStep);

void BM_PdTrackStep(benchmark::State& state) {
  PdController pd(design_ball_pd(BallParameters{}));
  run_controller(state, pd);
}
BENCHMARK(BM_PdTrackStep);

}  // namespace

BENCHMARK_MAIN();
