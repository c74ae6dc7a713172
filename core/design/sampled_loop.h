#pragma once

#include <Eigen/Dense>

#include "core/design/lti.h"
#include "core/design/margins.h"

namespace maglev::core::design {

/// The loop a rig closes, for any number of channels: the ZOH plant `plant` (state x, input the
/// commands d it applies, output the measurements y it samples), a discrete law `law` (input y,
/// output the commands u, both as deviations from the operating point) and the one-sample
/// computational delay of DESIGN.md (the command answering sample k is applied from tick k + 1,
/// d_{k+1} = u_k). State [x; law state; d]. It is how a decentralised design is judged on the
/// coupled plant: the law may be block-diagonal, the plant is not. Throws std::invalid_argument
/// when the shapes do not fit (law inputs ≠ plant outputs, law outputs ≠ plant inputs), the
/// sample periods differ or the plant has a direct feedthrough (a sampled plant has none).
Eigen::MatrixXd sampled_loop_matrix(const DiscreteStateSpace& plant, const DiscreteStateSpace& law);

/// Eigenvalues z of sampled_loop_matrix, and the same as s = ln(z)/Ts (for reports in rad/s).
struct SampledLoopPoles {
  Eigen::VectorXcd z;
  Eigen::VectorXcd s;
  double spectral_radius = 0.0;  ///< max |z|: the loop is stable iff < 1
};
SampledLoopPoles sampled_loop_poles(const DiscreteStateSpace& plant, const DiscreteStateSpace& law);

/// The loop broken at command `channel` with every other channel closed: input the command
/// injected for that channel (what the plant applies from the next tick), output what the law
/// computes for it. Negated, this is the loop-at-a-time return ratio L = −T of the
/// negative-feedback convention of margins.h, the per-channel view ISO 14839-3 takes of a
/// multi-axis bearing. Throws what sampled_loop_matrix throws, and for a channel out of range.
DiscreteStateSpace loop_broken_at(const DiscreteStateSpace& plant, const DiscreteStateSpace& law,
                                  Eigen::Index channel);

/// Stability margins and |S|max of loop_broken_at(plant, law, channel), on a grid from 0.1 rad/s
/// to just below Nyquist (LU-solved per frequency: the laws' gains in volts per metre make
/// design::frequency_response's pivot test too strict near an integrator's z = 1).
StabilityMargins loop_at_a_time_margins(const DiscreteStateSpace& plant,
                                        const DiscreteStateSpace& law, Eigen::Index channel);

}  // namespace maglev::core::design
