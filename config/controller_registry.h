#pragma once

#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "config/controller_config.h"
#include "config/rig_config.h"
#include "config/yaml_map.h"
#include "core/controller.h"

namespace maglev::config {

/// One controller type a file's `type:` can name: how to read its `design:` block and how to
/// turn it into a running core::Controller for a rig. The registry is a plain table of these
/// (controller_registry.cpp): adding PID, state-space or H∞ controllers is one new entry, and
/// every process and tool that loads controllers gets it at once.
struct ControllerType {
  std::string_view name;     ///< value of `type:`
  std::string_view summary;  ///< one line for --help and error messages
  /// Reads every key of `design` (the caller calls finish()); throws ConfigError.
  std::shared_ptr<const ControllerDesign> (*parse_design)(YamlMap& design);
  /// Builds the controller on `rig`'s model; throws ConfigError (use config.error()).
  std::unique_ptr<core::Controller> (*build)(const ControllerConfig& config, const RigConfig& rig);
  /// What an operator must know before running the built law (e.g. an unstable controller pole:
  /// never run it open loop), one sentence each; nullptr: nothing to say. Throws ConfigError.
  std::vector<std::string> (*warnings)(const ControllerConfig& config,
                                       const RigConfig& rig) = nullptr;
};

/// All registered types.
std::span<const ControllerType> controller_types();
/// The type named `name`, or nullptr.
const ControllerType* find_controller_type(std::string_view name);

/// Builds the configured controller designed on `rig` (normally load_design_rig(config)). Checks
/// what needs both files (same sample period, controller limits within the rig's) and turns
/// design failures (uncontrollable model, unreachable poles) into ConfigError.
std::unique_ptr<core::Controller> make_controller(const ControllerConfig& config,
                                                  const RigConfig& rig);

/// The configured type's warnings for this rig (empty for most); controller_node logs them at load.
std::vector<std::string> controller_warnings(const ControllerConfig& config, const RigConfig& rig);

/// The rig the controller names as its design model.
RigConfig load_design_rig(const ControllerConfig& config);

}  // namespace maglev::config
