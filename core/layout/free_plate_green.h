#pragma once

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <array>
#include <memory>
#include <span>
#include <vector>

#include "core/flexible_plate/plate_grid.h"
#include "core/flexible_plate/plate_statics.h"

namespace maglev::core::layout {

/// Unit-load responses (Green's functions) of the *free* plate modulo its rigid modes, factored
/// once and tabulated for the nodes a layout search will load or support. The free operator K is
/// singular (null space {1, x, y}), so a response is only defined for a self-equilibrated load
/// and only up to a rigid motion. The plate is therefore pinned at three fixed, well spread
/// interior "anchor" nodes: G = K_ff⁻¹ of the anchored plate (zero rows at the anchors). For any
/// load g with zero resultant (Rᵀg = 0) the anchors carry nothing, so K·(G·g) = g exactly: G is a
/// generalised inverse on the balanced loads, and every supported solution is G·(f − B·r) plus a
/// rigid motion R·α (UnitSupports solves for r and α). Anchors in the interior (not at corners)
/// keep |G·f| within a few times the final deflection, so the rigid correction cancels little.
/// The factor is computed once in the constructor; tabulated columns are dense (N per node, 195 MB
/// for all 4941 nodes of the 10 mm grid) and shared read-only, so one instance serves all threads.
class FreePlateGreen {
 public:
  /// Factors the anchored plate and tabulates the columns of `tabulated_nodes` (each once; order
  /// kept). Throws std::invalid_argument for a node outside the grid.
  explicit FreePlateGreen(const flexible_plate::PlateGrid& grid,
                          std::span<const int> tabulated_nodes = {});

  const flexible_plate::PlateGrid& grid() const { return statics_->grid(); }
  int node_count() const { return grid().node_count(); }
  const Eigen::SparseMatrix<double>& stiffness() const { return statics_->stiffness(); }
  /// N×3 rigid modes [1, x, y] (x, y in metres) at the nodes.
  const Eigen::MatrixXd& rigid_modes() const { return rigid_modes_; }
  const std::array<int, 3>& anchor_nodes() const { return anchors_; }

  /// G·f for one nodal force vector (one solve on the factor; allocates). For a balanced f this
  /// is a deflection with K·w = f.
  Eigen::VectorXd apply(const Eigen::VectorXd& nodal_force_n) const;
  /// True when node's column is tabulated.
  bool tabulated(int node) const { return column_of_[node] >= 0; }
  /// The tabulated column of node (G·e_node) [m/N]; throws std::out_of_range if not tabulated.
  Eigen::Map<const Eigen::VectorXd> column(int node) const;
  int tabulated_count() const { return static_cast<int>(columns_.cols()); }

  /// Rᵀ·f: total downward force [N] and its first moments Σx·f, Σy·f [N·m].
  Eigen::Vector3d resultant(const Eigen::VectorXd& nodal_force_n) const {
    return rigid_modes_.transpose() * nodal_force_n;
  }

 private:
  std::unique_ptr<flexible_plate::PlateStatics> statics_;
  std::array<int, 3> anchors_{};
  Eigen::MatrixXd rigid_modes_;
  Eigen::MatrixXd columns_;
  std::vector<int> column_of_;
};

}  // namespace maglev::core::layout
