#pragma once

#include <filesystem>
#include <string>

#include "config/rig_config.h"

namespace maglev::design_tool {

/// What a YAML-mode design produced: a human-readable report (gains, matrices, poles, margins)
/// and the controller file to write.
struct YamlDesignResult {
  std::string report;
  std::string controller_yaml;
};

/// Designs an observer-based servo controller on the rig's linearisation from a design file
/// (method place or lqr; see tools/design/README.md for the keys) and renders it as a
/// `state_space` controller file whose `rig:` is `rig.path` relative to `out_file`'s directory.
/// Throws config::ConfigError for bad design files (file:line: key), std::invalid_argument or
/// std::domain_error from the solvers.
YamlDesignResult design_from_yaml(const config::RigConfig& rig,
                                  const std::filesystem::path& design_file,
                                  const std::filesystem::path& out_file);

}  // namespace maglev::design_tool
