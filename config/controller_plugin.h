#pragma once

// The controller plugin ABI: what a shared library must export so that controller_node can run
// a control law that was compiled outside this repository (`type: plugin` in a controller file,
// or the type name the library registers). This header is the whole contract; it is installed
// with the SDK (`find_package(maglev_hil)`, `maglev_add_controller_plugin`) and depends only on
// core's controller interface, signals and linear models.
//
// A plugin library exports one C function, MAGLEV_CONTROLLER_PLUGIN_ENTRY's
// `maglev_controller_plugin`, that returns the ABI version the library was compiled against and
// its ControllerPlugin object. The host checks the version before it touches the object: the
// object is a C++ class, so its layout is only known for the version the host was built with.
// The version changes whenever anything in this file, core/controller.h or core/signals.h
// changes in a way that breaks a compiled plugin.
//
// A plugin's track() and step() run on the 10 kHz path under the same rules as the built-in
// laws (core/controller.h): no allocation, no lock, no I/O. The host enforces what it can: it
// times every step against the file's compute budget, catches exceptions, withholds non-finite
// voltages, checks allocations with `controller_node --check-allocations`, and puts the
// controller in FAULT for each (controller_node/controller_host.h).

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/controller.h"
#include "core/linear_model.h"

namespace maglev::plugin {

/// The ABI this header describes.
inline constexpr std::uint32_t kControllerPluginAbiVersion = 1;

/// The strict reader of the controller file's `design:` block, as the host hands it to a plugin.
/// It is the project's own YAML reader behind a virtual interface (so a plugin links nothing of
/// the host's): every key must be asked for, the host rejects the ones that were not after
/// parse_design() returns, and every failure is a config::ConfigError (a std::runtime_error)
/// naming the file, the line and the dotted key. Numbers must be finite.
class DesignReader {
 public:
  virtual ~DesignReader() = default;

  virtual bool has(std::string_view key) const = 0;
  /// Required finite number.
  virtual double number(std::string_view key) = 0;
  virtual std::optional<double> optional_number(std::string_view key) = 0;
  /// Required number > 0 (≥ 0 with zero_allowed).
  virtual double positive_number(std::string_view key, bool zero_allowed = false) = 0;
  /// Required integer in [min, max].
  virtual std::int64_t integer(std::string_view key, std::int64_t min, std::int64_t max) = 0;
  /// Required non-empty scalar string.
  virtual std::string text(std::string_view key) = 0;
  virtual std::optional<std::string> optional_text(std::string_view key) = 0;
  /// Required `true` or `false`.
  virtual bool boolean(std::string_view key) = 0;
  /// Required non-empty sequence of finite numbers, e.g. `zeros_rad_s: [-20, -30]`.
  virtual std::vector<double> numbers(std::string_view key) = 0;
  /// Required nested mapping, read under the same rules (its unknown keys are refused too).
  virtual DesignReader& map(std::string_view key) = 0;
  /// Throws the host's error at the key's line (for checks the plugin makes itself).
  [[noreturn]] virtual void fail(std::string_view key, const std::string& what) const = 0;
};

/// A plugin's parsed design block: whatever the plugin keeps between reading the file and
/// building the law. The host only owns and destroys it.
class Design {
 public:
  virtual ~Design() = default;
};

/// The rig the controller is designed on, as the host loaded it from the controller's `rig:`.
struct RigView {
  std::filesystem::path path;  ///< the rig file
  std::string yaml_text;       ///< its text, for a plugin that needs more than the fields below
  std::string name;            ///< rig.name: the DDS partition rig/<name>
  std::string model;           ///< rig.model, e.g. "ball", "magnet_plate"
  int channel_count = 0;
  double sample_period_s = 0.0;         ///< Ts of the plant's tick [s]
  std::vector<double> operating_gap_m;  ///< per channel [m]
  core::VoltageLimits voltage_limits;   ///< the rig's own coil voltage range [V]
  /// The rig's linearisation at its operating gaps, with the actuator's command as input.
  core::LinearModel model_linearization;
  /// One SISO design model per channel (the rig's decentralised design models).
  std::vector<core::LinearModel> channel_models;
};

/// Everything the host knows about the controller when it asks for the law.
struct BuildContext {
  std::string controller_id;
  std::filesystem::path config_path;   ///< the controller file (relative paths: its directory)
  double sample_period_s = 0.0;        ///< equals the rig's; checked by the host
  core::VoltageLimits voltage_limits;  ///< the file's limits, within the rig's; checked by the host
  RigView rig;
};

/// One controller type, implemented by a plugin library. parse_design() runs when the file is
/// loaded, build() once the design rig is known; both run off the real-time path and may
/// allocate and throw (a std::exception becomes a configuration error at the `design` key).
/// The law build() returns must report channel_count() equal to the rig's, sample_period_s()
/// equal to the context's, and voltage_limits() within the context's; the host refuses it
/// otherwise.
class ControllerPlugin {
 public:
  virtual ~ControllerPlugin() = default;
  /// The `type:` name it registers (letters, digits and '_'; not a built-in type's name).
  virtual std::string_view type_name() const = 0;
  /// One line for --help, status and recordings.
  virtual std::string_view summary() const = 0;
  virtual std::unique_ptr<Design> parse_design(DesignReader& design) const = 0;
  virtual std::unique_ptr<core::Controller> build(const Design& design,
                                                  const BuildContext& context) const = 0;
  /// What the operator must know before running it, one sentence each (logged at load).
  virtual std::vector<std::string> warnings(const Design&, const BuildContext&) const { return {}; }
};

}  // namespace maglev::plugin

extern "C" {

/// What the entry point returns. `plugin` is owned by the library (a static object, valid
/// until the library is unloaded); the host never deletes it.
struct MaglevControllerPluginEntry {
  std::uint32_t abi_version;  ///< kControllerPluginAbiVersion of the plugin's SDK
  const char* sdk_version;    ///< the SDK's version string (maglev_hil's project version)
  const maglev::plugin::ControllerPlugin* plugin;
};

/// The one symbol the host looks up.
using MaglevControllerPluginFunction = MaglevControllerPluginEntry (*)();
}

/// Name of the exported entry point.
inline constexpr const char* kMaglevControllerPluginSymbol = "maglev_controller_plugin";

/// Defines the entry point for a plugin class with a default constructor, e.g.
/// `MAGLEV_CONTROLLER_PLUGIN(LeadLagPlugin)` at namespace scope in one source file.
#define MAGLEV_CONTROLLER_PLUGIN(PluginClass)                                         \
  extern "C" __attribute__((visibility("default"))) MaglevControllerPluginEntry       \
  maglev_controller_plugin() {                                                        \
    static const PluginClass instance;                                                \
    return MaglevControllerPluginEntry{::maglev::plugin::kControllerPluginAbiVersion, \
                                       MAGLEV_HIL_SDK_VERSION, &instance};            \
  }

#ifndef MAGLEV_HIL_SDK_VERSION
/// Set by the SDK's CMake package (and by this repository's build) to the project version.
#define MAGLEV_HIL_SDK_VERSION "unknown"
#endif
