#pragma once

#include <filesystem>

#include "config/rig_config.h"
#include "config/yaml_map.h"
#include "tools/design/design_header.h"

namespace maglev::design_tool {

/// `method: place | lqr`: a decentralised observer-based servo, one SISO design per channel on
/// that channel's model (config::channel_models_of_rig), the laws put side by side into one
/// block-diagonal `state_space` controller, which is then judged on the rig's coupled
/// linearisation. The design keys (poles or Q and R, observer_poles) are given once at the top
/// of the file for every channel, or per group of channels under `channels:` (see README.md).
/// Throws config::ConfigError (file:line: key), std::invalid_argument or std::domain_error (with
/// the report so far) for an unstable sampled loop, per channel or coupled.
YamlDesignResult design_servo(const config::RigConfig& rig, config::YamlMap& root,
                              const DesignHeader& header, const std::filesystem::path& design_file,
                              const std::filesystem::path& out_file);

}  // namespace maglev::design_tool
