#pragma once

#include <optional>
#include <string>

namespace maglev::design_tool {

/// The keys every design file starts with, whatever its method.
struct DesignHeader {
  std::string id;                          ///< controller id of the written file
  std::optional<std::string> description;  ///< free text for the written file
  std::string method;                      ///< place | lqr | hinf_dia
};

/// What a YAML-mode design produced: a human-readable report (gains, matrices, poles, margins)
/// and the controller file to write.
struct YamlDesignResult {
  std::string report;
  std::string controller_yaml;
};

}  // namespace maglev::design_tool
