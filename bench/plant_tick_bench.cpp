// Cost of one 100 µs plant tick (advance + measure) for every rig in config/rigs/, built exactly
// as plant_server builds its simulator (config::make_plant). The budget is the tick period; the
// issue's target is ≤ 20 µs per tick on this machine. The baseline, measured in the same run, is
// the ball of issue 2 (one 3-state RK4 with 4 sub-steps): every other figure reads against it.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "config/rig_config.h"
#include "core/ball/ball_plant.h"

namespace {

using maglev::config::RigConfig;

// Holds the operating command, so the body is driven, not resting; stops are part of the cost.
void tick_rig(benchmark::State& state, const RigConfig& rig) {
  auto plant = maglev::config::make_plant(rig);
  const maglev::core::LinearModel lin = maglev::config::linearize_rig(rig);
  std::vector<double> command_v(static_cast<std::size_t>(plant->channel_count()));
  for (std::size_t c = 0; c < command_v.size(); ++c)
    command_v[c] = lin.u_op[static_cast<Eigen::Index>(c)];
  maglev::core::PlantSignals signals;
  for (auto _ : state) {
    plant->advance(command_v, rig.sample_period_s);
    plant->measure(signals);
    benchmark::DoNotOptimize(signals);
  }
  state.counters["period_us"] = rig.sample_period_s * 1e6;
}

void baseline_ball(benchmark::State& state) {
  maglev::core::BallPlant plant;
  plant.reset_to_equilibrium(1.6e-3);
  const double command_v[1] = {plant.equilibrium_voltage_v(1.6e-3)};
  maglev::core::PlantSignals signals;
  for (auto _ : state) {
    plant.advance(command_v, 1e-4);
    plant.measure(signals);
    benchmark::DoNotOptimize(signals);
  }
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::RegisterBenchmark("baseline/ball_plant_direct", baseline_ball)
      ->Unit(benchmark::kMicrosecond);
  std::vector<std::filesystem::path> rigs;
  for (const auto& entry : std::filesystem::directory_iterator(
           std::filesystem::path(MAGLEV_SOURCE_DIR) / "config/rigs"))
    if (entry.path().extension() == ".yaml") rigs.push_back(entry.path());
  std::sort(rigs.begin(), rigs.end());
  std::vector<RigConfig> configs;
  configs.reserve(rigs.size());
  for (const auto& path : rigs) configs.push_back(maglev::config::load_rig(path));
  for (const RigConfig& rig : configs) {
    benchmark::RegisterBenchmark(("tick/" + rig.name + " (" + rig.model + ")").c_str(),
                                 [&rig](benchmark::State& s) { tick_rig(s, rig); })
        ->Unit(benchmark::kMicrosecond);
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
