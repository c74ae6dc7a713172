#include "config/magnet_plate_type.h"

#include <array>
#include <optional>
#include <stdexcept>
#include <string>

namespace maglev::config {
namespace {

/// Reads one key: required without a preset; with one, optional and overriding the preset value.
class PresetReader {
 public:
  PresetReader(YamlMap& block, bool preset) : block_(block), preset_(preset) {}

  void positive(std::string_view key, double& value, bool zero_allowed = false) {
    if (!preset_ || block_.has(key)) value = block_.positive_number(key, zero_allowed);
  }
  void integer(std::string_view key, int& value, int min, int max) {
    if (!preset_ || block_.has(key)) value = static_cast<int>(block_.integer(key, min, max));
  }
  /// `magnet_positions_m: [[x, y], ...]`, four points relative to the plate centre [m].
  void positions(std::string_view key, std::array<std::array<double, 2>, 4>& value) {
    if (preset_ && !block_.has(key)) return;
    const YAML::Node list = block_.node(key);
    const std::string path = block_.key_path(key);
    if (!list.IsSequence() || list.size() != 4) {
      block_.fail(key, "expected four [x_m, y_m] points (one per magnet, channel order)");
    }
    for (std::size_t c = 0; c < 4; ++c) {
      const YAML::Node p = list[c];
      const std::string at = path + "[" + std::to_string(c) + "]";
      if (!p.IsSequence() || p.size() != 2) block_.fail_at(p, at, "expected [x_m, y_m]");
      try {
        value[c] = {p[0].as<double>(), p[1].as<double>()};
      } catch (const YAML::Exception&) {
        block_.fail_at(p, at, "expected two numbers [x_m, y_m]");
      }
    }
  }

 private:
  YamlMap& block_;
  bool preset_;
};

std::shared_ptr<const PlantParameters> parse(YamlMap& block) {
  auto parsed = std::make_shared<MagnetPlatePlantParameters>();
  core::MagnetPlateParameters& p = parsed->plate;
  const std::optional<std::string> preset = block.optional_text("preset");
  if (preset) {
    if (*preset == "plate1") {
      p = core::MagnetPlateParameters::plate1();
    } else if (*preset == "plate2") {
      p = core::MagnetPlateParameters::plate2();
    } else {
      block.fail("preset", "unknown preset '" + *preset + "' (known: plate1, plate2)");
    }
  }
  PresetReader read(block, preset.has_value());
  read.positive("mass_kg", p.mass_kg);
  read.positive("side_m", p.side_m);
  read.positive("thickness_m", p.thickness_m);
  read.positions("magnet_positions_m", p.magnet_positions_m);
  read.positive("force_constant_n_m2_per_a2", p.force_constant_n_m2_per_a2);
  read.positive("gap_offset_m", p.gap_offset_m);
  read.positive("coil_resistance_ohm", p.coil_resistance_ohm);
  read.positive("inductance_h", p.inductance_h);
  read.positive("gravity_m_s2", p.gravity_m_s2);
  read.positive("operating_gap_m", p.operating_gap_m);
  read.positive("support_gap_m", p.support_gap_m);
  read.positive("magnet_face_gap_m", p.magnet_face_gap_m, true);
  read.integer("rk4_substeps", p.rk4_substeps, 1, 1000);
  if (p.support_gap_m <= p.operating_gap_m) {
    block.fail(block.has("support_gap_m") ? "support_gap_m" : "operating_gap_m",
               "need support_gap_m (" + format_number(p.support_gap_m) + ") > operating_gap_m (" +
                   format_number(p.operating_gap_m) + ")");
  }
  if (p.magnet_face_gap_m >= p.operating_gap_m) {
    block.fail(block.has("magnet_face_gap_m") ? "magnet_face_gap_m" : "operating_gap_m",
               "need magnet_face_gap_m (" + format_number(p.magnet_face_gap_m) +
                   ") < operating_gap_m (" + format_number(p.operating_gap_m) + ")");
  }
  try {
    p.validate();  // core's own checks: magnets on the plate, not collinear, all pulling
  } catch (const std::invalid_argument& e) {
    block.fail("", e.what());
  }
  return parsed;
}

const core::MagnetPlateParameters& plate_of(const PlantParameters& parameters) {
  return dynamic_cast<const MagnetPlatePlantParameters&>(parameters).plate;
}

std::vector<ChannelTravel> travel(const PlantParameters& parameters) {
  const core::MagnetPlateParameters& p = plate_of(parameters);
  return std::vector<ChannelTravel>(
      core::MagnetPlatePlant::kMagnets,
      ChannelTravel{p.operating_gap_m, p.support_gap_m, p.magnet_face_gap_m});
}

core::LinearModel linearize(const PlantParameters& parameters,
                            const core::CoilDriveParameters& drive) {
  const core::MagnetPlateParameters& p = plate_of(parameters);
  return core::MagnetPlatePlant(p, drive).linearize_command(p.operating_gap_m);
}

/// Paper 001's decentralisation: each magnet carries a quarter of the plate (eqs. 10–14,
/// MagnetPlatePlant::per_magnet_linearization), with its coil and the rig's power stage. Heave,
/// pitch and roll of the real plate couple the corners; the quarter mass is exact for heave.
std::vector<core::LinearModel> channel_models(const PlantParameters& parameters,
                                              const core::CoilDriveParameters& drive) {
  const core::MagnetPlateParameters& p = plate_of(parameters);
  const core::MagnetPlatePlant plant(p, drive);
  core::LinearModel magnet = plant.per_magnet_linearization(p.operating_gap_m);
  const core::MagnetPlatePlant::MagnetVector current_a =
      plant.equilibrium_currents_a(p.operating_gap_m);
  std::vector<core::LinearModel> out;
  for (int c = 0; c < core::MagnetPlatePlant::kMagnets; ++c) {
    magnet.u_op[0] = current_a[c];  // the least-squares share: equal for a symmetric layout
    out.push_back(core::coil_channel_model(magnet, p.coil_resistance_ohm, p.inductance_h, drive));
  }
  return out;
}

std::unique_ptr<core::PlantModel> build(const PlantParameters& parameters,
                                        const core::CoilDriveParameters& drive) {
  return std::make_unique<core::MagnetPlatePlant>(plate_of(parameters), drive);
}

}  // namespace

const PlantType& magnet_plate_plant_type() {
  static const PlantType type{
      "magnet_plate", "rigid 500x500 mm steel plate on four electromagnets (paper 001, Tables 2-3)",
      parse,          travel,
      linearize,      build,
      channel_models};
  return type;
}

}  // namespace maglev::config
