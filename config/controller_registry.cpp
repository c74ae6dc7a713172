#include "config/controller_registry.h"

#include <array>
#include <cmath>

#include "config/amb_controllers.h"
#include "config/ball_controllers.h"
#include "config/hinf_dia_controller.h"
#include "config/linear_controllers.h"

namespace maglev::config {
namespace {

/// The table. A new controller type is one line here plus its parse/build functions.
const std::array<ControllerType, 8>& registry() {
  static const std::array<ControllerType, 8> types{
      pd_controller_type(),          servo_controller_type(),      pid_controller_type(),
      state_space_controller_type(), zero_power_controller_type(), integral_controller_type(),
      unbalance_controller_type(),   hinf_dia_controller_type(),
  };
  return types;
}

}  // namespace

std::span<const ControllerType> controller_types() { return registry(); }

const ControllerType* find_controller_type(std::string_view name) {
  for (const ControllerType& type : registry()) {
    if (type.name == name) return &type;
  }
  return nullptr;
}

std::vector<std::string> controller_warnings(const ControllerConfig& config, const RigConfig& rig) {
  const ControllerType* type = find_controller_type(config.type);
  if (type == nullptr || type->warnings == nullptr) return {};
  return type->warnings(config, rig);
}

RigConfig load_design_rig(const ControllerConfig& config) { return load_rig(config.rig_path); }

std::unique_ptr<core::Controller> make_controller(const ControllerConfig& config,
                                                  const RigConfig& rig) {
  const ControllerType* type = find_controller_type(config.type);
  if (type == nullptr || config.design == nullptr) {
    throw config.error("type", "unknown controller type '" + config.type + "'");
  }
  // A law discretised for one period misbehaves at another: refuse rather than run it.
  if (std::abs(config.sample_period_s - rig.sample_period_s) > 1e-9 * rig.sample_period_s) {
    throw config.error("sample_period_s", "is " + format_number(config.sample_period_s) +
                                              " s, the rig " + rig.path.string() + " ticks at " +
                                              format_number(rig.sample_period_s) + " s");
  }
  if (config.voltage_limits.min_v < rig.limits.voltage_min_v) {
    throw config.error("limits.voltage_min_v", "is below the rig's voltage_min_v (" +
                                                   format_number(rig.limits.voltage_min_v) +
                                                   " V in " + rig.path.string() + ")");
  }
  if (config.voltage_limits.max_v > rig.limits.voltage_max_v) {
    throw config.error("limits.voltage_max_v", "is above the rig's voltage_max_v (" +
                                                   format_number(rig.limits.voltage_max_v) +
                                                   " V in " + rig.path.string() + ")");
  }
  return type->build(config, rig);
}

}  // namespace maglev::config
