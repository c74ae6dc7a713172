#include "config/amb_controllers.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "config/amb_rotor_type.h"
#include "config/linear_controllers.h"
#include "core/control/compensator_controller.h"

namespace maglev::config {
namespace {

namespace ctl = core::control;

void parse_common(YamlMap& design, AmbCompensatorDesignSpec& spec) {
  spec.poles =
      parse_stable_poles(design, "poles", "[[-150, 150], [-150, -150], [-300, 0], [-400, 0]]");
  const std::string properness = design.text("properness");
  if (properness == "proper") {
    spec.properness = ctl::Properness::kProper;
  } else if (properness == "strictly_proper") {
    spec.properness = ctl::Properness::kStrictlyProper;
  } else {
    design.fail("properness", "expected proper | strictly_proper, got '" + properness + "'");
  }
  spec.tracking_rate_rad_s = design.positive_number("tracking_rate_rad_s");
  spec.takeover_time_constant_s = design.positive_number("takeover_time_constant_s");
  if (design.has("current_loop_bandwidth_rad_s")) {
    spec.current_loop_bandwidth_rad_s = design.positive_number("current_loop_bandwidth_rad_s");
  }
}

template <class Design>
std::shared_ptr<const ControllerDesign> parse_static(YamlMap& design) {
  auto spec = std::make_shared<Design>();
  parse_common(design, *spec);
  return spec;
}

std::shared_ptr<const ControllerDesign> parse_unbalance(YamlMap& design) {
  auto spec = std::make_shared<UnbalanceDesign>();
  parse_common(design, *spec);
  const std::string regulate = design.text("regulate");
  if (regulate == "displacement") {
    spec->regulate = ctl::RegulatedOutput::kDisplacement;
  } else if (regulate == "current") {
    spec->regulate = ctl::RegulatedOutput::kCurrent;
  } else if (regulate == "force") {
    spec->regulate = ctl::RegulatedOutput::kForce;
  } else {
    design.fail("regulate",
                "expected displacement | current | force (what must not ripple at the rotor "
                "speed), got '" +
                    regulate + "'");
  }
  spec->frequency_hz = design.number("frequency_hz");
  if (!(spec->frequency_hz > 0.0)) {
    design.fail("frequency_hz", "the rotor speed must be > 0 Hz, got " +
                                    format_number(spec->frequency_hz) +
                                    " (for a constant force use type: integral or zero_power)");
  }
  const std::string stat = design.text("static_regulation");
  if (stat == "integral") {
    spec->static_regulation = ctl::StaticRegulation::kIntegral;
  } else if (stat == "zero_power") {
    spec->static_regulation = ctl::StaticRegulation::kZeroPower;
  } else if (stat == "none") {
    spec->static_regulation = ctl::StaticRegulation::kNone;
  } else {
    design.fail("static_regulation", "expected integral | zero_power | none, got '" + stat + "'");
  }
  return spec;
}

const core::AmbRotorParameters& rotor_of(const ControllerConfig& config, const RigConfig& rig) {
  if (rig.model != "amb_rotor") {
    throw config.error("rig", "type '" + config.type +
                                  "' is designed for model 'amb_rotor', the rig " +
                                  rig.path.string() + " is '" + rig.model + "'");
  }
  return rig.plant_as<AmbRotorPlantParameters>("amb_rotor").rotor;
}

/// Number of poles the minimal design of this file needs (for a message naming the count).
std::size_t wanted_pole_count(const ControllerConfig& config) {
  const auto& spec = dynamic_cast<const AmbCompensatorDesignSpec&>(*config.design);
  std::size_t constraints = 1;
  if (const auto* u = dynamic_cast<const UnbalanceDesign*>(&spec)) {
    if (u->static_regulation != ctl::StaticRegulation::kNone) constraints = 2;
  }
  // deg t = deg g + 2 with deg g = n_c + 1 (proper) or n_c + 2 (strictly proper).
  return constraints + 3 + (spec.properness == ctl::Properness::kStrictlyProper ? 1 : 0);
}

std::unique_ptr<core::Controller> build_compensator(const ControllerConfig& config,
                                                    const RigConfig& rig) {
  const auto& spec = dynamic_cast<const AmbCompensatorDesignSpec&>(*config.design);
  const core::AmbRotorParameters& rotor = rotor_of(config, rig);
  const ctl::CompensatorDesign design = design_amb_compensator(config, rig);
  ctl::CompensatorControllerConfig law;
  law.sample_period_s = config.sample_period_s;
  law.drive = rig.actuator;
  law.coil_resistance_ohm = rotor.coil_resistance_ohm;
  if (const auto kc =
          software_current_loop_gain_v_per_a(config, rig, spec.current_loop_bandwidth_rad_s,
                                             rotor.coil_resistance_ohm, rotor.inductance_h)) {
    law.current_loop_gain_v_per_a = *kc;
  }
  law.tracking_rate_rad_s = spec.tracking_rate_rad_s;
  law.takeover_time_constant_s = spec.takeover_time_constant_s;
  law.voltage_limits = config.voltage_limits;
  try {
    law.validate();
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    const std::string key =
        what.find("tracking_rate") != std::string::npos ? "design.tracking_rate_rad_s"
        : what.find("takeover") != std::string::npos    ? "design.takeover_time_constant_s"
                                                        : "design";
    throw config.error(key, what);
  }
  try {
    return std::make_unique<ctl::CompensatorController>(design, rotor.dof, law);
  } catch (const std::exception& e) {
    throw config.error("design.tracking_rate_rad_s", e.what());
  }
}

std::vector<std::string> compensator_warnings(const ControllerConfig& config,
                                              const RigConfig& rig) {
  const ctl::CompensatorDesign design = design_amb_compensator(config, rig);
  // Counted here with a tolerance rather than from unstable_controller_pole_count: the internal
  // model's poles sit on the imaginary axis by construction (s = 0, s = jω) and may come out of
  // the root finder with a real part of +1e-13, which is marginal, not unstable.
  std::string poles;
  int count = 0;
  for (const std::complex<double>& p : design.controller_poles) {
    if (p.real() > 1e-9 * std::max(1.0, std::abs(p))) {
      ++count;
      poles += (poles.empty() ? "" : ", ") + format_number(p.real()) +
               (p.imag() != 0.0 ? (p.imag() > 0 ? "+" : "") + format_number(p.imag()) + "j" : "");
    }
  }
  if (count == 0) return {};
  return {config.path.string() + ": '" + config.id + "' (" + config.type + ") has " +
          std::to_string(count) + " unstable controller pole(s) (" + poles +
          " rad/s; paper 002's minimal zero-power compensator always has one): the closed loop "
          "is stable, but the law must never run open loop; in standby it tracks the applied "
          "command through a stable observer, and its shadow output is refused when not finite"};
}

}  // namespace

ctl::CompensatorDesign design_amb_compensator(const ControllerConfig& config,
                                              const RigConfig& rig) {
  const auto& spec = dynamic_cast<const AmbCompensatorDesignSpec&>(*config.design);
  const core::AmbRotorParameters& rotor = rotor_of(config, rig);
  const auto* unbalance = dynamic_cast<const UnbalanceDesign*>(&spec);
  if (unbalance != nullptr && rotor.dof != 2) {
    throw config.error("rig",
                       "the unbalance compensator acts on the rotating force, i.e. on "
                       "x + j·y: it needs a 2-DOF rig (dof: 2), " +
                           rig.path.string() + " has dof " + std::to_string(rotor.dof));
  }
  const std::size_t wanted = wanted_pole_count(config);
  if (spec.poles.size() != wanted) {
    throw config.error(
        "design.poles",
        "this " + config.type + " design (" +
            (spec.properness == ctl::Properness::kProper ? "proper" : "strictly proper") +
            ") has " + std::to_string(wanted) + " closed-loop poles, got " +
            std::to_string(spec.poles.size()));
  }
  // The design speed sets the gyroscopic term of a(s): the unbalance frequency, or the speed the
  // rig starts at for the static laws (0 on a non-gyroscopic rotor either way).
  const double speed_rad_s = unbalance != nullptr ? 2.0 * std::numbers::pi * unbalance->frequency_hz
                                                  : rotor.rotor_speed_rad_s;
  const ctl::AmbDesignModel model = ctl::AmbDesignModel::from(rotor, speed_rad_s);
  ctl::CompensatorDesign design;
  try {
    if (unbalance != nullptr) {
      design = ctl::design_unbalance(model, speed_rad_s, unbalance->regulate,
                                     unbalance->static_regulation, spec.properness, spec.poles);
    } else if (dynamic_cast<const ZeroPowerDesign*>(&spec) != nullptr) {
      design = ctl::design_zero_power(model, spec.properness, spec.poles);
    } else {
      design = ctl::design_integral(model, spec.properness, spec.poles);
    }
  } catch (const std::exception& e) {
    throw config.error("design.poles", e.what());
  }
  if (design.complex_coefficients && rotor.dof != 2) {
    throw config.error("rig",
                       "the design has complex coefficients (gyroscopic rotor), which "
                       "need both axes: use a dof: 2 rig");
  }
  return design;
}

ControllerType zero_power_controller_type() {
  return ControllerType{
      "zero_power", "paper 002 zero-power compensator: coil current -> 0 under a constant force",
      &parse_static<ZeroPowerDesign>, &build_compensator, &compensator_warnings};
}

ControllerType integral_controller_type() {
  return ControllerType{"integral",
                        "paper 002 integral compensator: displacement -> 0 under a constant force",
                        &parse_static<IntegralDesign>, &build_compensator, &compensator_warnings};
}

ControllerType unbalance_controller_type() {
  return ControllerType{"unbalance",
                        "paper 002 unbalance compensator: no whirl, current or force ripple at the "
                        "rotor speed",
                        &parse_unbalance, &build_compensator, &compensator_warnings};
}

}  // namespace maglev::config
