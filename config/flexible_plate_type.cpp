#include "config/flexible_plate_type.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <sstream>
#include <stdexcept>

namespace maglev::config {
namespace {

namespace fp = core::flexible_plate;

/// [[x, y], ...] in metres, plate-corner origin; `count` entries, or any number when count < 0.
/// `check(point)` returns why a point is not allowed ("" if it is), reported at its line.
std::vector<fp::PlanePoint> parse_points(
    YamlMap& block, std::string_view key, int count,
    const std::function<std::string(const fp::PlanePoint&)>& check) {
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
    const std::string why = check(points.back());
    if (!why.empty()) block.fail_at(p, at, why);
  }
  return points;
}

/// Why p is not on the plate ("" if it is).
std::string off_plate(const fp::PlateParameters& plate, const fp::PlanePoint& p) {
  if (std::isfinite(p.x_m) && std::isfinite(p.y_m) && p.x_m >= 0.0 && p.y_m >= 0.0 &&
      p.x_m <= plate.length_x_m && p.y_m <= plate.width_y_m) {
    return "";
  }
  std::ostringstream out;
  out << "(" << p.x_m << ", " << p.y_m << ") m is off the " << plate.length_x_m << " x "
      << plate.width_y_m << " m plate";
  return out.str();
}

/// Why p cannot hold a unit: the modal plant puts each unit's gap coordinate on an FDM node.
std::string not_a_unit_node(const fp::PlateParameters& plate, const fp::PlanePoint& p) {
  const std::string off = off_plate(plate, p);
  if (!off.empty()) return off;
  const double s = plate.grid_spacing_m;
  const double fi = p.x_m / s, fj = p.y_m / s;
  if (std::abs(fi - std::round(fi)) > 1e-6 || std::abs(fj - std::round(fj)) > 1e-6) {
    std::ostringstream out;
    out << "(" << p.x_m << ", " << p.y_m << ") m is not a node of the " << s
        << " m grid (plate.grid_spacing_m): units stand on grid nodes";
    return out.str();
  }
  return "";
}

/// Twice the largest triangle area the units span [m²]: 0 when they are all on one line.
double largest_triangle_area2_m2(const std::vector<fp::PlanePoint>& p) {
  double largest = 0.0;
  for (std::size_t a = 0; a < p.size(); ++a) {
    for (std::size_t b = a + 1; b < p.size(); ++b) {
      for (std::size_t c = b + 1; c < p.size(); ++c) {
        const double cross = (p[b].x_m - p[a].x_m) * (p[c].y_m - p[a].y_m) -
                             (p[b].y_m - p[a].y_m) * (p[c].x_m - p[a].x_m);
        largest = std::max(largest, std::abs(cross));
      }
    }
  }
  return largest;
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

  try {
    p.plate.validate();
  } catch (const std::invalid_argument& e) {
    block.fail("plate", e.what());
  }
  const std::vector<fp::PlanePoint> units =
      parse_points(block, "unit_positions_m", 5,
                   [&](const fp::PlanePoint& q) { return not_a_unit_node(p.plate, q); });
  for (std::size_t a = 0; a < units.size(); ++a) {
    for (std::size_t b = 0; b < a; ++b) {
      if (std::hypot(units[a].x_m - units[b].x_m, units[a].y_m - units[b].y_m) < 1e-9) {
        block.fail("unit_positions_m", "units " + std::to_string(b) + " and " + std::to_string(a) +
                                           " are at the same position");
      }
    }
  }
  // The free plate's rigid modes 1, x, y: supports on one line leave it free to turn about it.
  if (largest_triangle_area2_m2(units) < 1e-6) {
    block.fail("unit_positions_m",
               "the units are collinear: the free plate would turn about their line (>= 3 "
               "non-collinear units needed)");
  }
  std::copy(units.begin(), units.end(), p.unit_positions.begin());
  p.landing_gap_m = block.positive_number("landing_gap_m");
  p.magnet_face_gap_m = block.positive_number("magnet_face_gap_m", true);
  p.permanent_magnets =
      parse_points(block, "permanent_magnets_m", -1,
                   [&](const fp::PlanePoint& q) { return off_plate(p.plate, q); });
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
