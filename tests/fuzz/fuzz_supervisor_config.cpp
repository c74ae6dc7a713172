// parse_supervisor_config() on arbitrary text: a config or ConfigError, nothing else.
#include <string>

#include "supervisor/config.h"
#include "tests/fuzz/fuzz_target.h"

using maglev::fuzz::check;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const maglev::supervisor::SupervisorConfig c =
        maglev::supervisor::parse_supervisor_config(text, "fuzz_supervisor.yaml");
    check(!c.default_controller.empty(), "no default controller");
    check(!c.backup_controller || *c.backup_controller != c.default_controller, "backup");
    check(c.switch_lead_ticks >= 1, "switch lead");
    check(c.heartbeat_period_s > 0.0, "heartbeat period");
    check(c.trips.deadline_miss_rate >= 0.0 && c.trips.deadline_miss_rate <= 1.0, "miss rate");
  } catch (const maglev::supervisor::ConfigError&) {
  }
  return 0;
}
