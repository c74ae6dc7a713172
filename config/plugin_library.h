#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "config/controller_config.h"
#include "config/controller_plugin.h"
#include "config/rig_config.h"
#include "config/yaml_map.h"

namespace maglev::config {

/// One controller plugin library, opened and checked: its file, the ABI and SDK versions it was
/// built with, and the ControllerPlugin it exports. Libraries are opened once per process (the
/// same file twice gives the same object) and never closed, because every law a plugin builds
/// runs the library's code until the process ends and unloading would buy nothing.
struct PluginLibrary {
  std::filesystem::path path;
  std::string sdk_version;
  const plugin::ControllerPlugin* plugin = nullptr;
};

/// Opens the plugin library at `path` and checks it is one: it exists, loads, exports
/// maglev_controller_plugin, was built for this host's ABI version, its factory returns a plugin
/// without throwing, and the type name it registers is usable. Every failure is a
/// std::runtime_error saying which of these it was (and, for a version mismatch, both versions).
/// A factory that crashes the process is not caught here: controller_node runs the whole load in
/// a child process first (probe_in_child) so the crash is reported before the node announces
/// itself.
std::shared_ptr<const PluginLibrary> open_plugin_library(const std::filesystem::path& path);

/// The file name a plugin registering `type` is looked up by: maglev_controller_<type>.so.
std::string plugin_file_name(std::string_view type);

/// Where `type: NAME` looks for maglev_controller_NAME.so, in order: each directory of
/// $MAGLEV_PLUGIN_PATH (':'-separated), <directory of this executable>/../lib/maglev_hil/plugins
/// (an installed or unpacked tree, wherever it lies), and the install directory this build was
/// configured for.
std::vector<std::filesystem::path> plugin_search_path();

/// True when the controller file at `path` names a plugin (a `library:` key, or a `type:` that is
/// not built in), so loading it runs code from outside this build. Never throws: a file that
/// cannot be read says false here and reports its error when it is loaded.
bool controller_file_uses_plugin(const std::filesystem::path& path);

/// The `design:` block behind plugin::DesignReader: the project's strict YamlMap. finish()
/// rejects every key the plugin did not ask for, in this map and in every nested one it opened.
class YamlDesignReader final : public plugin::DesignReader {
 public:
  explicit YamlDesignReader(YamlMap map) : map_(std::move(map)) {}

  bool has(std::string_view key) const override { return map_.has(key); }
  double number(std::string_view key) override { return map_.number(key); }
  std::optional<double> optional_number(std::string_view key) override {
    return map_.optional_number(key);
  }
  double positive_number(std::string_view key, bool zero_allowed) override {
    return map_.positive_number(key, zero_allowed);
  }
  std::int64_t integer(std::string_view key, std::int64_t min, std::int64_t max) override {
    return map_.integer(key, min, max);
  }
  std::string text(std::string_view key) override { return map_.text(key); }
  std::optional<std::string> optional_text(std::string_view key) override {
    return map_.optional_text(key);
  }
  bool boolean(std::string_view key) override { return map_.boolean(key); }
  std::vector<double> numbers(std::string_view key) override;
  plugin::DesignReader& map(std::string_view key) override;
  [[noreturn]] void fail(std::string_view key, const std::string& what) const override {
    map_.fail(key, what);
  }

  void finish() const;
  void export_lines(std::map<std::string, int, std::less<>>& lines) const;

 private:
  YamlMap map_;
  std::vector<std::unique_ptr<YamlDesignReader>> children_;
};

/// A plugin type's parsed design block, as ControllerConfig::design holds it.
struct PluginDesign final : ControllerDesign {
  std::shared_ptr<const PluginLibrary> library;
  std::unique_ptr<YamlDesignReader> reader;  ///< the block as read, for its lines
  std::unique_ptr<plugin::Design> design;
};

/// What the host hands a plugin's build(): the controller file's settings and the design rig.
plugin::BuildContext plugin_build_context(const ControllerConfig& config, const RigConfig& rig);

}  // namespace maglev::config
