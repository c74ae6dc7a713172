#include "supervisor/names.h"

#include <maglev.h>

#include <algorithm>
#include <array>
#include <cctype>

namespace maglev::supervisor {
namespace {

constexpr std::array<std::string_view, 6> kStateNames = {"IDLE",    "ARMED",   "LEVITATING",
                                                         "TRIPPED", "LANDING", "ESTOP"};

}  // namespace

std::string state_name(std::uint32_t state) {
  if (state < kStateNames.size()) return std::string(kStateNames[state]);
  return "UNKNOWN(" + std::to_string(state) + ")";
}

std::optional<std::uint32_t> state_from_name(std::string_view name) {
  std::string upper(name);
  std::transform(upper.begin(), upper.end(), upper.begin(),
                 [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  for (std::uint32_t i = 0; i < kStateNames.size(); ++i) {
    if (kStateNames[i] == upper) return i;
  }
  return std::nullopt;
}

std::string request_name(std::uint32_t action) {
  switch (action) {
    case msg::REQUEST_ARM:
      return "arm";
    case msg::REQUEST_LEVITATE:
      return "levitate";
    case msg::REQUEST_LAND:
      return "land";
    case msg::REQUEST_ESTOP:
      return "estop";
    case msg::REQUEST_RESET:
      return "reset";
    case msg::REQUEST_ACTIVATE:
      return "activate";
    case msg::REQUEST_STEP:
      return "step";
    case msg::REQUEST_START_RECORDING:
      return "start-recording";
    case msg::REQUEST_STOP_RECORDING:
      return "stop-recording";
    case msg::REQUEST_NOTE:
      return "note";
    case msg::REQUEST_DISARM:
      return "disarm";
    default:
      return "unknown(" + std::to_string(action) + ")";
  }
}

std::optional<std::uint32_t> request_from_name(std::string_view name) {
  // REQUEST_* are 1..REQUEST_NOTE without gaps (idl/maglev.idl).
  for (std::uint32_t action = msg::REQUEST_ARM; action <= msg::REQUEST_NOTE; ++action) {
    if (request_name(action) == name) return action;
  }
  return std::nullopt;
}

std::string trip_cause_name(std::uint32_t cause) {
  switch (cause) {
    case msg::TRIP_NONE:
      return "none";
    case msg::TRIP_GAP_OUT_OF_BAND:
      return "gap out of band";
    case msg::TRIP_OVER_CURRENT:
      return "over-current";
    case msg::TRIP_SATURATION:
      return "saturation";
    case msg::TRIP_DEADLINE_MISS_RATE:
      return "deadline-miss rate";
    case msg::TRIP_CONTROLLER_LOST:
      return "controller lost";
    case msg::TRIP_PLANT_STALE:
      return "plant stale";
    case msg::TRIP_ESTOP:
      return "e-stop";
    case msg::TRIP_RECORDING_FAILED:
      return "recording failed";
    case msg::TRIP_SUPERVISOR_STALLED:
      return "supervisor stalled";
    default:
      return "unknown(" + std::to_string(cause) + ")";
  }
}

std::string plant_mode_name(std::uint32_t mode) {
  switch (mode) {
    case msg::PLANT_MODE_OFF:
      return "OFF";
    case msg::PLANT_MODE_ARMED:
      return "ARMED";
    case msg::PLANT_MODE_LEVITATE:
      return "LEVITATE";
    case msg::PLANT_MODE_LAND:
      return "LAND";
    case msg::PLANT_MODE_FALLBACK:
      return "FALLBACK";
    case msg::PLANT_MODE_ESTOP:
      return "ESTOP";
    default:
      return "UNKNOWN(" + std::to_string(mode) + ")";
  }
}

}  // namespace maglev::supervisor
