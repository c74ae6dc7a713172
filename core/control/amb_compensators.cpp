#include "core/control/amb_compensators.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/design/c2d.h"
#include "core/rigid_plants/amb_rotor.h"

namespace maglev::core::control {
namespace {

using Complex = std::complex<double>;

double coefficient_scale(const Polynomial& p) {
  double scale = 0.0;
  for (Eigen::Index k = 0; k < p.size(); ++k) scale = std::max(scale, std::abs(p[k]));
  return scale;
}

}  // namespace

AmbDesignModel AmbDesignModel::from(const AmbRotorParameters& rotor, double speed_rad_s) {
  return AmbDesignModel{rotor.a0(), rotor.b0(), rotor.gyroscopic_ratio() * speed_rad_s};
}

Polynomial AmbDesignModel::denominator() const {
  Polynomial a(3);
  a << -a0, Complex(0.0, -gyroscopic_rad_s), 1.0;
  return a;
}

CompensatorDesign place_compensator(const AmbDesignModel& model,
                                    const std::vector<RegulationConstraint>& constraints,
                                    Properness properness,
                                    const std::vector<Complex>& desired_poles) {
  if (!(model.a0 > 0.0) || !(model.b0 > 0.0) || !std::isfinite(model.gyroscopic_rad_s)) {
    throw std::invalid_argument("place_compensator: need a0 > 0, b0 > 0, finite gyroscopic term");
  }
  const int nc = static_cast<int>(constraints.size());
  const int ng = nc + (properness == Properness::kProper ? 1 : 2);
  const int nh = nc + 1;
  const int nt = ng + 2;
  if (static_cast<int>(desired_poles.size()) != nt) {
    throw std::invalid_argument("place_compensator: " + std::to_string(nc) +
                                " constraint(s) need " + std::to_string(nt) +
                                " closed-loop poles, got " + std::to_string(desired_poles.size()));
  }
  for (const RegulationConstraint& c : constraints) {
    if (c.output == RegulatedOutput::kForce && std::abs(c.disturbance_pole) == 0.0) {
      throw std::invalid_argument(
          "place_compensator: the bearing force cannot vanish under a step force (eq. 2)");
    }
  }
  const Polynomial a = model.denominator();
  const Polynomial td = polynomial_from_roots(desired_poles);
  // Unknowns θ = [g_0 … g_{ng−1}, h_0 … h_nh]; rows: coefficients s^0 … s^{nt−1} of
  // a·g + b0·h = t_d (s^nt matches by monicity), then one row per constraint.
  const int unknowns = ng + nh + 1;
  Eigen::MatrixXcd M = Eigen::MatrixXcd::Zero(unknowns, unknowns);
  Eigen::VectorXcd rhs = Eigen::VectorXcd::Zero(unknowns);
  for (int k = 0; k < nt; ++k) {
    rhs[k] = td[k];
    for (int j = 0; j <= 2; ++j) {
      const int gi = k - j;
      if (gi >= 0 && gi < ng) M(k, gi) += a[j];
      if (gi == ng) rhs[k] -= a[j];  // the monic g_ng = 1
    }
    if (k <= nh) M(k, ng + k) += model.b0;
  }
  for (int r = 0; r < nc; ++r) {
    const Complex z = constraints[static_cast<std::size_t>(r)].disturbance_pole;
    const RegulatedOutput out = constraints[static_cast<std::size_t>(r)].output;
    const int row = nt + r;
    const double wg = out == RegulatedOutput::kCurrent ? 0.0
                      : out == RegulatedOutput::kForce ? model.a0
                                                       : 1.0;
    const double wh = out == RegulatedOutput::kDisplacement ? 0.0
                      : out == RegulatedOutput::kForce      ? -model.b0
                                                            : 1.0;
    Complex zk = 1.0;
    for (int k = 0; k <= std::max(ng, nh); ++k) {
      if (k < ng) M(row, k) += wg * zk;
      if (k == ng) rhs[row] -= wg * zk;
      if (k <= nh) M(row, ng + k) += wh * zk;
      zk *= z;
    }
  }
  const Eigen::FullPivLU<Eigen::MatrixXcd> lu(M);
  if (!lu.isInvertible()) {
    throw std::domain_error(
        "place_compensator: the constraints cannot be met by this compensator order (singular "
        "system: a constraint pole coincides with a plant pole, or two constraints conflict)");
  }
  const Eigen::VectorXcd theta = lu.solve(rhs);

  CompensatorDesign d;
  d.model = model;
  d.constraints = constraints;
  d.g = Polynomial::Zero(ng + 1);
  d.g.head(ng) = theta.head(ng);
  d.g[ng] = 1.0;
  d.h = theta.tail(nh + 1);
  // Rounding leaves ~1e-16 relative imaginary parts in a real design; a real law must be real.
  const double gs = coefficient_scale(d.g);
  const double hs = coefficient_scale(d.h);
  bool complex_coefficients = false;
  for (Eigen::Index k = 0; k < d.g.size(); ++k) {
    if (std::abs(d.g[k].imag()) > 1e-11 * gs) complex_coefficients = true;
  }
  for (Eigen::Index k = 0; k < d.h.size(); ++k) {
    if (std::abs(d.h[k].imag()) > 1e-11 * hs) complex_coefficients = true;
  }
  if (!complex_coefficients) {
    d.g = d.g.real().cast<Complex>();
    d.h = d.h.real().cast<Complex>();
  }
  d.complex_coefficients = complex_coefficients;
  d.desired_poles = Eigen::Map<const Eigen::VectorXcd>(desired_poles.data(), nt);
  d.controller_poles = polynomial_roots(d.g);
  // (A.1)/(A.3): a common root of g and h is a hidden (uncontrollable) mode of the loop.
  for (Eigen::Index k = 0; k < d.controller_poles.size(); ++k) {
    const Complex p = d.controller_poles[k];
    const double magnitude = std::max(1.0, std::abs(p));
    double hn = 0.0;
    for (Eigen::Index j = d.h.size() - 1; j >= 0; --j) hn = hn * magnitude + std::abs(d.h[j]);
    if (std::abs(polynomial_value(d.h, p)) <= 1e-9 * hn) {
      throw std::domain_error(
          "place_compensator: g and h share a root (a desired pole equals a controller pole)");
    }
    if (p.real() > 0.0) ++d.unstable_controller_pole_count;
  }
  const Polynomial t = polynomial_multiply(a, d.g) + [&] {
    Polynomial bh = Polynomial::Zero(nt + 1);
    bh.head(nh + 1) = model.b0 * d.h;
    return bh;
  }();
  d.closed_loop_poles = polynomial_roots(t);
  for (const RegulationConstraint& c : constraints) {
    d.disturbance_frequency_rad_s =
        std::max(d.disturbance_frequency_rad_s, std::abs(c.disturbance_pole.imag()));
  }
  d.frequency_scale_rad_s = std::max(1.0, std::pow(std::abs(td[0]), 1.0 / nt));
  return d;
}

CompensatorDesign design_zero_power(const AmbDesignModel& model, Properness properness,
                                    const std::vector<Complex>& poles) {
  return place_compensator(model, {{0.0, RegulatedOutput::kCurrent}}, properness, poles);
}

CompensatorDesign design_integral(const AmbDesignModel& model, Properness properness,
                                  const std::vector<Complex>& poles) {
  return place_compensator(model, {{0.0, RegulatedOutput::kDisplacement}}, properness, poles);
}

CompensatorDesign design_unbalance(const AmbDesignModel& model, double speed_rad_s,
                                   RegulatedOutput output, StaticRegulation static_regulation,
                                   Properness properness, const std::vector<Complex>& poles) {
  if (!(speed_rad_s > 0.0) || !std::isfinite(speed_rad_s)) {
    throw std::invalid_argument("design_unbalance: speed_rad_s must be finite and > 0");
  }
  std::vector<RegulationConstraint> constraints;
  if (static_regulation == StaticRegulation::kIntegral) {
    constraints.push_back({0.0, RegulatedOutput::kDisplacement});
  } else if (static_regulation == StaticRegulation::kZeroPower) {
    constraints.push_back({0.0, RegulatedOutput::kCurrent});
  }
  constraints.push_back({Complex(0.0, speed_rad_s), output});
  return place_compensator(model, constraints, properness, poles);
}

std::array<double, 4> zero_power_proper_closed_form(double a0, double b0,
                                                    const std::array<double, 4>& d) {
  const double g0 = -d[0] / a0;                    // (60)
  const double g1 = d[3];                          // (61)
  const double h1 = (d[1] + a0 * d[3]) / b0;       // (62), printed as a second "(61)"
  const double h2 = (d[2] + d[0] / a0 + a0) / b0;  // (63), "1/h0" → "1/b0"
  return {g0, g1, h1, h2};
}

std::array<double, 5> zero_power_strictly_proper_closed_form(double a0, double b0,
                                                             const std::array<double, 5>& d) {
  // (65): t = s⁵ + g2·s⁴ + (g1 − a0)·s³ + (g0 − a0·g2 + b0·h̃2)·s² + (−a0·g1 + b0·h̃1)·s − a0·g0.
  const double g2 = d[4];
  const double g1 = d[3] + a0;
  const double g0 = -d[0] / a0;
  const double h2 = (d[2] - g0 + a0 * g2) / b0;
  const double h1 = (d[1] + a0 * g1) / b0;
  return {g0, g1, g2, h1, h2};
}

std::array<double, 4> integral_proper_closed_form(double a0, double b0,
                                                  const std::array<double, 4>& d) {
  // t = s⁴ + g1·s³ + (b0·h2 − a0)·s² + (b0·h1 − a0·g1)·s + b0·h0.
  return {d[3], d[0] / b0, (d[1] + a0 * d[3]) / b0, (d[2] + a0) / b0};
}

design::StateSpace realize(const CompensatorDesign& design, int axes) {
  if (axes != 1 && axes != 2) throw std::invalid_argument("realize: axes must be 1 or 2");
  if (axes == 1 && design.complex_coefficients) {
    throw std::invalid_argument(
        "realize: a complex-coefficient compensator couples x and y; realise it on 2 axes");
  }
  const Eigen::Index n = design.g.size() - 1;
  const double omega = design.frequency_scale_rad_s;
  // σ = s/Ω: ĝ_k = g_k·Ω^(k−n), ĥ_k = h_k·Ω^(k−n); K(s) = −ĥ(σ)/ĝ(σ).
  Polynomial gs = Polynomial::Zero(n + 1);
  Polynomial hs = Polynomial::Zero(n + 1);
  for (Eigen::Index k = 0; k <= n; ++k) {
    const double scale = std::pow(omega, static_cast<double>(k - n));
    gs[k] = design.g[k] * scale;
    if (k < design.h.size()) hs[k] = design.h[k] * scale;
  }
  const Complex direct = -hs[n];
  Eigen::MatrixXcd Ac = Eigen::MatrixXcd::Zero(n, n);
  Eigen::MatrixXcd Bc = Eigen::MatrixXcd::Zero(n, 1);
  Eigen::MatrixXcd Cc = Eigen::MatrixXcd::Zero(1, n);
  for (Eigen::Index k = 0; k + 1 < n; ++k) Ac(k, k + 1) = omega;
  for (Eigen::Index k = 0; k < n; ++k) {
    Ac(n - 1, k) = -omega * gs[k];
    Cc(0, k) = -(hs[k] - hs[n] * gs[k]);  // numerator of −ĥ/ĝ minus its direct part
  }
  if (n > 0) Bc(n - 1, 0) = omega;
  Eigen::MatrixXcd Dc(1, 1);
  Dc(0, 0) = direct;
  if (axes == 1) {
    return design::StateSpace(Ac.real(), Bc.real(), Cc.real(), Dc.real());
  }
  auto embed = [](const Eigen::MatrixXcd& m) {
    Eigen::MatrixXd r(2 * m.rows(), 2 * m.cols());
    r << m.real(), -m.imag(), m.imag(), m.real();
    return r;
  };
  return design::StateSpace(embed(Ac), embed(Bc), embed(Cc), embed(Dc));
}

design::DiscreteStateSpace discretize(const CompensatorDesign& design, int axes,
                                      double sample_period_s) {
  return design::c2d_tustin(realize(design, axes), sample_period_s,
                            design.disturbance_frequency_rad_s);
}

Eigen::VectorXcd closed_loop_poles(const LinearModel& plant, const design::StateSpace& k) {
  const Eigen::Index np = plant.A.rows();
  const Eigen::Index nk = k.A.rows();
  if (k.B.cols() != plant.C.rows() || k.C.rows() != plant.B.cols()) {
    throw std::invalid_argument("closed_loop_poles: compensator and plant sizes disagree");
  }
  Eigen::MatrixXd A(np + nk, np + nk);
  A.topLeftCorner(np, np) = plant.A + plant.B * k.D * plant.C;
  A.topRightCorner(np, nk) = plant.B * k.C;
  A.bottomLeftCorner(nk, np) = k.B * plant.C;
  A.bottomRightCorner(nk, nk) = k.A;
  return Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues();
}

}  // namespace maglev::core::control
