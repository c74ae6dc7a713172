#pragma once

#include <Eigen/Sparse>

#include "core/flexible_plate/plate_grid.h"

namespace maglev::core::flexible_plate {

/// Stiffness operator K of the free Kirchhoff plate on the grid: nodal force f = K·w [N] for
/// nodal deflection w [m], so that K·w ≈ D∇⁴w·A_n in the interior (A_n the lumped nodal area).
///
/// K is derived from the discretised bending energy rather than from the strong form, which is
/// what makes it symmetric and positive semi-definite (the strong-form ghost-node stencil with free
/// edges is not symmetric). U = D/2·Σ_n A_n·e_n + D/2·Σ_cells s²·2(1 − ν)·κxy², with centred
/// curvatures κxx, κyy at the nodes and the twist κxy at cell centres (no ghost node needed), and
/// e_n = κxx² + κyy² + 2ν·κxx·κyy at interior nodes. On an edge the normal curvature needs a ghost
/// node; the free-edge condition M_n = 0 fixes it at κnn = −ν·κtt, which is also the value that
/// minimises the energy, so e_n = (1 − ν²)·κtt² there, and e_n = 0 at corners (both ghosts free).
/// The shear condition V_n = 0 and the corner force 2D(1 − ν)·w_xy (i.e. corner w_xy = 0 loading)
/// are then the natural conditions of the energy and need no equations of their own. In the
/// interior K/A_n is the standard 13-point biharmonic stencil times D. Linear fields have zero
/// curvature everywhere, so span{1, x, y} is the null space (exactly three: the twist kills xy).
Eigen::SparseMatrix<double> assemble_plate_stiffness(const PlateGrid& grid);

}  // namespace maglev::core::flexible_plate
