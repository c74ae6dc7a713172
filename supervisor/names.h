// Human-readable names of the supervisor's wire enumerations (states, requests,
// trip causes, plant modes), shared by the state machine's event texts and the CLI.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace maglev::supervisor {

/// "IDLE", "ARMED", ... for SUPERVISOR_STATE_*; "UNKNOWN(n)" otherwise.
std::string state_name(std::uint32_t state);
/// The SUPERVISOR_STATE_* value of a name (case-insensitive), if it is one.
std::optional<std::uint32_t> state_from_name(std::string_view name);
/// "arm", "levitate", ... for REQUEST_*.
std::string request_name(std::uint32_t action);
/// The REQUEST_* value of a name request_name() gives ("start-recording", ...), if it is one:
/// what `supervisor ctl` and the dashboard's gateway accept.
std::optional<std::uint32_t> request_from_name(std::string_view name);
/// "gap out of band", "over-current", ... for TRIP_*.
std::string trip_cause_name(std::uint32_t cause);
/// "OFF", "ARMED", "LEVITATE", ... for PLANT_MODE_*.
std::string plant_mode_name(std::uint32_t mode);

}  // namespace maglev::supervisor
