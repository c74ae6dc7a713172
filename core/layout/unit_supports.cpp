#include "core/layout/unit_supports.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "core/layout/superpose.h"

namespace maglev::core::layout {

namespace fp = flexible_plate;

namespace {
constexpr int kMaxUnits = 32;
constexpr int kMaxTerms = kMaxUnits + 3;
}  // namespace

double spread_from_line_m(std::span<const fp::PlanePoint> points_m) {
  const auto m = static_cast<double>(points_m.size());
  if (points_m.empty()) return 0.0;
  double cx = 0.0, cy = 0.0;
  for (const auto& p : points_m) {
    cx += p.x_m;
    cy += p.y_m;
  }
  cx /= m;
  cy /= m;
  double sxx = 0.0, syy = 0.0, sxy = 0.0;
  for (const auto& p : points_m) {
    sxx += (p.x_m - cx) * (p.x_m - cx);
    syy += (p.y_m - cy) * (p.y_m - cy);
    sxy += (p.x_m - cx) * (p.y_m - cy);
  }
  // Smallest eigenvalue of the 2×2 scatter matrix, in closed form.
  const double half_trace = 0.5 * (sxx + syy);
  const double radius = std::hypot(0.5 * (sxx - syy), sxy);
  return std::sqrt(std::max(half_trace - radius, 0.0) / m);
}

UnitSupports::UnitSupports(const FreePlateGreen& green, std::span<const fp::PlanePoint> units_m)
    : green_(&green) {
  set_units(units_m);
}

void UnitSupports::set_units(std::span<const fp::PlanePoint> units_m) {
  const FreePlateGreen& green = *green_;
  stencils_.clear();
  const int m = static_cast<int>(units_m.size());
  if (m > kMaxUnits) {
    throw std::invalid_argument("UnitSupports: at most " + std::to_string(kMaxUnits) +
                                " units, got " + std::to_string(m));
  }
  if (m < 3) {
    throw std::invalid_argument("UnitSupports: " + std::to_string(m) +
                                " units cannot hold a free plate (its rigid motions need >= 3 "
                                "non-collinear supports)");
  }
  const fp::PlateGrid& grid = green.grid();
  for (int a = 0; a < m; ++a) {
    stencils_.push_back(grid.stencil(units_m[a]));
    for (int b = 0; b < a; ++b) {
      if (std::hypot(units_m[a].x_m - units_m[b].x_m, units_m[a].y_m - units_m[b].y_m) < 1e-9) {
        throw std::invalid_argument("UnitSupports: units " + std::to_string(b) + " and " +
                                    std::to_string(a) + " are at the same position");
      }
    }
  }
  if (spread_from_line_m(units_m) < 1e-6) {
    throw std::invalid_argument(
        "UnitSupports: the units are collinear; the free plate would rotate about their line "
        "(its rigid modes 1, x, y need >= 3 non-collinear supports)");
  }
  const int n = grid.node_count();
  const Eigen::MatrixXd& rigid = green.rigid_modes();
  gb_.setZero(n, m);
  Eigen::MatrixXd q = Eigen::MatrixXd::Zero(m, 3);
  for (int j = 0; j < m; ++j) {
    const fp::BilinearStencil& s = stencils_[j];
    for (int k = 0; k < 4; ++k) {
      if (s.weight[k] == 0.0) continue;
      if (green.tabulated(s.node[k])) {
        gb_.col(j) += s.weight[k] * green.column(s.node[k]);
      } else {
        gb_.col(j) += s.weight[k] * green.apply(Eigen::VectorXd::Unit(n, s.node[k]));
      }
      q.row(j) += s.weight[k] * rigid.row(s.node[k]);
    }
  }
  Eigen::MatrixXd system = Eigen::MatrixXd::Zero(m + 3, m + 3);
  for (int i = 0; i < m; ++i) {
    const fp::BilinearStencil& s = stencils_[i];
    for (int j = 0; j < m; ++j) {
      for (int k = 0; k < 4; ++k) system(i, j) += s.weight[k] * gb_(s.node[k], j);
    }
  }
  system.topRightCorner(m, 3) = -q;
  system.bottomLeftCorner(3, m) = q.transpose();
  lu_.compute(system);
  if (lu_.rank() < m + 3) {
    throw std::invalid_argument("UnitSupports: the support system is singular (units collinear?)");
  }
}

Eigen::VectorXd UnitSupports::support_solution(const Eigen::VectorXd& free_response_m,
                                               const Eigen::Vector3d& load_resultant,
                                               Eigen::VectorXd& reaction_n) const {
  const int m = unit_count();
  Eigen::VectorXd rhs(m + 3);
  for (int j = 0; j < m; ++j) rhs[j] = stencils_[j].read(free_response_m);
  rhs.tail(3) = load_resultant;
  Eigen::VectorXd x = lu_.solve(rhs);
  reaction_n = x.head(m);
  return x;
}

DeflectionMeasures UnitSupports::solve_and_measure(const Eigen::VectorXd& free_response_m,
                                                   const Eigen::Vector3d& load_resultant,
                                                   Eigen::VectorXd& deflection_m,
                                                   Eigen::VectorXd& reaction_n) const {
  const int m = unit_count();
  const Eigen::VectorXd x = support_solution(free_response_m, load_resultant, reaction_n);
  double coefficient[kMaxTerms];
  const double* column[kMaxTerms];
  const Eigen::MatrixXd& rigid = green_->rigid_modes();
  for (int j = 0; j < m; ++j) {
    coefficient[j] = -x[j];
    column[j] = gb_.col(j).data();
  }
  for (int k = 0; k < 3; ++k) {
    coefficient[m + k] = x[m + k];
    column[m + k] = rigid.col(k).data();
  }
  deflection_m.resize(free_response_m.size());
  return superpose_and_measure(free_response_m.data(), {coefficient, std::size_t(m + 3)},
                               {column, std::size_t(m + 3)}, deflection_m.data(),
                               static_cast<int>(free_response_m.size()));
}

void UnitSupports::solve(const Eigen::VectorXd& free_response_m,
                         const Eigen::Vector3d& load_resultant, Eigen::VectorXd& deflection_m,
                         Eigen::VectorXd& reaction_n) const {
  const Eigen::VectorXd x = support_solution(free_response_m, load_resultant, reaction_n);
  deflection_m = free_response_m;
  deflection_m.noalias() -= gb_ * reaction_n;
  deflection_m.noalias() += green_->rigid_modes() * x.tail(3);
}

}  // namespace maglev::core::layout
