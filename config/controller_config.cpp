#include "config/controller_config.h"

#include <cctype>

#include "config/controller_registry.h"
#include "config/plugin_library.h"
#include "config/yaml_map.h"

namespace maglev::config {
namespace {

std::string known_types() {
  std::string known;
  for (const ControllerType& t : controller_types()) {
    known += (known.empty() ? "" : ", ") + std::string(t.name);
  }
  return known + ", plugin";
}

std::shared_ptr<const PluginLibrary> open_or_fail(const YamlMap& root, std::string_view key,
                                                  const std::filesystem::path& path) {
  try {
    return open_plugin_library(path);
  } catch (const std::runtime_error& e) {
    root.fail(key, e.what());
  }
}

/// The plugin library of a file whose type is not built in: `library:` when given (with
/// `type: plugin`, or with the name the library registers), else maglev_controller_<type>.so on
/// the plugin search path. nullptr for a built-in type.
std::shared_ptr<const PluginLibrary> find_plugin(YamlMap& root, ControllerConfig& config,
                                                 const ControllerType* builtin) {
  if (builtin != nullptr) {
    if (root.has("library")) {
      root.fail("library", "only a plugin type has a library; '" + config.type + "' is built in");
    }
    return nullptr;
  }
  std::shared_ptr<const PluginLibrary> library;
  if (root.has("library")) {
    const std::filesystem::path given(root.text("library"));
    config.plugin_library = given.is_absolute() ? given : config.path.parent_path() / given;
    library = open_or_fail(root, "library", config.plugin_library);
  } else if (config.type == "plugin") {
    root.fail("library",
              "type 'plugin' needs `library: PATH` (relative to this file), the "
              "shared library built with maglev_add_controller_plugin");
  } else {
    std::string searched;
    for (const std::filesystem::path& dir : plugin_search_path()) {
      const std::filesystem::path candidate = dir / plugin_file_name(config.type);
      std::error_code ec;
      if (std::filesystem::exists(candidate, ec)) {
        config.plugin_library = candidate;
        break;
      }
      searched += (searched.empty() ? "" : ", ") + dir.string();
    }
    if (config.plugin_library.empty()) {
      root.fail("type", "unknown controller type '" + config.type + "' (known: " + known_types() +
                            "), and no plugin " + plugin_file_name(config.type) + " in " +
                            searched +
                            " (set MAGLEV_PLUGIN_PATH, or give `type: plugin` and "
                            "`library:`)");
    }
    library = open_or_fail(root, "type", config.plugin_library);
  }
  if (config.type != "plugin" && library->plugin->type_name() != config.type) {
    root.fail("type", "the plugin " + config.plugin_library.string() + " registers type '" +
                          std::string(library->plugin->type_name()) + "', not '" + config.type +
                          "'");
  }
  return library;
}

std::shared_ptr<const ControllerDesign> parse_plugin_design(
    YamlMap& root, const std::shared_ptr<const PluginLibrary>& library) {
  auto design = std::make_shared<PluginDesign>();
  design->library = library;
  design->reader = std::make_unique<YamlDesignReader>(root.map("design"));
  const std::string name(library->plugin->type_name());
  try {
    design->design = library->plugin->parse_design(*design->reader);
  } catch (const ConfigError&) {
    throw;
  } catch (const std::exception& e) {
    root.fail("design", "plugin '" + name + "' could not read its design: " + e.what());
  } catch (...) {
    root.fail("design", "plugin '" + name + "' threw a non-standard exception reading its design");
  }
  if (design->design == nullptr) root.fail("design", "plugin '" + name + "' returned no design");
  return design;
}

}  // namespace

ConfigError ControllerConfig::error(std::string_view key, const std::string& what) const {
  const auto it = key_lines.find(key);
  return ConfigError(path.string(), it != key_lines.end() ? it->second : 0, std::string(key), what);
}

ControllerConfig parse_controller(const std::string& yaml_text, const std::filesystem::path& file) {
  const std::string file_name = file.string();
  YamlMap root(parse_yaml_text(yaml_text, file_name), file_name, "", 1);
  ControllerConfig config;
  config.path = file;
  config.yaml_text = yaml_text;

  config.id = root.text("id");
  if (config.id.size() > kMaxControllerIdLength) {
    root.fail("id", "longer than " + std::to_string(kMaxControllerIdLength) + " characters");
  }
  for (char c : config.id) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) {
      root.fail("id",
                "may contain only letters, digits, '_', '-' and '.', got '" + config.id + "'");
    }
  }
  config.type = root.text("type");
  const ControllerType* type = find_controller_type(config.type);
  std::shared_ptr<const PluginLibrary> library = find_plugin(root, config, type);
  if (library != nullptr) {
    config.type = std::string(library->plugin->type_name());
    config.description =
        root.optional_text("description").value_or(std::string(library->plugin->summary()));
  } else {
    config.description = root.optional_text("description").value_or(std::string(type->summary));
  }
  if (config.description.size() > kMaxDescriptionLength) {
    root.fail("description",
              "longer than " + std::to_string(kMaxDescriptionLength) + " characters");
  }

  const std::filesystem::path rig(root.text("rig"));
  config.rig_path = rig.is_absolute() ? rig : file.parent_path() / rig;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(config.rig_path, ec)) {
    root.fail("rig", "no such file: " + config.rig_path.string() +
                         " (paths are relative to the controller file)");
  }

  config.sample_period_s = root.positive_number("sample_period_s");
  config.compute_budget_s =
      root.optional_number("compute_budget_s").value_or(config.sample_period_s);
  if (!(config.compute_budget_s > 0.0)) {
    root.fail("compute_budget_s", "must be > 0, got " + format_number(config.compute_budget_s));
  }

  YamlMap limits = root.map("limits");
  config.voltage_limits.min_v = limits.number("voltage_min_v");
  config.voltage_limits.max_v = limits.number("voltage_max_v");
  if (config.voltage_limits.max_v <= config.voltage_limits.min_v) {
    limits.fail("voltage_max_v", "must be > voltage_min_v (" +
                                     format_number(config.voltage_limits.min_v) + "), got " +
                                     format_number(config.voltage_limits.max_v));
  }
  limits.finish();
  limits.export_lines(config.key_lines);

  if (library != nullptr) {
    config.design = parse_plugin_design(root, library);
    YamlDesignReader& reader = *static_cast<const PluginDesign&>(*config.design).reader;
    reader.finish();
    reader.export_lines(config.key_lines);
  } else {
    YamlMap design = root.map("design");
    config.design = type->parse_design(design);
    design.finish();
    design.export_lines(config.key_lines);
  }

  root.finish();
  root.export_lines(config.key_lines);
  return config;
}

ControllerConfig load_controller(const std::filesystem::path& path) {
  return parse_controller(read_text_file(path), path);
}

}  // namespace maglev::config
