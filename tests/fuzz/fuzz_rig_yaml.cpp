// parse_rig() on arbitrary text: it must return a rig or throw ConfigError, nothing else.
#include <string>

#include "config/rig_config.h"
#include "tests/fuzz/fuzz_target.h"

using maglev::fuzz::check;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  // Named as if it sat beside the real rigs, so relative fallback_controller paths in the seeds
  // resolve and the fuzzer gets past that check into the rest of the file.
  const std::filesystem::path file = MAGLEV_SOURCE_DIR "/config/rigs/fuzz.yaml";
  try {
    const maglev::config::RigConfig rig = maglev::config::parse_rig(text, file);
    // What rig_config.h promises of a loaded rig, which the wire types and processes rely on.
    check(rig.name.size() <= maglev::config::kMaxRigNameLength, "rig name too long");
    check(rig.plant_type != nullptr && rig.plant != nullptr, "rig without a plant");
    check(rig.sample_period_s > 0.0 && rig.sample_period_s <= 1.0, "sample period out of range");
    check(rig.limits.voltage_min_v <= 0.0 && rig.limits.voltage_max_v > 0.0, "limits");
    for (const std::string& c : rig.channels) {
      check(!c.empty() && c.size() <= maglev::config::kMaxChannelNameLength, "channel name");
    }
  } catch (const maglev::config::ConfigError&) {
    // The documented way to refuse a file.
  }
  return 0;
}
