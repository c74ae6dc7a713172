#include "config/plugin_library.h"

#include <dlfcn.h>
#include <unistd.h>

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <map>
#include <mutex>
#include <stdexcept>

#include "config/controller_registry.h"

#ifndef MAGLEV_PLUGIN_INSTALL_DIR
#define MAGLEV_PLUGIN_INSTALL_DIR "/usr/local/lib/maglev_hil/plugins"
#endif

namespace maglev::config {
namespace {

std::string dl_error() {
  const char* error = ::dlerror();
  return error != nullptr ? error : "unknown dlopen error";
}

void check_type_name(const std::filesystem::path& path, std::string_view name) {
  const std::string where = path.string() + ": ";
  if (name.empty() || name.size() > 31) {
    throw std::runtime_error(where + "the plugin registers the type name '" + std::string(name) +
                             "'; a type name has 1 to 31 characters");
  }
  for (char c : name) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) {
      throw std::runtime_error(where + "the plugin registers the type name '" + std::string(name) +
                               "'; only letters, digits and '_' are allowed");
    }
  }
  if (name == "plugin" || find_controller_type(name) != nullptr) {
    throw std::runtime_error(where + "the plugin registers the type name '" + std::string(name) +
                             "', which is a built-in type of this controller_node");
  }
}

std::shared_ptr<const PluginLibrary> open_uncached(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw std::runtime_error(path.string() + ": no such plugin library");
  }
  ::dlerror();
  // RTLD_NOW: an unresolved symbol is an error here, not a crash at the first step. RTLD_LOCAL:
  // two plugins may define the same internal names.
  void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    throw std::runtime_error(path.string() + ": not a loadable shared library: " + dl_error());
  }
  ::dlerror();
  void* symbol = ::dlsym(handle, kMaglevControllerPluginSymbol);
  if (symbol == nullptr) {
    ::dlclose(handle);
    throw std::runtime_error(
        path.string() + ": not a maglev controller plugin: it does not export " +
        kMaglevControllerPluginSymbol +
        " (define it with MAGLEV_CONTROLLER_PLUGIN in config/controller_plugin.h)");
  }
  auto entry_point = reinterpret_cast<MaglevControllerPluginFunction>(symbol);
  MaglevControllerPluginEntry entry{};
  try {
    entry = entry_point();
  } catch (const std::exception& e) {
    throw std::runtime_error(path.string() + ": the plugin's factory threw: " + e.what());
  } catch (...) {
    throw std::runtime_error(path.string() +
                             ": the plugin's factory threw a non-standard exception");
  }
  auto library = std::make_shared<PluginLibrary>();
  library->path = path;
  library->sdk_version = entry.sdk_version != nullptr ? entry.sdk_version : "unknown";
  // The version is checked before anything of the object is touched: its layout is only known
  // for this host's version.
  if (entry.abi_version != plugin::kControllerPluginAbiVersion) {
    throw std::runtime_error(path.string() + ": built for controller plugin ABI version " +
                             std::to_string(entry.abi_version) + " (SDK " + library->sdk_version +
                             "), this controller_node speaks version " +
                             std::to_string(plugin::kControllerPluginAbiVersion) + " (SDK " +
                             MAGLEV_HIL_SDK_VERSION + "): rebuild the plugin against this SDK");
  }
  if (entry.plugin == nullptr) {
    throw std::runtime_error(path.string() + ": the plugin's factory returned no plugin object");
  }
  library->plugin = entry.plugin;
  check_type_name(path, library->plugin->type_name());
  return library;
}

}  // namespace

std::shared_ptr<const PluginLibrary> open_plugin_library(const std::filesystem::path& path) {
  static std::mutex mutex;
  static std::map<std::filesystem::path, std::shared_ptr<const PluginLibrary>> opened;
  std::error_code ec;
  std::filesystem::path canonical = std::filesystem::weakly_canonical(path, ec);
  if (ec) canonical = path;
  std::lock_guard lock(mutex);
  if (auto it = opened.find(canonical); it != opened.end()) return it->second;
  auto library = open_uncached(canonical);
  opened.emplace(canonical, library);
  return library;
}

std::string plugin_file_name(std::string_view type) {
  return "maglev_controller_" + std::string(type) + ".so";
}

std::vector<std::filesystem::path> plugin_search_path() {
  std::vector<std::filesystem::path> dirs;
  if (const char* env = std::getenv("MAGLEV_PLUGIN_PATH"); env != nullptr) {
    std::string_view rest(env);
    while (!rest.empty()) {
      const std::size_t colon = rest.find(':');
      const std::string_view dir = rest.substr(0, colon);
      if (!dir.empty()) dirs.emplace_back(dir);
      if (colon == std::string_view::npos) break;
      rest.remove_prefix(colon + 1);
    }
  }
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) dirs.push_back(exe.parent_path().parent_path() / "lib" / "maglev_hil" / "plugins");
  dirs.emplace_back(MAGLEV_PLUGIN_INSTALL_DIR);
  return dirs;
}

bool controller_file_uses_plugin(const std::filesystem::path& path) {
  try {
    const YAML::Node root = YAML::LoadFile(path.string());
    if (!root.IsMap()) return false;
    if (root["library"]) return true;
    const YAML::Node type = root["type"];
    return type && type.IsScalar() && find_controller_type(type.Scalar()) == nullptr;
  } catch (...) {
    return false;
  }
}

std::vector<double> YamlDesignReader::numbers(std::string_view key) {
  const YAML::Node node = map_.node(key);
  if (!node.IsSequence() || node.size() == 0) {
    map_.fail(key, "expected a non-empty list of numbers, e.g. [1.0, 2.0]");
  }
  std::vector<double> values;
  for (std::size_t i = 0; i < node.size(); ++i) {
    const std::string where = map_.key_path(key) + "[" + std::to_string(i) + "]";
    double value = 0.0;
    if (!node[i].IsScalar() || !YAML::convert<double>::decode(node[i], value)) {
      map_.fail_at(node[i], where, "expected a number");
    }
    if (!std::isfinite(value)) map_.fail_at(node[i], where, "must be finite");
    values.push_back(value);
  }
  return values;
}

plugin::DesignReader& YamlDesignReader::map(std::string_view key) {
  children_.push_back(std::make_unique<YamlDesignReader>(map_.map(key)));
  return *children_.back();
}

void YamlDesignReader::finish() const {
  for (const auto& child : children_) child->finish();
  map_.finish();
}

void YamlDesignReader::export_lines(std::map<std::string, int, std::less<>>& lines) const {
  map_.export_lines(lines);
  for (const auto& child : children_) child->export_lines(lines);
}

plugin::BuildContext plugin_build_context(const ControllerConfig& config, const RigConfig& rig) {
  plugin::BuildContext context;
  context.controller_id = config.id;
  context.config_path = config.path;
  context.sample_period_s = config.sample_period_s;
  context.voltage_limits = config.voltage_limits;
  plugin::RigView& view = context.rig;
  view.path = rig.path;
  view.yaml_text = rig.yaml_text;
  view.name = rig.name;
  view.model = rig.model;
  view.channel_count = rig.channel_count();
  view.sample_period_s = rig.sample_period_s;
  for (const ChannelTravel& travel : rig.travel)
    view.operating_gap_m.push_back(travel.operating_gap_m);
  view.voltage_limits = core::VoltageLimits{rig.limits.voltage_min_v, rig.limits.voltage_max_v};
  view.model_linearization = linearize_rig(rig);
  view.channel_models = channel_models_of_rig(rig);
  return context;
}

}  // namespace maglev::config
