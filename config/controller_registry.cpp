#include "config/controller_registry.h"

#include <array>
#include <cmath>

#include "config/amb_controllers.h"
#include "config/ball_controllers.h"
#include "config/hinf_dia_controller.h"
#include "config/linear_controllers.h"
#include "config/plugin_library.h"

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

/// A plugin's law, built and then held to what the host relies on: a law for this rig's channels,
/// at this period, inside the file's limits (the clamp the host applies is the law's own).
std::unique_ptr<core::Controller> build_plugin(const ControllerConfig& config, const RigConfig& rig,
                                               const PluginDesign& plugin) {
  const std::string who = "plugin '" + config.type + "' (" + plugin.library->path.string() + ")";
  std::unique_ptr<core::Controller> law;
  try {
    law = plugin.library->plugin->build(*plugin.design, plugin_build_context(config, rig));
  } catch (const ConfigError&) {
    throw;
  } catch (const std::exception& e) {
    throw config.error("design", who + " could not build its law: " + e.what());
  } catch (...) {
    throw config.error("design", who + " threw a non-standard exception building its law");
  }
  if (law == nullptr) throw config.error("design", who + " built no law");
  if (law->channel_count() != rig.channel_count()) {
    throw config.error("design", who + " built a law for " + std::to_string(law->channel_count()) +
                                     " channels, the rig " + rig.path.string() + " has " +
                                     std::to_string(rig.channel_count()));
  }
  if (std::abs(law->sample_period_s() - config.sample_period_s) > 1e-9 * config.sample_period_s) {
    throw config.error("design", who + " built a law for " + format_number(law->sample_period_s()) +
                                     " s, the file says " + format_number(config.sample_period_s));
  }
  const core::VoltageLimits& limits = law->voltage_limits();
  if (!(limits.min_v >= config.voltage_limits.min_v &&
        limits.max_v <= config.voltage_limits.max_v && limits.min_v < limits.max_v)) {
    throw config.error("design", who + " clamps to [" + format_number(limits.min_v) + ", " +
                                     format_number(limits.max_v) +
                                     "] V, outside the file's limits");
  }
  return law;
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
  if (const auto* plugin = dynamic_cast<const PluginDesign*>(config.design.get())) {
    try {
      return plugin->library->plugin->warnings(*plugin->design, plugin_build_context(config, rig));
    } catch (const std::exception& e) {
      throw config.error("design", "plugin '" + config.type + "' warnings failed: " + e.what());
    }
  }
  const ControllerType* type = find_controller_type(config.type);
  if (type == nullptr || type->warnings == nullptr) return {};
  return type->warnings(config, rig);
}

RigConfig load_design_rig(const ControllerConfig& config) { return load_rig(config.rig_path); }

std::unique_ptr<core::Controller> make_controller(const ControllerConfig& config,
                                                  const RigConfig& rig) {
  const auto* plugin = dynamic_cast<const PluginDesign*>(config.design.get());
  const ControllerType* type = find_controller_type(config.type);
  if ((type == nullptr && plugin == nullptr) || config.design == nullptr) {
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
  if (plugin != nullptr) return build_plugin(config, rig, *plugin);
  return type->build(config, rig);
}

}  // namespace maglev::config
