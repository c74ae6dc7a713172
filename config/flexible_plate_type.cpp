#include "config/flexible_plate_type.h"

#include <stdexcept>

namespace maglev::config {
namespace {

namespace fp = core::flexible_plate;

/// [[x, y], ...] in metres, plate-corner origin; `count` entries, or any number when count < 0.
std::vector<fp::PlanePoint> parse_points(YamlMap& block, std::string_view key, int count) {
  const YAML::Node list = block.node(key);
  const std::string path = block.key_path(key);
  if (!list.IsSequence()) block.fail(key, "expected a list of [x_m, y_m] points");
  if (count >= 0 && static_cast<int>(list.size()) != count) {
    block.fail(key,
               "expected " + std::to_string(count) + " points, got " + std::to_string(list.size()));
  }
  std::vector<fp::PlanePoint> points;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const YAML::Node p = list[i];
    const std::string at = path + "[" + std::to_string(i) + "]";
    if (!p.IsSequence() || p.size() != 2) block.fail_at(p, at, "expected [x_m, y_m]");
    try {
      points.push_back({p[0].as<double>(), p[1].as<double>()});
    } catch (const YAML::Exception&) {
      block.fail_at(p, at, "expected two numbers [x_m, y_m]");
    }
  }
  return points;
}

std::shared_ptr<const PlantParameters> parse(YamlMap& block) {
  auto parsed = std::make_shared<FlexiblePlatePlantParameters>();
  fp::FlexiblePlatePlantParameters& p = parsed->plate;

  YamlMap plate = block.map("plate");
  p.plate.length_x_m = plate.positive_number("length_x_m");
  p.plate.width_y_m = plate.positive_number("width_y_m");
  p.plate.thickness_m = plate.positive_number("thickness_m");
  p.plate.youngs_modulus_pa = plate.positive_number("youngs_modulus_pa");
  p.plate.poisson_ratio = plate.positive_number("poisson_ratio", true);
  p.plate.density_kg_m3 = plate.positive_number("density_kg_m3");
  p.plate.gravity_m_s2 = plate.positive_number("gravity_m_s2");
  p.plate.grid_spacing_m = plate.positive_number("grid_spacing_m");
  plate.finish();

  YamlMap unit = block.map("unit");
  p.unit.turns_per_coil = unit.positive_number("turns_per_coil");
  p.unit.pole_area_m2 = unit.positive_number("pole_area_m2");
  p.unit.gap_offset_m = unit.positive_number("gap_offset_m", true);
  p.unit.coil_resistance_ohm = unit.positive_number("coil_resistance_ohm");
  p.unit.operating_gap_m = unit.positive_number("operating_gap_m");
  unit.finish();

  const std::vector<fp::PlanePoint> units = parse_points(block, "unit_positions_m", 5);
  std::copy(units.begin(), units.end(), p.unit_positions.begin());
  p.landing_gap_m = block.positive_number("landing_gap_m");
  p.magnet_face_gap_m = block.positive_number("magnet_face_gap_m", true);
  p.permanent_magnets = parse_points(block, "permanent_magnets_m", -1);
  p.permanent_magnet_gap_m = block.positive_number("permanent_magnet_gap_m");

  YamlMap law = block.map("permanent_magnet_law");
  p.permanent_magnet_law.contact_force_n = law.positive_number("contact_force_n", true);
  p.permanent_magnet_law.decay_length_m = law.positive_number("decay_length_m");
  p.permanent_magnet_law.exponent = law.positive_number("exponent");
  p.permanent_magnet_law.interaction_gain = law.positive_number("interaction_gain", true);
  p.permanent_magnet_law.interaction_length_m = law.positive_number("interaction_length_m");
  law.finish();

  p.mode_count = static_cast<int>(block.integer("mode_count", 0, 200));
  p.modal_damping_ratio = block.positive_number("modal_damping_ratio", true);
  p.rk4_substeps = static_cast<int>(block.integer("rk4_substeps", 1, 1000));
  try {
    p.validate();
  } catch (const std::invalid_argument& e) {
    block.fail("", e.what());
  }
  return parsed;
}

const fp::FlexiblePlatePlantParameters& plate_of(const PlantParameters& parameters) {
  return dynamic_cast<const FlexiblePlatePlantParameters&>(parameters).plate;
}

std::vector<ChannelTravel> travel(const PlantParameters& parameters) {
  const fp::FlexiblePlatePlantParameters& p = plate_of(parameters);
  return std::vector<ChannelTravel>(
      5, ChannelTravel{p.unit.operating_gap_m, p.landing_gap_m, p.magnet_face_gap_m});
}

core::LinearModel linearize(const PlantParameters& parameters,
                            const core::CoilDriveParameters& drive) {
  const fp::FlexiblePlatePlantParameters& p = plate_of(parameters);
  return fp::FlexiblePlatePlant(p, drive).linearize_command(p.unit.operating_gap_m);
}

/// Per unit, the body is the plate as that unit's coil pulls on it above the plate's modes: the
/// mass m_c = 1/(M_r⁻¹)_cc of the reduced model at the unit's own gap coordinate (about 0.03 kg,
/// a sixth of the weight share F_c/g: the thin plate moves locally), with the unit's negative
/// spring 2F_c/(X + x0) and current gain 2F_c/I_c, its coil and the rig's power stage. This puts
/// each channel's instability where the plate has its five unstable local modes (100–125 rad/s;
/// the weight share would put it at 62 rad/s, and a law designed on that is unstable on the
/// plate). The plate's stiffness between the units and its mass coupling are left out; the
/// coupled check sees them.
std::vector<core::LinearModel> channel_models(const PlantParameters& parameters,
                                              const core::CoilDriveParameters& drive) {
  const fp::FlexiblePlatePlantParameters& p = plate_of(parameters);
  const double gap_m = p.unit.operating_gap_m;
  const double x1_m = gap_m + p.unit.gap_offset_m;
  const fp::FlexiblePlatePlant plant(p, drive);
  const fp::FlexiblePlatePlant::UnitArray current_a = plant.equilibrium_current_a(gap_m);
  // linearize(): state [x (nr); ẋ (nr); i (5)], x starting with the five unit gaps; the current
  // of unit c enters the acceleration of gap c as −(2F_c/I_c)·(M_r⁻¹)_cc.
  const core::LinearModel full = plant.linearize(gap_m);
  const int nr = plant.reduced_order();
  std::vector<core::LinearModel> out;
  for (int c = 0; c < fp::FlexiblePlatePlant::kUnits; ++c) {
    const double i_a = current_a[static_cast<std::size_t>(c)];
    const double force_n = p.unit.force_constant_n_m2_per_a2() * (i_a / x1_m) * (i_a / x1_m);
    const double current_gain_n_per_a = 2.0 * force_n / i_a;
    const double mass_kg = -current_gain_n_per_a / full.A(nr + c, 2 * nr + c);
    core::LinearModel unit;
    unit.A = Eigen::MatrixXd{{0.0, 1.0}, {2.0 * force_n / x1_m / mass_kg, 0.0}};
    unit.B = Eigen::MatrixXd{{0.0}, {-current_gain_n_per_a / mass_kg}};
    unit.C = Eigen::MatrixXd{{1.0, 0.0}};
    unit.D = Eigen::MatrixXd::Zero(1, 1);
    unit.x_op = Eigen::Vector2d(gap_m, 0.0);
    unit.u_op = Eigen::VectorXd::Constant(1, i_a);
    out.push_back(
        core::coil_channel_model(unit, p.unit.coil_resistance_ohm, p.unit.inductance_h(), drive));
  }
  return out;
}

std::unique_ptr<core::PlantModel> build(const PlantParameters& parameters,
                                        const core::CoilDriveParameters& drive) {
  return std::make_unique<fp::FlexiblePlatePlant>(plate_of(parameters), drive);
}

}  // namespace

const PlantType& flexible_plate_plant_type() {
  static const PlantType type{
      "flexible_plate",
      "thin 800x600x0.24 mm steel plate on five electromagnet units (paper 003), modal FDM",
      parse,
      travel,
      linearize,
      build,
      channel_models};
  return type;
}

}  // namespace maglev::config
