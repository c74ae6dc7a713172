#include "core/flexible_plate/plate_grid.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace maglev::core::flexible_plate {
namespace {

void require_positive(double value, const char* name) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string("PlateParameters.") + name +
                                " must be finite and > 0, got " + std::to_string(value));
  }
}

// Number of intervals of `spacing` in `side`; throws if it does not divide the side.
int intervals(double side, double spacing, const char* name) {
  const double n = side / spacing;
  const double rounded = std::round(n);
  if (rounded < 2.0 || std::abs(n - rounded) > 1e-6) {
    throw std::invalid_argument(std::string("PlateParameters.grid_spacing_m must divide ") + name +
                                " into >= 2 intervals");
  }
  return static_cast<int>(rounded);
}

}  // namespace

void PlateParameters::validate() const {
  require_positive(length_x_m, "length_x_m");
  require_positive(width_y_m, "width_y_m");
  require_positive(thickness_m, "thickness_m");
  require_positive(youngs_modulus_pa, "youngs_modulus_pa");
  require_positive(density_kg_m3, "density_kg_m3");
  require_positive(gravity_m_s2, "gravity_m_s2");
  require_positive(grid_spacing_m, "grid_spacing_m");
  if (!(poisson_ratio >= 0.0 && poisson_ratio < 0.5)) {
    throw std::invalid_argument("PlateParameters.poisson_ratio must be in [0, 0.5)");
  }
  intervals(length_x_m, grid_spacing_m, "length_x_m");
  intervals(width_y_m, grid_spacing_m, "width_y_m");
}

double PlateParameters::flexural_rigidity_n_m() const {
  return youngs_modulus_pa * thickness_m * thickness_m * thickness_m /
         (12.0 * (1.0 - poisson_ratio * poisson_ratio));
}

double PlateParameters::areal_mass_kg_m2() const { return density_kg_m3 * thickness_m; }

double PlateParameters::self_weight_pressure_n_m2() const {
  return areal_mass_kg_m2() * gravity_m_s2;
}

double PlateParameters::weight_n() const {
  return self_weight_pressure_n_m2() * length_x_m * width_y_m;
}

PlateGrid::PlateGrid(const PlateParameters& parameters) : parameters_(parameters) {
  parameters_.validate();
  nx_ = intervals(parameters_.length_x_m, parameters_.grid_spacing_m, "length_x_m") + 1;
  ny_ = intervals(parameters_.width_y_m, parameters_.grid_spacing_m, "width_y_m") + 1;
  const double s = spacing_m();
  nodal_area_m2_.resize(node_count());
  for (int j = 0; j < ny_; ++j) {
    const double wy = (j == 0 || j == ny_ - 1) ? 0.5 : 1.0;
    for (int i = 0; i < nx_; ++i) {
      const double wx = (i == 0 || i == nx_ - 1) ? 0.5 : 1.0;
      nodal_area_m2_[node(i, j)] = wx * wy * s * s;
    }
  }
}

int PlateGrid::node_at(const PlanePoint& p) const {
  const double fi = p.x_m / spacing_m();
  const double fj = p.y_m / spacing_m();
  const int i = static_cast<int>(std::lround(fi));
  const int j = static_cast<int>(std::lround(fj));
  if (std::abs(fi - i) > 1e-6 || std::abs(fj - j) > 1e-6 || i < 0 || j < 0 || i >= nx_ ||
      j >= ny_) {
    throw std::invalid_argument("PlateGrid: point (" + std::to_string(p.x_m) + ", " +
                                std::to_string(p.y_m) + ") m is not a grid node");
  }
  return node(i, j);
}

BilinearStencil PlateGrid::stencil(const PlanePoint& p) const {
  const double fi = p.x_m / spacing_m();
  const double fj = p.y_m / spacing_m();
  if (!(fi >= -1e-9 && fj >= -1e-9 && fi <= nx_ - 1 + 1e-9 && fj <= ny_ - 1 + 1e-9)) {
    throw std::invalid_argument("PlateGrid: point (" + std::to_string(p.x_m) + ", " +
                                std::to_string(p.y_m) + ") m is outside the plate");
  }
  const int i = std::clamp(static_cast<int>(std::floor(fi)), 0, nx_ - 2);
  const int j = std::clamp(static_cast<int>(std::floor(fj)), 0, ny_ - 2);
  const double u = std::clamp(fi - i, 0.0, 1.0);
  const double v = std::clamp(fj - j, 0.0, 1.0);
  BilinearStencil s;
  s.node = {node(i, j), node(i + 1, j), node(i, j + 1), node(i + 1, j + 1)};
  s.weight = {(1 - u) * (1 - v), u * (1 - v), (1 - u) * v, u * v};
  return s;
}

void PlateGrid::add_point_force(const PlanePoint& p, double force_n,
                                Eigen::VectorXd& nodal_force_n) const {
  const BilinearStencil s = stencil(p);
  for (int k = 0; k < 4; ++k) nodal_force_n[s.node[k]] += force_n * s.weight[k];
}

Eigen::VectorXd PlateGrid::self_weight_load_n() const {
  return parameters_.self_weight_pressure_n_m2() * nodal_area_m2_;
}

}  // namespace maglev::core::flexible_plate
