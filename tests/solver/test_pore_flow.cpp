// Pointwise pore-flow functions (eq 7-12) on single triangles.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "kernels/pore_flow.hpp"

using namespace hfdem;
using namespace hfdem::pore_flow;

namespace {
struct Tri {
  real x[3], y[3];
};
Tri random_triangle(std::mt19937& g) {
  std::uniform_real_distribution<real> u(-3, 3);
  while (true) {
    Tri t{{u(g), u(g), u(g)}, {u(g), u(g), u(g)}};
    const real a2 = (t.x[1] - t.x[0]) * (t.y[2] - t.y[0]) - (t.x[2] - t.x[0]) * (t.y[1] - t.y[0]);
    if (std::fabs(a2) < 0.05) continue;
    if (a2 < 0) {
      std::swap(t.x[1], t.x[2]);
      std::swap(t.y[1], t.y[2]);
    }
    return t;
  }
}
}  // namespace

TEST(PoreFlowUnit, Eq7GradientExactForLinearHeadOnAnyTriangle) {
  std::mt19937 g(7);
  std::uniform_real_distribution<real> u(-100, 100);
  for (int trial = 0; trial < 200; ++trial) {
    const Tri t = random_triangle(g);
    const real a = u(g), bx = u(g), by = u(g);
    real psi[3];
    for (int m = 0; m < 3; ++m) psi[m] = a + bx * t.x[m] + by * t.y[m];
    real gx, gy;
    edge_gradient(t.x, t.y, psi, gx, gy);
    EXPECT_NEAR(gx, bx, 1e-9 * (1 + std::fabs(bx) + std::fabs(a)));
    EXPECT_NEAR(gy, by, 1e-9 * (1 + std::fabs(by) + std::fabs(a)));
  }
}

TEST(PoreFlowUnit, Eq9InflowsSumToZeroAndMatchLinearFem) {
  std::mt19937 g(11);
  std::uniform_real_distribution<real> u(-10, 10);
  for (int trial = 0; trial < 100; ++trial) {
    const Tri t = random_triangle(g);
    real psi[3] = {u(g), u(g), u(g)}, q[3];
    const real mob = 1e-9;
    triangle_inflow(t.x, t.y, psi, mob, q);
    EXPECT_NEAR(q[0] + q[1] + q[2], 0.0, 1e-12 * (std::fabs(q[0]) + std::fabs(q[1]) + std::fabs(q[2])));
    // Linear FEM: Q_i = -sum_j K_ij psi_j with K_ij = mob (nL_i . nL_j) / (4 A).
    const real area = 0.5 * ((t.x[1] - t.x[0]) * (t.y[2] - t.y[0]) - (t.x[2] - t.x[0]) * (t.y[1] - t.y[0]));
    for (int i = 0; i < 3; ++i) {
      real fem = 0;
      for (int j = 0; j < 3; ++j) {
        const int ia = (i + 1) % 3, ib = (i + 2) % 3, ja = (j + 1) % 3, jb = (j + 2) % 3;
        const real nxi = t.y[ib] - t.y[ia], nyi = -(t.x[ib] - t.x[ia]);
        const real nxj = t.y[jb] - t.y[ja], nyj = -(t.x[jb] - t.x[ja]);
        fem -= mob * (nxi * nxj + nyi * nyj) / (4 * area) * psi[j];
      }
      EXPECT_NEAR(q[i], fem, 1e-12 * (std::fabs(fem) + 1e-9));
    }
  }
}

TEST(PoreFlowUnit, FlowGoesDownTheGradient) {
  // Right triangle, pressure high at x = 0: the corner at x = 1 receives fluid.
  const real x[3] = {0, 1, 0}, y[3] = {0, 0, 1};
  const real psi[3] = {1000, 0, 1000};
  real q[3];
  triangle_inflow(x, y, psi, 1e-9, q);
  EXPECT_GT(q[1], 0);
  EXPECT_LT(q[0] + q[2], 0);
  // Hand value: grad = (-1000, 0), q = (1e-6, 0); edge opposite corner 1 is x = 0 of length 1, normal (-1, 0).
  EXPECT_NEAR(q[1], 0.5e-6, 1e-18);
}

TEST(PoreFlowUnit, RowAbsIsTwiceDiagonalForNonObtuseTriangle) {
  const real x[3] = {0, 1, 0}, y[3] = {0, 0, 1}, mob = 2.0;
  real r[3];
  triangle_row_abs(x, y, mob, r);
  // K_00 = mob (|n0|^2 ... ): right angle at corner 0 -> K = mob/2 [[2,-1,-1],[-1,1,0],[-1,0,1]].
  EXPECT_NEAR(r[0], mob * 2.0, 1e-12);
  EXPECT_NEAR(r[1], mob * 1.0, 1e-12);
  EXPECT_NEAR(r[2], mob * 1.0, 1e-12);
}

TEST(PoreFlowUnit, Eq11UpdateAndBiotModulus) {
  EXPECT_DOUBLE_EQ(updated_pressure(10.0, 4e9, 1e-6, 0.5, 1e-3), 10.0 + 4e9 * 1e-6 / 0.5 * 1e-3);
  EXPECT_DOUBLE_EQ(biot_modulus(2.2e9, 0.2, 1.0, 1e10), 2.2e9 / 0.2);
  const real kw = 2.2e9, n = 0.2, a = 0.8, k = 1e10;
  EXPECT_DOUBLE_EQ(biot_modulus(kw, n, a, k), kw / (n + (a - n) * (1 - a) * kw / k));
  EXPECT_LT(biot_modulus(kw, n, a, k), kw / n);
}

TEST(PoreFlowUnit, FiniteCheck) {
  EXPECT_TRUE(is_finite(1.0));
  EXPECT_FALSE(is_finite(std::nan("")));
  EXPECT_FALSE(is_finite(INFINITY));
  EXPECT_FALSE(is_finite(-INFINITY));
}
