// parse_scenario() on arbitrary text, for a rig as wide as the wire types allow. A scenario that
// loads promises (scenario.h) that its program and sensors can be built for that rig, so they
// are built and run for a few ticks too.
#include <cmath>
#include <string>

#include "config/config_error.h"
#include "config/scenario.h"
#include "core/signals.h"
#include "tests/fuzz/fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  constexpr int kChannels = maglev::core::kMaxChannels;
  constexpr double kSamplePeriodS = 1e-4;
  maglev::config::Scenario scenario;
  try {
    scenario =
        maglev::config::parse_scenario(text, "fuzz_scenario.yaml", kChannels, kSamplePeriodS);
  } catch (const maglev::config::ConfigError&) {
    return 0;
  }
  // Outside the try: anything these throw is a scenario that loaded but cannot run.
  maglev::core::DisturbanceProgram program = scenario.make_program();
  maglev::core::SensorModel sensors = scenario.make_sensors();
  // A few ticks, not a long run: noise sources advance their generator tick by tick.
  maglev::core::PlantSignals signals{};
  signals.channel_count = kChannels;
  for (int k = 0; k < 8; ++k) {
    const maglev::core::ChannelArray& force = program.force_at(k * kSamplePeriodS);
    for (int c = 0; c < kChannels; ++c) {
      maglev::fuzz::check(std::isfinite(force[c]), "disturbance force is not finite");
    }
    sensors.apply(signals);
  }
  return 0;
}
