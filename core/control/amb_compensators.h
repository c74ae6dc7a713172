#pragma once

#include <Eigen/Dense>
#include <array>
#include <complex>
#include <vector>

#include "core/control/polynomial.h"
#include "core/design/lti.h"
#include "core/linear_model.h"

namespace maglev::core {
struct AmbRotorParameters;
}

namespace maglev::core::control {

/// Paper 002's current-input bearing model in the complex variable x_c (one axis is the real
/// case): X_c = (b0·I_c + d0·W_c)/a(s) with a(s) = s² − j·γ_g·s − a0, a0 = ks/m, b0 = ki/m,
/// d0 = 1/m (eqs. 4–5, 15) and γ_g = (Ip/It)·ω the gyroscopic term of AmbRotorPlant (0 for the
/// paper's eqs. 7–8). Displacements point towards the magnet; all SI.
struct AmbDesignModel {
  double a0 = 0.0;                ///< ks/m [1/s²]
  double b0 = 0.0;                ///< ki/m [N/(A·kg)]
  double gyroscopic_rad_s = 0.0;  ///< (Ip/It)·ω [rad/s]

  /// From a rotor's parameters at rotor speed speed_rad_s (gyroscopic term included when set).
  static AmbDesignModel from(const AmbRotorParameters& rotor, double speed_rad_s);
  /// a(s), ascending coefficients.
  Polynomial denominator() const;
};

/// What must vanish in steady state under a disturbance with pole p (p = 0: a step force;
/// p = jω: the unbalance e^{jωt}). The conditions are linear in the compensator coefficients
/// (I_c = −h/g·X_c): displacement g(p) = 0 (eqs. 23, 33), current h(p) = 0 (eqs. 26, 43) and
/// bearing force a0·g(p) − b0·h(p) = 0 (eq. 55). Force at p = 0 is impossible (eq. 2).
enum class RegulatedOutput { kDisplacement, kCurrent, kForce };

struct RegulationConstraint {
  std::complex<double> disturbance_pole;
  RegulatedOutput output = RegulatedOutput::kDisplacement;
};

/// Proper (h/g may have a direct term, eq. 57) or strictly proper (eq. 64).
enum class Properness { kProper, kStrictlyProper };

/// A compensator I_c(s) = −h(s)/g(s)·X_c(s) of minimal order for its constraints and where its
/// closed loop t(s) = a(s)·g(s) + b0·h(s) has its roots. g is monic.
struct CompensatorDesign {
  AmbDesignModel model;
  std::vector<RegulationConstraint> constraints;
  Polynomial g;                        ///< controller denominator (monic)
  Polynomial h;                        ///< controller numerator
  Eigen::VectorXcd desired_poles;      ///< as requested
  Eigen::VectorXcd closed_loop_poles;  ///< roots of a·g + b0·h, computed back from g and h
  Eigen::VectorXcd controller_poles;   ///< roots of g
  /// Controller poles with Re > 0. The minimal zero-power compensator always has one (g0 =
  /// −d0/a0 < 0, eq. 60): the closed loop is stable but the law must never run open loop.
  int unstable_controller_pole_count = 0;
  bool complex_coefficients = false;  ///< true: x and y are coupled (realise with axes = 2)
  /// Frequency of the disturbance model (largest |Im p|): Tustin prewarps here so that the
  /// internal model e^{jωTs} is exact in discrete time [rad/s].
  double disturbance_frequency_rad_s = 0.0;
  /// Ω used to scale the realisation (states ~ unit size): |t(0)|^(1/deg t) [rad/s].
  double frequency_scale_rad_s = 1.0;
};

/// Solves the constrained pole placement ("Diophantine") problem of paper 002 §6 for any set of
/// constraints: with n_c constraints, deg h = n_c + 1 and deg g = n_c + 1 (proper) or n_c + 2
/// (strictly proper), so the unknowns match the deg(t) coefficients plus the constraints exactly;
/// desired_poles must have deg t = deg g + 2 entries (complex allowed: a complex-coefficient
/// design realised on two axes has the desired poles and their conjugates). Throws
/// std::invalid_argument for a wrong pole count or a force constraint at p = 0, and
/// std::domain_error when the linear system is singular or g and h share a root (A.1/A.3).
CompensatorDesign place_compensator(const AmbDesignModel& model,
                                    const std::vector<RegulationConstraint>& constraints,
                                    Properness properness,
                                    const std::vector<std::complex<double>>& desired_poles);

/// Zero-power compensator (i/w_step → 0, eqs. 56–65): 4 poles (proper, eq. 57) or 5 (eq. 64).
CompensatorDesign design_zero_power(const AmbDesignModel& model, Properness properness,
                                    const std::vector<std::complex<double>>& poles);
/// Integral compensator (x/w_step → 0, eq. 23, Fig. 3): g = s·g̃, 4 or 5 poles.
CompensatorDesign design_integral(const AmbDesignModel& model, Properness properness,
                                  const std::vector<std::complex<double>>& poles);

/// What the unbalance compensator also does against a constant force.
enum class StaticRegulation { kNone, kIntegral, kZeroPower };

/// Unbalance compensator (eqs. 29–55) at rotor speed ω for the chosen output, optionally with an
/// integral or zero-power constraint at s = 0; complex coefficients unless ω = 0. Proper: 4 poles
/// (5 with a static constraint); strictly proper: one more.
CompensatorDesign design_unbalance(const AmbDesignModel& model, double speed_rad_s,
                                   RegulatedOutput output, StaticRegulation static_regulation,
                                   Properness properness,
                                   const std::vector<std::complex<double>>& poles);

/// The paper's closed forms, with the seeds-README errata applied, for checking the general
/// solver: eqs. (60)–(63) for eq. (57) (d = d0…d3 of eq. 59): g0 = −d0/a0, g1 = d3,
/// h̃1 = (d1 + a0·d3)/b0, h̃2 = (d2 + d0/a0 + a0)/b0. Returns {g0, g1, h̃1, h̃2}.
std::array<double, 4> zero_power_proper_closed_form(double a0, double b0,
                                                    const std::array<double, 4>& d);
/// Eq. (65) with its missing s restored, solved for eq. (64) (d = d0…d4): g2 = d4, g1 = d3 + a0,
/// g0 = −d0/a0, h̃2 = (d2 − g0 + a0·g2)/b0, h̃1 = (d1 + a0·g1)/b0. Returns {g0, g1, g2, h̃1, h̃2}.
std::array<double, 5> zero_power_strictly_proper_closed_form(double a0, double b0,
                                                             const std::array<double, 5>& d);
/// The same construction for the integral compensator (not printed in the paper; §6 says it
/// carries over): g = s² + g1·s, h = h2·s² + h1·s + h0 with g1 = d3, h2 = (d2 + a0)/b0,
/// h1 = (d1 + a0·d3)/b0, h0 = d0/b0. Returns {g1, h0, h1, h2}.
std::array<double, 4> integral_proper_closed_form(double a0, double b0,
                                                  const std::array<double, 4>& d);

/// Continuous state space of the compensator, input the displacement(s) x [m] (towards the magnet,
/// relative to the reference), output the control-current command(s) [A] (i = −h/g·x). axes = 1
/// needs real coefficients; axes = 2 realises the complex law in real variables (eqs. 36–37,
/// 49–50): with x_c = x + j·y and K = K_r + j·K_i the real system has A = [[A_r, −A_i], [A_i,
/// A_r]] and likewise B, C, D, so its poles are the controller poles and their conjugates. A real
/// design on two axes is block diagonal. Controllable canonical form in σ = s/Ω (Ω =
/// frequency_scale_rad_s) so that the states are well scaled.
design::StateSpace realize(const CompensatorDesign& design, int axes);

/// Tustin discretisation of realize(design, axes) at Ts, prewarped at the disturbance frequency
/// (if any), so that the controller's poles at 0 and at jω map exactly to z = 1 and e^{jωTs}: the
/// internal model, and with it zero steady-state error at the sampling instants, survives
/// discretisation.
design::DiscreteStateSpace discretize(const CompensatorDesign& design, int axes,
                                      double sample_period_s);

/// Eigenvalues of the loop of a current-input plant (state space, input currents, output
/// displacements; e.g. AmbRotorPlant::linearize_current_input) closed by a compensator realised
/// on the same number of axes: A_cl = [[A_p + B_p·D_k·C_p, B_p·C_k], [B_k·C_p, A_k]].
Eigen::VectorXcd closed_loop_poles(const LinearModel& plant, const design::StateSpace& compensator);

}  // namespace maglev::core::control
