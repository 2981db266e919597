// Pore seepage on triangles with split pore nodes (eq 4-12): head gradient, nodal flux, explicit update.
#pragma once
#include <cmath>

#include "backend/array.hpp"
#include "kernels/checks.hpp"

namespace hfdem::pore_flow {

constexpr real kGravity = 9.81;

/// Triangle corners (slot 3e+m), their pore nodes and the matrix mobility k/mu [m^2/(Pa s)].
struct TriangleView {
  idx count = 0;
  Span<const real> x, y;         // 3 per triangle, counter-clockwise
  Span<const idx> pore_node;     // 3 per triangle
  Span<const real> mobility;     // 1 per triangle
};

/// Pore nodes: pressure, tributary volume, Biot modulus, boundary data; `corner` gathers the slots.
struct PoreView {
  idx count = 0;
  Span<real> pressure;
  Span<const real> volume;        // m^3 per unit thickness
  Span<const real> biot_modulus;  // M [Pa]
  Span<const real> inflow;        // boundary inflow [m^2/s], into the node
  Span<const std::int8_t> fixed;  // 1: Dirichlet
  Span<const real> fixed_value;
  Span<const idx> corner_begin, corner;  // CSR pore node -> corner slots
  Span<const idx> ex_begin, ex_slot;     // CSR pore node -> exchange slots 4g+j (empty without fracture_flow)
};

/// Head gradient of a linear field from edge averages (eq 7), in pressure units: grad psi [Pa/m].
/// Edge m runs from corner m to m+1; eps = [[0, 1], [-1, 0]].
HFDEM_HD inline void edge_gradient(const real x[3], const real y[3], const real psi[3], real& gx, real& gy) {
  const real area2 = (x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0]);
  real sx = 0, sy = 0;
  for (int m = 0; m < 3; ++m) {
    const int n = (m + 1) % 3;
    const real avg = 0.5 * (psi[m] + psi[n]);
    sx += avg * (y[n] - y[m]);   // eq 7: eps_xj dx_j = dy
    sy -= avg * (x[n] - x[m]);   //        eps_yj dx_j = -dx
  }
  gx = 2 * sx / area2;
  gy = 2 * sy / area2;
}

/// Flow into each corner of one triangle [m^2/s] (eq 8-9): Q_i = -q.n_i L_i / 2, q = -mobility grad psi.
HFDEM_HD inline void triangle_inflow(const real x[3], const real y[3], const real psi[3], real mobility, real q_in[3]) {
  real gx, gy;
  edge_gradient(x, y, psi, gx, gy);
  const real qx = -mobility * gx, qy = -mobility * gy;  // eq 8
  for (int i = 0; i < 3; ++i) {
    const int a = (i + 1) % 3, b = (i + 2) % 3;  // edge opposite corner i
    const real nlx = y[b] - y[a], nly = -(x[b] - x[a]);  // outward normal times length
    q_in[i] = -0.5 * (qx * nlx + qy * nly);  // eq 9
  }
}

/// Row sums |K_ij| of the triangle's conductance matrix at each corner [m^2/(s Pa)] (for eq 12).
HFDEM_HD inline void triangle_row_abs(const real x[3], const real y[3], real mobility, real r[3]) {
  const real area2 = (x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0]);
  real nx[3], ny[3];
  for (int i = 0; i < 3; ++i) {
    const int a = (i + 1) % 3, b = (i + 2) % 3;
    nx[i] = y[b] - y[a];
    ny[i] = -(x[b] - x[a]);
  }
  for (int i = 0; i < 3; ++i) {
    r[i] = 0;
    for (int j = 0; j < 3; ++j) r[i] += fabs(mobility * (nx[i] * nx[j] + ny[i] * ny[j]) / (2 * area2));
  }
}

/// Pressure update of one node (eq 11; the mechanical term enters with coupling).
HFDEM_HD inline real updated_pressure(real p, real biot_modulus, real inflow, real volume, real dt) {
  return p + biot_modulus * inflow / volume * dt;  // eq 11
}

/// Biot modulus (eq 11): K_w / n when alpha = 1, else K_w / (n + (alpha - n)(1 - alpha) K_w / K).
HFDEM_HD inline real biot_modulus(real fluid_bulk, real porosity, real alpha, real drained_bulk) {
  if (alpha == 1) return fluid_bulk / porosity;
  return fluid_bulk / (porosity + (alpha - porosity) * (1 - alpha) * fluid_bulk / drained_bulk);
}

/// Per-triangle corner inflows into `q_corner` (slot 3e+m); psi = p + rho g y (eq 5).
template <class B>
void compute_inflow(B b, TriangleView t, Span<const real> p, Span<real> q_corner, real rho_g) {
  forall(b, t.count, HFDEM_LAMBDA(idx e) {
    real x[3], y[3], psi[3], q[3];
    for (int m = 0; m < 3; ++m) {
      x[m] = t.x[3 * e + m];
      y[m] = t.y[3 * e + m];
      psi[m] = p[t.pore_node[3 * e + m]] + rho_g * y[m];
    }
    triangle_inflow(x, y, psi, t.mobility[e], q);
    for (int m = 0; m < 3; ++m) q_corner[3 * e + m] = q[m];
  });
}

/// Gathers corner inflows (eq 10) and fracture exchange (eq 16, `ex` may be empty) per node in CSR
/// order and advances free nodes by dt (eq 11, 16), or by `scale * dt_node[k]` when `dt_node` is given
/// (local pseudo-time steps of the explicit steady route).
template <class B>
void update_pressure(B b, PoreView n, Span<const real> q_corner, Span<const real> ex, real dt,
                     Span<const real> dt_node = {}) {
  const bool with_ex = ex.size > 0, local = dt_node.size > 0;
  forall(b, n.count, HFDEM_LAMBDA(idx k) {
    if (n.fixed[k]) {
      n.pressure[k] = n.fixed_value[k];
      return;
    }
    if (local && !(dt_node[k] < 1e299)) return;  // uncoupled: no pseudo-time step of its own
    real q = n.inflow[k];
    for (idx s = n.corner_begin[k]; s < n.corner_begin[k + 1]; ++s) q += q_corner[n.corner[s]];  // eq 10
    if (with_ex)
      for (idx s = n.ex_begin[k]; s < n.ex_begin[k + 1]; ++s) q += ex[n.ex_slot[s]];  // eq 16
    n.pressure[k] = updated_pressure(n.pressure[k], n.biot_modulus[k], q, n.volume[k], local ? dt * dt_node[k] : dt);
  });
}

/// Pore nodes that act as one (eq 20: the two sides of an intact fracture path): each group takes the
/// volume-weighted mean of its members' updated pressures, which is the update of the merged node.
template <class B>
void equalize_groups(B b, PoreView n, Span<const idx> group_begin, Span<const idx> group_node) {
  if (group_begin.size < 2) return;
  forall(b, group_begin.size - 1, HFDEM_LAMBDA(idx g) {
    real w = 0, wp = 0;
    idx fixed = -1;  // a fixed member gives the group its value
    for (idx s = group_begin[g]; s < group_begin[g + 1]; ++s) {
      const idx k = group_node[s];
      const real c = n.volume[k] / n.biot_modulus[k];
      w += c;
      wp += c * n.pressure[k];
      if (n.fixed[k]) fixed = k;
    }
    const real p = fixed >= 0 ? n.fixed_value[fixed] : wp / w;
    for (idx s = group_begin[g]; s < group_begin[g + 1]; ++s) n.pressure[group_node[s]] = p;
  });
}

/// Per-node stable step (eq 12, Gershgorin form) into `dt_node`: 2 V / (M sum_j |K_kj|), the exchange
/// with fractures adding 2 h L / 2 per exchange slot (`seg_exchange` = h L / 2 per segment, may be empty);
/// 1e300 for fixed or uncoupled nodes.
template <class B>
void node_critical_dt(B b, TriangleView t, PoreView n, Span<real> corner_scratch, Span<const real> seg_exchange,
                      Span<real> dt_node) {
  const bool with_ex = seg_exchange.size > 0;
  forall(b, t.count, HFDEM_LAMBDA(idx e) {
    real x[3], y[3], r[3];
    for (int m = 0; m < 3; ++m) {
      x[m] = t.x[3 * e + m];
      y[m] = t.y[3 * e + m];
    }
    triangle_row_abs(x, y, t.mobility[e], r);
    for (int m = 0; m < 3; ++m) corner_scratch[3 * e + m] = r[m];
  });
  Span<const real> rs = corner_scratch;
  forall(b, n.count, HFDEM_LAMBDA(idx k) {
    real s = 0;
    for (idx c = n.corner_begin[k]; c < n.corner_begin[k + 1]; ++c) s += rs[n.corner[c]];
    if (with_ex)
      for (idx c = n.ex_begin[k]; c < n.ex_begin[k + 1]; ++c) s += 2 * seg_exchange[n.ex_slot[c] / 4];
    dt_node[k] = (!n.fixed[k] && s > 0) ? 2 * n.volume[k] / (n.biot_modulus[k] * s) : 1e300;
  });
}

/// Smallest step the fracture exchange alone allows, V / (M sum 2 h L / 2) over the pore nodes (1e300 without).
template <class B>
real exchange_critical_dt(B b, PoreView n, Span<const real> seg_exchange, Span<real> dt_node) {
  if (seg_exchange.size == 0) return 1e300;
  forall(b, n.count, HFDEM_LAMBDA(idx k) {
    real s = 0;
    for (idx c = n.ex_begin[k]; c < n.ex_begin[k + 1]; ++c) s += 2 * seg_exchange[n.ex_slot[c] / 4];
    dt_node[k] = (!n.fixed[k] && s > 0) ? 2 * n.volume[k] / (n.biot_modulus[k] * s) : 1e300;
  });
  Span<const real> d = dt_node;
  return reduce_min(b, n.count, 1e300, HFDEM_LAMBDA(idx k) { return d[k]; });
}

/// Critical step of the module: the smallest per-node step (eq 12).
template <class B>
real critical_dt(B b, TriangleView t, PoreView n, Span<real> corner_scratch, Span<const real> seg_exchange,
                 Span<real> dt_node) {
  node_critical_dt(b, t, n, corner_scratch, seg_exchange, dt_node);
  Span<const real> d = dt_node;
  return reduce_min(b, n.count, 1e300, HFDEM_LAMBDA(idx k) { return d[k]; });
}

/// Fluid stored in the pores, sum V p / M [m^2 per unit thickness, times Pa/Pa].
template <class B>
real stored_fluid(B b, PoreView n) {
  return reduce_sum(b, n.count, HFDEM_LAMBDA(idx k) { return n.volume[k] * n.pressure[k] / n.biot_modulus[k]; });
}

}  // namespace hfdem::pore_flow

namespace hfdem::pore_flow {

/// Largest |p - check| / scale over nodes, each divided by its own elapsed pseudo-time
/// `span * dt_node[k]` (the steady criterion of local steps); copies p into check.
template <class B>
real max_relative_change(B b, PoreView n, Span<real> check, real scale, Span<const real> dt_node, real span) {
  const real r = reduce_max(b, n.count, 0.0, HFDEM_LAMBDA(idx k) {
    const real d = fabs(n.pressure[k] - check[k]) / scale;
    return dt_node[k] < 1e299 ? d / (span * dt_node[k]) : 0.0;
  });
  forall(b, n.count, HFDEM_LAMBDA(idx k) { check[k] = n.pressure[k]; });
  return r;
}


}  // namespace hfdem::pore_flow
