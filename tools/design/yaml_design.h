#pragma once

#include <filesystem>
#include <string>

#include "config/rig_config.h"
#include "tools/design/design_header.h"

namespace maglev::design_tool {

/// Designs a controller for the rig from a design file (see tools/design/README.md for the keys):
/// `method: place | lqr`, a decentralised observer servo written as a `state_space` file
/// (servo_design.h), or `method: hinf_dia`, paper 001's H∞ DIA written as a `hinf_dia` file
/// (hinf_design.h). The file's `rig:` is `rig.path` relative to `out_file`'s directory. Before
/// it is returned the controller text is loaded back through the controller registry for this
/// rig, so a file the tool hands out always loads. Throws config::ConfigError for bad design
/// files and failed conditions (file:line: key), std::invalid_argument or std::domain_error from
/// the solvers and for unstable loops; nothing is returned, so nothing is written.
YamlDesignResult design_from_yaml(const config::RigConfig& rig,
                                  const std::filesystem::path& design_file,
                                  const std::filesystem::path& out_file);

}  // namespace maglev::design_tool
