#include "core/flexible_plate/plate_stiffness.h"

#include <vector>

namespace maglev::core::flexible_plate {

Eigen::SparseMatrix<double> assemble_plate_stiffness(const PlateGrid& grid) {
  using Triplet = Eigen::Triplet<double>;
  const int nx = grid.nx();
  const int ny = grid.ny();
  const int n = grid.node_count();
  const double s = grid.spacing_m();
  const double inv_s2 = 1.0 / (s * s);
  const double nu = grid.parameters().poisson_ratio;
  const Eigen::VectorXd& area = grid.nodal_area_m2();

  // Curvature operators (rows = quadrature points, cols = nodes); a node whose curvature needs a
  // ghost node gets an empty row and its energy is carried by the edge weights below.
  std::vector<Triplet> txx, tyy, txy;
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const int p = grid.node(i, j);
      if (i > 0 && i < nx - 1) {
        txx.emplace_back(p, grid.node(i - 1, j), inv_s2);
        txx.emplace_back(p, p, -2.0 * inv_s2);
        txx.emplace_back(p, grid.node(i + 1, j), inv_s2);
      }
      if (j > 0 && j < ny - 1) {
        tyy.emplace_back(p, grid.node(i, j - 1), inv_s2);
        tyy.emplace_back(p, p, -2.0 * inv_s2);
        tyy.emplace_back(p, grid.node(i, j + 1), inv_s2);
      }
    }
  }
  const int cells = (nx - 1) * (ny - 1);
  for (int j = 0; j + 1 < ny; ++j) {
    for (int i = 0; i + 1 < nx; ++i) {
      const int c = i + j * (nx - 1);
      txy.emplace_back(c, grid.node(i, j), inv_s2);
      txy.emplace_back(c, grid.node(i + 1, j), -inv_s2);
      txy.emplace_back(c, grid.node(i, j + 1), -inv_s2);
      txy.emplace_back(c, grid.node(i + 1, j + 1), inv_s2);
    }
  }
  Eigen::SparseMatrix<double> bxx(n, n), byy(n, n), bxy(cells, n);
  bxx.setFromTriplets(txx.begin(), txx.end());
  byy.setFromTriplets(tyy.begin(), tyy.end());
  bxy.setFromTriplets(txy.begin(), txy.end());

  // Quadrature weights of the energy density at each node (see the header).
  Eigen::VectorXd wxx(n), wyy(n), wcross(n);
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const int p = grid.node(i, j);
      const bool x_edge = (i == 0 || i == nx - 1);
      const bool y_edge = (j == 0 || j == ny - 1);
      const double a = area[p];
      wxx[p] = x_edge ? 0.0 : (y_edge ? (1.0 - nu * nu) * a : a);
      wyy[p] = y_edge ? 0.0 : (x_edge ? (1.0 - nu * nu) * a : a);
      wcross[p] = (x_edge || y_edge) ? 0.0 : nu * a;
    }
  }
  const Eigen::VectorXd wtwist = Eigen::VectorXd::Constant(cells, 2.0 * (1.0 - nu) * s * s);

  const Eigen::SparseMatrix<double> bxx_t = bxx.transpose();
  const Eigen::SparseMatrix<double> byy_t = byy.transpose();
  const Eigen::SparseMatrix<double> cross = bxx_t * wcross.asDiagonal() * byy;
  Eigen::SparseMatrix<double> k = bxx_t * wxx.asDiagonal() * bxx;
  k += byy_t * wyy.asDiagonal() * byy;
  k += cross;
  k += Eigen::SparseMatrix<double>(cross.transpose());
  k += Eigen::SparseMatrix<double>(bxy.transpose()) * wtwist.asDiagonal() * bxy;
  k *= grid.parameters().flexural_rigidity_n_m();
  k.prune(0.0);
  k.makeCompressed();
  return k;
}

}  // namespace maglev::core::flexible_plate
