#pragma once

#include <Eigen/Dense>

#include "core/flexible_plate/plate_statics.h"

namespace maglev::core::flexible_plate {

/// Lowest natural modes of the supported plate.
struct PlateModes {
  Eigen::VectorXd frequency_hz;  ///< ascending
  Eigen::MatrixXd shape;         ///< one column per mode, per node, Φᵀ·M·Φ = I, 0 at supports
  int iterations = 0;            ///< subspace iterations used
};

/// Solves K·φ = ω²·M·φ on the supported plate (lumped mass M = ρh·A_n) for the lowest
/// mode_count modes by subspace iteration on the factor PlateStatics already holds: each sweep
/// solves K_ff·Y = M·X for a block of p = mode_count + 8 vectors (inverse iteration, the
/// shift-invert of a zero shift, which converges at (ω_i/ω_{p+1})² per sweep) and then
/// Rayleigh–Ritz on the p×p pencil (YᵀKY, YᵀMY) with GeneralizedSelfAdjointEigenSolver. It stops
/// when the wanted eigenvalues change by less than tolerance (relative). Throws
/// std::runtime_error if max_iterations are not enough.
PlateModes supported_plate_modes(const PlateStatics& statics, int mode_count,
                                 double tolerance = 1e-10, int max_iterations = 300);

}  // namespace maglev::core::flexible_plate
