#include "tools/design/yaml_design.h"

#include <stdexcept>

#include "config/controller_config.h"
#include "config/controller_registry.h"
#include "config/yaml_map.h"
#include "tools/design/hinf_design.h"
#include "tools/design/servo_design.h"

namespace maglev::design_tool {

YamlDesignResult design_from_yaml(const config::RigConfig& rig,
                                  const std::filesystem::path& design_file,
                                  const std::filesystem::path& out_file) {
  const std::string file = design_file.string();
  config::YamlMap root(config::parse_yaml_text(config::read_text_file(design_file), file), file, "",
                       1);
  DesignHeader header;
  header.id = root.text("id");
  header.method = root.text("method");
  header.description = root.optional_text("description");
  YamlDesignResult result;
  if (header.method == "place" || header.method == "lqr") {
    result = design_servo(rig, root, header, design_file, out_file);
  } else if (header.method == "hinf_dia") {
    result = design_hinf(rig, root, header, design_file, out_file);
  } else {
    root.fail("method", "expected place, lqr or hinf_dia, got '" + header.method + "'");
  }
  // The file as controller_node will read it, named as the file to be written so that its
  // relative `rig:` resolves: a text that does not load is a bug here, not the operator's.
  try {
    const config::ControllerConfig written =
        config::parse_controller(result.controller_yaml, out_file);
    config::make_controller(written, rig);
  } catch (const std::exception& e) {
    throw std::logic_error(result.report +
                           "internal error: the controller file does not load: " + e.what());
  }
  return result;
}

}  // namespace maglev::design_tool
