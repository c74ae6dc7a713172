#include "tools/layout/rig_writer.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "config/config_error.h"
#include "config/rig_config.h"

namespace maglev::layout_tool {

namespace fp = core::flexible_plate;

namespace {

// Positions come from the 10 mm grid and the 40 mm lattice: 0.1 µm keeps them exact and short.
YAML::Node metres(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.7g", std::round(v * 1e7) / 1e7);
  return YAML::Node(std::string(text));
}

YAML::Node point_list(const std::vector<fp::PlanePoint>& points) {
  YAML::Node list(YAML::NodeType::Sequence);
  for (const fp::PlanePoint& p : points) {
    YAML::Node pair(YAML::NodeType::Sequence);
    pair.push_back(metres(p.x_m));
    pair.push_back(metres(p.y_m));
    pair.SetStyle(YAML::EmitterStyle::Flow);
    list.push_back(pair);
  }
  list.SetStyle(YAML::EmitterStyle::Flow);
  return list;
}

}  // namespace

void write_layout_rig(const std::filesystem::path& base_rig, const core::layout::Layout& layout,
                      const std::string& header, const std::filesystem::path& out,
                      const std::string& rig_name) {
  const config::RigConfig base = config::load_rig(base_rig);  // validated, and a plate rig
  if (base.model != "flexible_plate") {
    throw config::ConfigError(base_rig.string(), 0, "rig.model",
                              "is '" + base.model + "', maglev-layout writes flexible_plate rigs");
  }
  YAML::Node root = YAML::Load(base.yaml_text);
  YAML::Node plate = root["flexible_plate"];
  plate["unit_positions_m"] = point_list(layout.units_m);
  plate["permanent_magnets_m"] = point_list(layout.magnets_m);
  plate["permanent_magnet_gap_m"] = metres(layout.magnet_gap_m);
  root["guard"]["fallback_controller"] =
      std::filesystem::absolute(base.guard.fallback_controller).lexically_normal().string();
  if (!rig_name.empty()) root["rig"]["name"] = rig_name;
  YAML::Emitter emitter;
  emitter << root;
  std::ostringstream text;
  std::istringstream lines(header);
  for (std::string line; std::getline(lines, line);) text << "# " << line << '\n';
  text << emitter.c_str() << '\n';
  const std::string yaml = text.str();
  if (yaml.size() > config::kMaxRigYamlLength) {
    throw std::runtime_error("the rig for this layout is " + std::to_string(yaml.size()) +
                             " characters, more than PlantInfo.rig_yaml carries (" +
                             std::to_string(config::kMaxRigYamlLength) + ")");
  }
  {
    std::ofstream file(out);
    file << yaml;
    if (!file) throw std::runtime_error("cannot write " + out.string());
  }
  try {
    config::load_rig(out);
  } catch (...) {
    std::filesystem::remove(out);
    throw;
  }
}

}  // namespace maglev::layout_tool
