// What the design solvers share to check their input and to say what is wrong with it: matrix
// shapes and complex numbers as text for the messages, and the unit-independent rank test of
// the PBH conditions. Internal to core/ (also used by core's runtime laws for their messages).
#pragma once

#include <Eigen/Dense>
#include <complex>
#include <string>

namespace maglev::core::design::detail {

/// "rows x cols" of m, e.g. "3x2", for shape errors.
std::string shape(const Eigen::MatrixXd& m);

/// z as "re + imj" (6 significant digits), e.g. "-50 + 30j", for poles and modes in messages.
std::string format(std::complex<double> z);

/// σ_min(M)/‖M‖_F after equilibrating the rows and columns of M to unit norm (a few alternating
/// sweeps): rank is invariant under that diagonal scaling, so a PBH test such as
/// σ_min([λI − A, B]) ≤ tol does not depend on the physical units of the states and a badly
/// scaled but controllable model passes. 0 for a zero matrix.
double relative_sigma_min(Eigen::MatrixXcd M);

}  // namespace maglev::core::design::detail
