#pragma once

#include <Eigen/Dense>
#include <array>

namespace maglev::core::flexible_plate {

/// A point in the plate plane [m], origin at a plate corner, x along the 800 mm side.
struct PlanePoint {
  double x_m = 0.0;
  double y_m = 0.0;
};

/// The four nodes of the grid cell that holds a point and their bilinear weights (non-negative,
/// summing to 1). It is the one interpolation of the grid: a point force is spread onto the nodes
/// with these weights and a nodal field is read at the point with the same weights, so a point
/// support's load and its constraint are each other's transpose (what keeps the supported
/// operator symmetric and the reactions in balance). Weights may be 0 (a point on a node).
struct BilinearStencil {
  std::array<int, 4> node{};
  std::array<double, 4> weight{};
  /// Σ weight·field[node]: the field at the point.
  double read(const Eigen::VectorXd& nodal_field) const {
    return weight[0] * nodal_field[node[0]] + weight[1] * nodal_field[node[1]] +
           weight[2] * nodal_field[node[2]] + weight[3] * nodal_field[node[3]];
  }
};

/// The five electromagnet units of paper 003 (seeds README layout): centre unit first, then the
/// four outer units. Unit No. 5 of the paper is index 4.
inline constexpr std::array<PlanePoint, 5> kPaper003UnitPositions{
    {{0.400, 0.300}, {0.150, 0.120}, {0.650, 0.120}, {0.150, 0.480}, {0.650, 0.480}}};

/// Geometry and material of paper 003's thin plate (galvanised SS400, 800×600×0.24 mm) and the
/// FDM grid spacing. Steel constants are the seeds README values (E = 206 GPa, ν = 0.3,
/// ρ = 7850 kg/m³, g = 9.8 m/s²), which give D = 0.2608 N·m and ρhg = 18.46 N/m². The spacing
/// must divide both sides (10 mm gives the paper's 81×61 = 4941 nodes; 5 mm gives 161×121).
struct PlateParameters {
  double length_x_m = 0.8;
  double width_y_m = 0.6;
  double thickness_m = 0.24e-3;
  double youngs_modulus_pa = 206e9;
  double poisson_ratio = 0.3;
  double density_kg_m3 = 7850.0;
  double gravity_m_s2 = 9.8;
  double grid_spacing_m = 0.01;

  /// Throws std::invalid_argument naming the offending field.
  void validate() const;
  /// D = E·h³/(12(1 − ν²)) [N·m].
  double flexural_rigidity_n_m() const;
  /// ρ·h [kg/m²].
  double areal_mass_kg_m2() const;
  /// ρ·h·g [N/m²], the self-weight pressure.
  double self_weight_pressure_n_m2() const;
  /// ρ·h·g·L·W [N].
  double weight_n() const;
};

/// The regular FDM grid over the plate: nodes (i, j) at (i·s, j·s), numbered i + j·nx. Each node
/// owns a lumped (trapezoidal) area s² (halved on edges, quartered at corners); these areas sum to
/// the plate area exactly, which is what makes nodal loads, the lumped mass and the support
/// reactions balance the plate weight to rounding.
class PlateGrid {
 public:
  explicit PlateGrid(const PlateParameters& parameters = {});

  const PlateParameters& parameters() const { return parameters_; }
  int nx() const { return nx_; }
  int ny() const { return ny_; }
  int node_count() const { return nx_ * ny_; }
  double spacing_m() const { return parameters_.grid_spacing_m; }
  int node(int i, int j) const { return i + j * nx_; }
  double x_m(int node) const { return (node % nx_) * spacing_m(); }
  double y_m(int node) const { return (node / nx_) * spacing_m(); }
  /// Lumped nodal areas [m²].
  const Eigen::VectorXd& nodal_area_m2() const { return nodal_area_m2_; }
  /// Node at p; throws std::invalid_argument if p is not on a node (within 1e-6 of the spacing).
  int node_at(const PlanePoint& p) const;
  /// The bilinear stencil of p (the cell's lower-left node first, then +x, +y, +x+y); a point on
  /// the far edge belongs to the last cell. Throws std::invalid_argument if p is outside the plate.
  BilinearStencil stencil(const PlanePoint& p) const;
  /// Adds force_n at p to a nodal force vector, shared bilinearly between the four nodes of the
  /// cell that contains p (so the total and the first moments are preserved). Throws if p is
  /// outside the plate.
  void add_point_force(const PlanePoint& p, double force_n, Eigen::VectorXd& nodal_force_n) const;
  /// Self-weight as nodal forces ρhg·A_n [N], positive downward.
  Eigen::VectorXd self_weight_load_n() const;

 private:
  PlateParameters parameters_;
  int nx_;
  int ny_;
  Eigen::VectorXd nodal_area_m2_;
};

}  // namespace maglev::core::flexible_plate
