// A flexible_plate rig file with a layout's units, magnets and magnet gap.
#pragma once

#include <filesystem>
#include <string>

#include "core/layout/layout_objective.h"

namespace maglev::layout_tool {

/// Writes `base_rig` (a flexible_plate rig) to `out` with the layout's unit positions, permanent
/// magnets and magnet gap in place of its own, everything else kept (comments are not: the file
/// is regenerated, and says so in `header` lines at its top). The guard's fallback controller
/// path is made absolute, so the file works from any directory; `rig_name` (if not empty)
/// renames the rig (its DDS partition). The written file is loaded back through the rig loader
/// before this returns, and must fit PlantInfo.rig_yaml (8191 characters); otherwise the file is
/// removed and a config::ConfigError or std::runtime_error says why.
void write_layout_rig(const std::filesystem::path& base_rig, const core::layout::Layout& layout,
                      const std::string& header, const std::filesystem::path& out,
                      const std::string& rig_name = "");

}  // namespace maglev::layout_tool
