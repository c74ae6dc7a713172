#include "config/ball_plant_type.h"

#include <stdexcept>

namespace maglev::config {
namespace {

std::shared_ptr<const PlantParameters> parse(YamlMap& ball) {
  auto parsed = std::make_shared<BallPlantParameters>();
  core::BallParameters& p = parsed->ball;
  p.mass_kg = ball.positive_number("mass_kg");
  p.coil_turns = ball.positive_number("coil_turns");
  p.core_area_m2 = ball.positive_number("core_area_m2");
  p.magnetic_path_m = ball.positive_number("magnetic_path_m");
  p.relative_permeability = ball.positive_number("relative_permeability");
  if (p.relative_permeability < 1.0) {
    ball.fail("relative_permeability",
              "must be >= 1 (iron core), got " + format_number(p.relative_permeability));
  }
  p.coil_resistance_ohm = ball.positive_number("coil_resistance_ohm");
  if (auto inductance = ball.optional_number("inductance_h")) {
    if (*inductance <= 0.0) {
      ball.fail("inductance_h", "must be > 0 when given, got " + format_number(*inductance));
    }
    p.inductance_override_h = *inductance;
  }
  p.gravity_m_s2 = ball.positive_number("gravity_m_s2");
  p.operating_gap_m = ball.positive_number("operating_gap_m");
  p.support_gap_m = ball.positive_number("support_gap_m");
  p.magnet_face_gap_m = ball.positive_number("magnet_face_gap_m", true);
  if (p.support_gap_m <= p.operating_gap_m) {
    ball.fail("support_gap_m", "must be > operating_gap_m (" + format_number(p.operating_gap_m) +
                                   "), got " + format_number(p.support_gap_m));
  }
  if (p.magnet_face_gap_m >= p.operating_gap_m) {
    ball.fail("magnet_face_gap_m", "must be < operating_gap_m (" +
                                       format_number(p.operating_gap_m) + "), got " +
                                       format_number(p.magnet_face_gap_m));
  }
  p.rk4_substeps = static_cast<int>(ball.integer("rk4_substeps", 1, 1000));
  try {
    p.validate();  // core's own checks, in case they are stricter than the ones above
  } catch (const std::invalid_argument& e) {
    ball.fail("", e.what());
  }
  return parsed;
}

const core::BallParameters& ball_of(const PlantParameters& parameters) {
  return dynamic_cast<const BallPlantParameters&>(parameters).ball;
}

std::vector<ChannelTravel> travel(const PlantParameters& parameters) {
  const core::BallParameters& p = ball_of(parameters);
  return {ChannelTravel{p.operating_gap_m, p.support_gap_m, p.magnet_face_gap_m}};
}

core::LinearModel linearize(const PlantParameters& parameters,
                            const core::CoilDriveParameters& drive) {
  const core::BallParameters& p = ball_of(parameters);
  return core::BallPlant(p, drive).linearize_command(p.operating_gap_m);
}

/// One channel: the linearisation itself.
std::vector<core::LinearModel> channel_models(const PlantParameters& parameters,
                                              const core::CoilDriveParameters& drive) {
  return {linearize(parameters, drive)};
}

std::unique_ptr<core::PlantModel> build(const PlantParameters& parameters,
                                        const core::CoilDriveParameters& drive) {
  return std::make_unique<core::BallPlant>(ball_of(parameters), drive);
}

}  // namespace

const PlantType& ball_plant_type() {
  static const PlantType type{
      "ball",        "steel ball under one electromagnet (paper 000, Table 1)",
      parse,         travel,
      linearize,     build,
      channel_models};
  return type;
}

}  // namespace maglev::config
