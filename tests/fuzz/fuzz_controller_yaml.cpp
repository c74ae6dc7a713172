// parse_controller() on arbitrary text: it must return a controller or throw ConfigError.
#include <string>

#include "config/controller_config.h"
#include "tests/fuzz/fuzz_target.h"

using maglev::fuzz::check;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  // Beside the real controllers, so the seeds' `rig: ../rigs/...` exists and parsing goes on.
  const std::filesystem::path file = MAGLEV_SOURCE_DIR "/config/controllers/fuzz.yaml";
  try {
    const maglev::config::ControllerConfig c = maglev::config::parse_controller(text, file);
    check(!c.id.empty() && c.id.size() <= maglev::config::kMaxControllerIdLength, "id length");
    check(c.description.size() <= maglev::config::kMaxDescriptionLength, "description length");
    check(c.sample_period_s > 0.0, "sample period");
    check(c.voltage_limits.max_v > c.voltage_limits.min_v, "voltage limits");
    check(c.design != nullptr, "controller without a design");
  } catch (const maglev::config::ConfigError&) {
  }
  return 0;
}
