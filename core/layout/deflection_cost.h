#pragma once

#include <Eigen/Dense>

namespace maglev::core::layout {

/// Paper 003's two deflection measures of a plate shape over all N analysis points (the FDM
/// nodes, N = 4941 on the 10 mm grid): J_Z = Σ|z_i|/N, the mean deflection (eq. 2), and
/// J_D = max|z_i|, the largest (eq. 3), both in metres, z measured from the plane of the units.
struct DeflectionMeasures {
  double mean_abs_m = 0.0;  ///< J_Z
  double max_abs_m = 0.0;   ///< J_D
};

/// J_Z and J_D of a nodal deflection field.
inline DeflectionMeasures measure_deflection(const Eigen::VectorXd& deflection_m) {
  const auto magnitude = deflection_m.cwiseAbs();
  return {magnitude.sum() / static_cast<double>(deflection_m.size()), magnitude.maxCoeff()};
}

/// The weighting of eq. (4): J = W_Z·J_Z/J_Z0 + W_D·J_D/J_D0 with W_Z + W_D = 1 (Table 1's seven
/// patterns run W_Z = 0, 0.1, 0.3, 0.5, 0.7, 0.9, 1). J = 1 for the reference layout whatever the
/// weighting, lower is flatter.
struct Weighting {
  double mean_weight = 0.5;  ///< W_Z
  double max_weight = 0.5;   ///< W_D

  /// Throws std::invalid_argument unless both are finite and >= 0, not both 0, and they sum to 1
  /// within 1e-9 (eq. 4), each message saying which.
  void validate() const;
  /// J for measures m against the reference layout's measures (J_Z0, J_D0).
  double cost(const DeflectionMeasures& m, const DeflectionMeasures& reference) const {
    return mean_weight * m.mean_abs_m / reference.mean_abs_m +
           max_weight * m.max_abs_m / reference.max_abs_m;
  }
};

}  // namespace maglev::core::layout
