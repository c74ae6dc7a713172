// Libraries that are not good plugins, one per way of being bad; BAD_PLUGIN_KIND selects it.
// Each is what a user could really build by mistake: a plugin of another ABI version, a factory
// that throws, a factory that crashes, a library without the entry point, a type name that is
// a built-in's.
#include <stdexcept>

#include "config/controller_plugin.h"

namespace {

class NamedPlugin final : public maglev::plugin::ControllerPlugin {
 public:
  explicit NamedPlugin(std::string_view name) : name_(name) {}
  std::string_view type_name() const override { return name_; }
  std::string_view summary() const override { return "a bad plugin"; }
  std::unique_ptr<maglev::plugin::Design> parse_design(
      maglev::plugin::DesignReader&) const override {
    return std::make_unique<maglev::plugin::Design>();
  }
  std::unique_ptr<maglev::core::Controller> build(
      const maglev::plugin::Design&, const maglev::plugin::BuildContext&) const override {
    throw std::runtime_error("a bad plugin builds nothing");
  }

 private:
  std::string_view name_;
};

}  // namespace

#if BAD_PLUGIN_KIND == 1  // built for another ABI version
extern "C" __attribute__((visibility("default"))) MaglevControllerPluginEntry
maglev_controller_plugin() {
  static const NamedPlugin plugin("future");
  return {maglev::plugin::kControllerPluginAbiVersion + 1, "9.9.9", &plugin};
}
#elif BAD_PLUGIN_KIND == 2  // the factory throws
extern "C" __attribute__((visibility("default"))) MaglevControllerPluginEntry
maglev_controller_plugin() {
  throw std::runtime_error("cannot find my calibration table");
}
#elif BAD_PLUGIN_KIND == 3  // the factory crashes
extern "C" __attribute__((visibility("default"))) MaglevControllerPluginEntry
maglev_controller_plugin() {
  volatile int* nowhere = nullptr;
  *nowhere = 1;  // a null write, as an uninitialised pointer in a real factory would do
  return {maglev::plugin::kControllerPluginAbiVersion, MAGLEV_HIL_SDK_VERSION, nullptr};
}
#elif BAD_PLUGIN_KIND == 4  // a shared library, but not a plugin
extern "C" __attribute__((visibility("default"))) int maglev_something_else() { return 42; }
#elif BAD_PLUGIN_KIND == 5  // claims a built-in type's name
extern "C" __attribute__((visibility("default"))) MaglevControllerPluginEntry
maglev_controller_plugin() {
  static const NamedPlugin plugin("pd");
  return {maglev::plugin::kControllerPluginAbiVersion, MAGLEV_HIL_SDK_VERSION, &plugin};
}
#else
#error "BAD_PLUGIN_KIND must be 1..5"
#endif
