#include "core/design/sampled_loop.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

namespace maglev::core::design {
namespace {

using Complex = std::complex<double>;
using Eigen::MatrixXd;

void check_fit(const DiscreteStateSpace& plant, const DiscreteStateSpace& law) {
  if (law.input_count() != plant.output_count() || law.output_count() != plant.input_count()) {
    throw std::invalid_argument("sampled loop: the law maps " + std::to_string(law.input_count()) +
                                " inputs to " + std::to_string(law.output_count()) +
                                " outputs, the plant has " + std::to_string(plant.output_count()) +
                                " outputs and " + std::to_string(plant.input_count()) + " inputs");
  }
  if (std::abs(plant.Ts - law.Ts) > 1e-12 * plant.Ts) {
    throw std::invalid_argument("sampled loop: plant Ts " + std::to_string(plant.Ts) +
                                " s differs from law Ts " + std::to_string(law.Ts) + " s");
  }
  if (plant.Dd.size() > 0 && plant.Dd.cwiseAbs().maxCoeff() != 0.0) {
    throw std::invalid_argument("sampled loop: the plant has a direct feedthrough D != 0");
  }
}

}  // namespace

MatrixXd sampled_loop_matrix(const DiscreteStateSpace& plant, const DiscreteStateSpace& law) {
  check_fit(plant, law);
  const Eigen::Index n = plant.state_count(), nc = law.state_count(), m = plant.input_count();
  MatrixXd loop = MatrixXd::Zero(n + nc + m, n + nc + m);
  loop.block(0, 0, n, n) = plant.Ad;
  loop.block(0, n + nc, n, m) = plant.Bd;
  loop.block(n, 0, nc, n) = law.Bd * plant.Cd;
  loop.block(n, n, nc, nc) = law.Ad;
  loop.block(n + nc, 0, m, n) = law.Dd * plant.Cd;
  loop.block(n + nc, n, m, nc) = law.Cd;
  return loop;
}

SampledLoopPoles sampled_loop_poles(const DiscreteStateSpace& plant,
                                    const DiscreteStateSpace& law) {
  SampledLoopPoles out;
  out.z = sampled_loop_matrix(plant, law).eigenvalues();
  out.s.resize(out.z.size());
  for (Eigen::Index i = 0; i < out.z.size(); ++i) {
    out.s[i] = std::log(out.z[i]) / plant.Ts;
    out.spectral_radius = std::max(out.spectral_radius, std::abs(out.z[i]));
  }
  return out;
}

DiscreteStateSpace loop_broken_at(const DiscreteStateSpace& plant, const DiscreteStateSpace& law,
                                  Eigen::Index channel) {
  MatrixXd a = sampled_loop_matrix(plant, law);
  const Eigen::Index n = plant.state_count(), nc = law.state_count(), m = plant.input_count();
  if (channel < 0 || channel >= m) {
    throw std::invalid_argument("sampled loop: channel " + std::to_string(channel) +
                                " out of range (" + std::to_string(m) + " channels)");
  }
  // Cut the delay line of this channel: its next value is the injected input, and what the law
  // computed for it becomes the output.
  const Eigen::Index row = n + nc + channel;
  MatrixXd c = a.row(row);
  a.row(row).setZero();
  MatrixXd b = MatrixXd::Zero(a.rows(), 1);
  b(row, 0) = 1.0;
  return DiscreteStateSpace(a, b, c, MatrixXd::Zero(1, 1), plant.Ts);
}

StabilityMargins loop_at_a_time_margins(const DiscreteStateSpace& plant,
                                        const DiscreteStateSpace& law, Eigen::Index channel) {
  const DiscreteStateSpace t = loop_broken_at(plant, law, channel);
  // The loop of a five-unit plate has ~70 states and the margin search evaluates it at ~1500
  // frequencies: reduce Ad = Q·H·Qᵀ to upper Hessenberg form once, so each point is an O(n²)
  // elimination of zI − H (one subdiagonal, pivoting between neighbouring rows) instead of a
  // dense O(n³) LU. Orthogonal Q keeps the conditioning of the original problem.
  const Eigen::HessenbergDecomposition<MatrixXd> hessenberg(t.Ad);
  const MatrixXd h = hessenberg.matrixH();
  const MatrixXd q = hessenberg.matrixQ();
  const Eigen::VectorXcd b = (q.transpose() * t.Bd.col(0)).cast<Complex>();
  const Eigen::RowVectorXcd c = (t.Cd.row(0) * q).cast<Complex>();
  const Eigen::Index n = h.rows();
  const LoopResponse loop = [&, n](double w) {
    const Complex z = std::exp(Complex(0.0, w * t.Ts));
    Eigen::MatrixXcd m = -h.cast<Complex>();
    m.diagonal().array() += z;
    Eigen::VectorXcd x = b;
    for (Eigen::Index k = 0; k + 1 < n; ++k) {
      if (std::abs(m(k + 1, k)) > std::abs(m(k, k))) {
        m.row(k).tail(n - k).swap(m.row(k + 1).tail(n - k));
        std::swap(x[k], x[k + 1]);
      }
      if (m(k + 1, k) == Complex(0.0)) continue;
      const Complex f = m(k + 1, k) / m(k, k);
      m.row(k + 1).tail(n - k) -= f * m.row(k).tail(n - k);
      x[k + 1] -= f * x[k];
    }
    for (Eigen::Index k = n - 1; k >= 0; --k) {
      x[k] = (x[k] - (m.row(k).tail(n - k - 1) * x.tail(n - k - 1))(0)) / m(k, k);
    }
    return -(c * x)(0);
  };
  MarginOptions grid;
  grid.omega_min_rad_s = 0.1;
  grid.omega_max_rad_s = 0.999 * std::numbers::pi / t.Ts;
  return stability_margins(loop, grid);
}

}  // namespace maglev::core::design
