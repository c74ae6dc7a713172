#include "config/amb_rotor_type.h"

#include <stdexcept>
#include <string>

namespace maglev::config {
namespace {

std::shared_ptr<const PlantParameters> parse(YamlMap& block) {
  auto parsed = std::make_shared<AmbRotorPlantParameters>();
  core::AmbRotorParameters& p = parsed->rotor;
  p.dof = static_cast<int>(block.integer("dof", 1, 2));
  p.mass_kg = block.positive_number("mass_kg");
  p.ks_n_per_m = block.positive_number("ks_n_per_m");
  p.ki_n_per_a = block.positive_number("ki_n_per_a");
  p.coil_resistance_ohm = block.positive_number("coil_resistance_ohm");
  p.inductance_h = block.positive_number("inductance_h");
  p.nominal_gap_m = block.positive_number("nominal_gap_m");
  p.clearance_m = block.positive_number("clearance_m");
  if (p.clearance_m >= p.nominal_gap_m) {
    block.fail("clearance_m", "must be < nominal_gap_m (" + format_number(p.nominal_gap_m) +
                                  "), got " + format_number(p.clearance_m));
  }
  const std::string current_model = block.text("current_model");
  if (current_model == "coil") {
    p.current_model = core::AmbCurrentModel::kCoil;
  } else if (current_model == "ideal_current") {
    p.current_model = core::AmbCurrentModel::kIdealCurrent;
  } else {
    block.fail("current_model", "expected coil | ideal_current, got '" + current_model + "'");
  }
  p.polar_inertia_kg_m2 = block.positive_number("polar_inertia_kg_m2", true);
  p.transverse_inertia_kg_m2 = block.positive_number("transverse_inertia_kg_m2", true);
  if (p.polar_inertia_kg_m2 > 0.0 && p.dof != 2) {
    block.fail("polar_inertia_kg_m2", "gyroscopic coupling needs dof: 2 (use 0 for dof: 1)");
  }
  if (p.polar_inertia_kg_m2 > 0.0 && !(p.transverse_inertia_kg_m2 > 0.0)) {
    block.fail("transverse_inertia_kg_m2", "must be > 0 when polar_inertia_kg_m2 > 0");
  }
  // The unbalance is given either as the mass-centre offset ε or as the unbalance m·ε.
  const auto eccentricity = block.optional_number("eccentricity_m");
  const auto unbalance = block.optional_number("unbalance_mass_kg_m");
  if (eccentricity.has_value() == unbalance.has_value()) {
    block.fail(eccentricity ? "unbalance_mass_kg_m" : "eccentricity_m",
               "give exactly one of eccentricity_m and unbalance_mass_kg_m");
  }
  if (eccentricity) {
    if (*eccentricity < 0.0) block.fail("eccentricity_m", "must be >= 0");
    p.eccentricity_m = *eccentricity;
  } else {
    if (*unbalance < 0.0) block.fail("unbalance_mass_kg_m", "must be >= 0");
    p.eccentricity_m = *unbalance / p.mass_kg;
  }
  p.unbalance_phase_rad = block.number("unbalance_phase_rad");
  p.rotor_speed_rad_s = block.number("rotor_speed_rad_s");
  p.rk4_substeps = static_cast<int>(block.integer("rk4_substeps", 1, 1000));
  try {
    p.validate();  // core's own checks, in case they are stricter than the ones above
  } catch (const std::invalid_argument& e) {
    block.fail("", e.what());
  }
  return parsed;
}

const core::AmbRotorParameters& rotor_of(const PlantParameters& parameters) {
  return dynamic_cast<const AmbRotorPlantParameters&>(parameters).rotor;
}

std::vector<ChannelTravel> travel(const PlantParameters& parameters) {
  const core::AmbRotorParameters& p = rotor_of(parameters);
  // The touchdown bearing is both stops: it rests at +c of gap, and stops the rotor at −c.
  return std::vector<ChannelTravel>(static_cast<std::size_t>(p.dof),
                                    ChannelTravel{p.nominal_gap_m, p.nominal_gap_m + p.clearance_m,
                                                  p.nominal_gap_m - p.clearance_m});
}

core::LinearModel linearize(const PlantParameters& parameters,
                            const core::CoilDriveParameters& drive) {
  const core::AmbRotorParameters& p = rotor_of(parameters);
  core::LinearModel model = core::AmbRotorPlant(p, drive).linearize_command_input();
  // Displacement x → gap = nominal − x: negate the position and velocity states (T = T⁻¹).
  const int n = model.state_count();
  Eigen::VectorXd t = Eigen::VectorXd::Ones(n);
  t.head(2 * p.dof).setConstant(-1.0);
  const Eigen::MatrixXd T = t.asDiagonal();
  model.A = T * model.A * T;
  model.B = T * model.B;
  model.C = -(model.C * T);  // the output is the gap, not x
  model.x_op = Eigen::VectorXd::Zero(n);
  model.x_op.head(p.dof).setConstant(p.nominal_gap_m);
  return model;
}

/// Per axis, the 1-DOF bearing of the same rotor (Fig. 1): the gyroscopic term that couples x
/// and y in the 2-DOF rig is left out (exact at standstill; at speed it turns the axes' modes
/// into forward and backward whirl, which the coupled check sees).
std::vector<core::LinearModel> channel_models(const PlantParameters& parameters,
                                              const core::CoilDriveParameters& drive) {
  AmbRotorPlantParameters axis;
  axis.rotor = rotor_of(parameters);
  axis.rotor.dof = 1;
  axis.rotor.polar_inertia_kg_m2 = 0.0;  // one axis has no gyroscopic partner
  return std::vector<core::LinearModel>(static_cast<std::size_t>(rotor_of(parameters).dof),
                                        linearize(axis, drive));
}

std::unique_ptr<core::PlantModel> build(const PlantParameters& parameters,
                                        const core::CoilDriveParameters& drive) {
  return std::make_unique<core::AmbRotorPlant>(rotor_of(parameters), drive);
}

}  // namespace

const PlantType& amb_rotor_plant_type() {
  static const PlantType type{
      "amb_rotor",
      "active magnetic bearing rotor, 1 or 2 radial axes, unbalance, gyroscopics (paper 002)",
      parse,
      travel,
      linearize,
      build,
      channel_models};
  return type;
}

}  // namespace maglev::config
