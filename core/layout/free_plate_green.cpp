#include "core/layout/free_plate_green.h"

#include <stdexcept>
#include <string>

namespace maglev::core::layout {

namespace fp = flexible_plate;

namespace {

// Nodes nearest to fractions (a, b) of the plate's sides.
fp::PlanePoint node_near(const fp::PlateGrid& grid, double a, double b) {
  const int i = static_cast<int>(a * (grid.nx() - 1) + 0.5);
  const int j = static_cast<int>(b * (grid.ny() - 1) + 0.5);
  return {i * grid.spacing_m(), j * grid.spacing_m()};
}

}  // namespace

FreePlateGreen::FreePlateGreen(const fp::PlateGrid& grid, std::span<const int> tabulated_nodes) {
  // A wide interior triangle: far from collinear, and no point of the plate is far from it.
  const std::array<fp::PlanePoint, 3> anchor_points{
      node_near(grid, 0.2, 0.2), node_near(grid, 0.8, 0.2), node_near(grid, 0.5, 0.8)};
  statics_ = std::make_unique<fp::PlateStatics>(grid, anchor_points);
  for (int k = 0; k < 3; ++k) anchors_[k] = statics_->support_nodes()[k];
  const int n = grid.node_count();
  rigid_modes_.resize(n, 3);
  for (int node = 0; node < n; ++node) {
    rigid_modes_(node, 0) = 1.0;
    rigid_modes_(node, 1) = grid.x_m(node);
    rigid_modes_(node, 2) = grid.y_m(node);
  }
  column_of_.assign(n, -1);
  std::vector<int> nodes;
  for (const int node : tabulated_nodes) {
    if (node < 0 || node >= n) {
      throw std::invalid_argument("FreePlateGreen: node " + std::to_string(node) +
                                  " is not on the grid");
    }
    if (column_of_[node] >= 0) continue;
    column_of_[node] = static_cast<int>(nodes.size());
    nodes.push_back(node);
  }
  columns_.resize(n, static_cast<Eigen::Index>(nodes.size()));
  // Blocks of unit loads: one multi-column solve each, bounded temporaries.
  constexpr int kBlock = 128;
  for (std::size_t first = 0; first < nodes.size(); first += kBlock) {
    const int cols = static_cast<int>(std::min<std::size_t>(kBlock, nodes.size() - first));
    Eigen::MatrixXd load = Eigen::MatrixXd::Zero(n, cols);
    for (int c = 0; c < cols; ++c) load(nodes[first + c], c) = 1.0;
    columns_.middleCols(static_cast<Eigen::Index>(first), cols) = statics_->solve_deflections(load);
  }
}

Eigen::VectorXd FreePlateGreen::apply(const Eigen::VectorXd& nodal_force_n) const {
  if (nodal_force_n.size() != node_count()) {
    throw std::invalid_argument("FreePlateGreen::apply: force vector size != node count");
  }
  return statics_->solve_deflections(nodal_force_n);
}

Eigen::Map<const Eigen::VectorXd> FreePlateGreen::column(int node) const {
  if (node < 0 || node >= node_count() || column_of_[node] < 0) {
    throw std::out_of_range("FreePlateGreen: node " + std::to_string(node) + " is not tabulated");
  }
  return {columns_.col(column_of_[node]).data(), columns_.rows()};
}

}  // namespace maglev::core::layout
