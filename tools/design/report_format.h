#pragma once

// Text and YAML rendering shared by maglev-design's YAML-mode designs (servo and H∞ DIA): numbers,
// matrices, pole lists, margins, the rig path a controller file names, and the coupled sampled
// loop that every multi-channel design is judged on.

#include <Eigen/Dense>
#include <complex>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "config/rig_config.h"
#include "config/yaml_map.h"
#include "core/design/lti.h"
#include "core/design/margins.h"
#include "core/design/sampled_loop.h"

namespace maglev::design_tool {

std::string number(double x);        ///< %.17g: round-trips through a YAML file
std::string short_number(double x);  ///< %.6g: for reports
std::string yaml_matrix(const Eigen::MatrixXd& m);
std::string text_matrix(const std::string& name, const Eigen::MatrixXd& m);
std::string text_poles(const std::string& name, const Eigen::VectorXcd& p);
std::string margins_text(const core::design::StabilityMargins& margins);

/// A design file's list of poles [rad/s]: numbers or [re, im] pairs, each with Re < 0.
std::vector<std::complex<double>> parse_poles(config::YamlMap& design, std::string_view key);

/// The rig as the controller file names it: relative when both live in the same tree (a
/// repository's config/), so the pair can move together; absolute otherwise (a file written to
/// /tmp should not climb to the root).
std::filesystem::path rig_reference(const config::RigConfig& rig,
                                    const std::filesystem::path& out_file);

/// The law as the rig runs it, closed on the rig's full (coupled) linearisation: `measured` is
/// the linearisation with the outputs the law reads (the gaps, and for a current-command law the
/// coil currents too), `law` maps their deviations to the command deviations at the rig's Ts.
struct CoupledLoop {
  core::design::SampledLoopPoles poles;
  std::vector<core::design::StabilityMargins> margins;  ///< loop at a time, per channel
  /// Poles at z = 1 to rounding (|z − 1| ≤ kHeldIntegratorTolerance): integrator combinations
  /// that neither the plant nor the outputs see, e.g. the fourth integrator of a rigid plate on
  /// four magnets (three degrees of freedom), whose self-equilibrated current pattern moves
  /// nothing. They hold what they are given, exactly at z = 1, so rounding puts them on either
  /// side; they are reported, not judged.
  int held_integrator_modes = 0;
  double spectral_radius_of_the_rest = 0.0;  ///< max |z| over the other poles: stable iff < 1
};
inline constexpr double kHeldIntegratorTolerance = 1e-8;
CoupledLoop analyse_coupled_loop(const core::LinearModel& measured,
                                 const core::design::DiscreteStateSpace& law);

/// Report lines for a coupled loop: its poles as s = ln(z)/Ts, spectral radius, per channel the
/// margins and |S|max with the ISO 14839-3 zone.
std::string coupled_loop_text(const config::RigConfig& rig, const CoupledLoop& loop);

/// Throws std::domain_error (with `report` in front) if the coupled loop is not stable.
void require_stable(const std::string& report, const CoupledLoop& loop);

}  // namespace maglev::design_tool
