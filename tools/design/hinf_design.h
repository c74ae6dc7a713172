#pragma once

#include <filesystem>

#include "config/rig_config.h"
#include "config/yaml_map.h"
#include "tools/design/design_header.h"

namespace maglev::design_tool {

/// `method: hinf_dia`: paper 001's H∞ DIA controller through the controller registry's own
/// `hinf_dia` type (config/hinf_dia_controller.h: the same parser for the `design:` block, the same
/// synthesis, the same (A1)–(A4) errors, here naming the design file's lines). `gamma: bisection`
/// is shorthand for the search {low: 1e-3, high: 1e3, rel_tol: 1e-3, factor: 1.1}. The written
/// file is `type: hinf_dia` with the design inputs and the γ used as a number (a bisection is not
/// repeated at load): the law commands coil currents and needs CurrentCommandController's current
/// loop on the measured coil current, which a `state_space` file (gap errors in, volts out)
/// cannot express. Reports γ, every condition with its number, K(s), and the coupled sampled loop
/// of the law with that current loop on the rig's full linearisation. Throws config::ConfigError
/// for a failed condition or a bad file, std::domain_error for an unstable coupled loop.
YamlDesignResult design_hinf(const config::RigConfig& rig, config::YamlMap& root,
                             const DesignHeader& header, const std::filesystem::path& design_file,
                             const std::filesystem::path& out_file);

}  // namespace maglev::design_tool
