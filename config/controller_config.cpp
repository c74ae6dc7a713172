#include "config/controller_config.h"

#include <cctype>

#include "config/controller_registry.h"
#include "config/yaml_map.h"

namespace maglev::config {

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
  if (type == nullptr) {
    std::string known;
    for (const ControllerType& t : controller_types()) {
      known += (known.empty() ? "" : ", ") + std::string(t.name);
    }
    root.fail("type", "unknown controller type '" + config.type + "' (known: " + known + ")");
  }
  config.description = root.optional_text("description").value_or(std::string(type->summary));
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

  YamlMap design = root.map("design");
  config.design = type->parse_design(design);
  design.finish();
  design.export_lines(config.key_lines);

  root.finish();
  root.export_lines(config.key_lines);
  return config;
}

ControllerConfig load_controller(const std::filesystem::path& path) {
  return parse_controller(read_text_file(path), path);
}

}  // namespace maglev::config
