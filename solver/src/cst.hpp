// Host-side element matrix of the plane-strain constant-strain triangle (set-up and static checks).
#pragma once
#include <Eigen/Core>

#include "backend/array.hpp"

namespace hfdem {
/// Small-strain stiffness of one CST (corners counter-clockwise; dofs x0, y0, x1, y1, x2, y2) with the
/// Lame constants lam and G, per unit thickness.
Eigen::Matrix<real, 6, 6> cst_stiffness(const real x[3], const real y[3], real lam, real G);
}  // namespace hfdem
