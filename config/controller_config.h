#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>

#include "config/config_error.h"
#include "core/controller.h"

namespace maglev::config {

/// The type-specific `design:` block of a controller file, parsed and range-checked by the
/// registry entry of its `type:` (controller_registry.h). A base class rather than a variant so
/// that a new controller type is one registry entry and one struct, without touching this file.
struct ControllerDesign {
  virtual ~ControllerDesign() = default;
};

/// A controller as loaded from YAML: who it is, which rig model it is designed on, at what period
/// and within which voltage limits, and its design inputs. Loading checks everything that can be
/// checked from the file alone; make_controller() checks the design against the rig. The lines of
/// all keys are kept so that those later checks still name the line.
struct ControllerConfig {
  std::filesystem::path path;  ///< the file it came from
  std::string yaml_text;       ///< the file's text as loaded, for the record
  std::string id;              ///< unique controller id (≤ 31 chars); its key is FNV-1a(id)
  std::string type;            ///< registry name, e.g. "pd", or the name a plugin registers
  /// The plugin library the law comes from (`type: plugin` with `library:`, or a type found on
  /// the plugin search path); empty for a built-in type.
  std::filesystem::path plugin_library;
  std::string description;             ///< free text for status and recordings (≤ 255 chars)
  std::filesystem::path rig_path;      ///< rig file the design is based on, resolved
  double sample_period_s = 1e-4;       ///< Ts the law is discretised for [s]
  core::VoltageLimits voltage_limits;  ///< range the controller clamps its command to [V]
  /// How long one track() + step() may take [s] (`compute_budget_s`, default one sample period).
  /// The host counts every step over it; ten in a row put the controller in FAULT.
  double compute_budget_s = 1e-4;
  std::shared_ptr<const ControllerDesign> design;
  std::map<std::string, int, std::less<>> key_lines;  ///< "design.poles" → line

  /// A ConfigError for `key` at its line in this file.
  ConfigError error(std::string_view key, const std::string& what) const;
};

inline constexpr std::size_t kMaxControllerIdLength = 31;
inline constexpr std::size_t kMaxDescriptionLength = 255;

/// Loads and validates a controller file; throws ConfigError naming file, line and key. The rig
/// file it names is checked to exist, not loaded (see load_design_rig).
ControllerConfig load_controller(const std::filesystem::path& path);
ControllerConfig parse_controller(const std::string& yaml_text, const std::filesystem::path& file);

}  // namespace maglev::config
