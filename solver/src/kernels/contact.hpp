// Contact between separated faces (free boundary edges and faces of broken joints) that did not start
// out touching: node-to-edge penalty in the normal direction, Coulomb friction by an explicit stick
// predictor capped at mu |f_n|. Candidate pairs come from a uniform grid (contact_search.cpp), rebuilt
// when a node has moved more than half the skin; faces that start coincident (the two faces of a joint,
// neighbours at a shared vertex) are left to the joint's own contact (joints.hpp).
#pragma once
#include <cmath>

#include "backend/array.hpp"

namespace hfdem::contact {

/// Candidate pairs: node (corner slot), edge (two corner slots, counter-clockwise in their triangle).
struct PairView {
  idx count = 0;
  Span<const idx> node, e0, e1;
  Span<real> force;  // 6 per pair: node, e0, e1 (x, y each)
};

struct Params {
  real stiffness = 0;  // normal penalty per unit thickness [N/m per m]: joint_penalty * E / 2
  real tan_phi = 0;    // friction coefficient
};

/// Force on the node from one edge: penalty on the penetration g < 0 (normal outward of the edge), with
/// Coulomb friction that at most stops the relative tangential motion within one step (m_red / dt).
HFDEM_HD inline void node_edge(const real p[2], const real a[2], const real b[2], const real vp[2], const real va[2],
                               const real vb[2], real m_red, real dt, const Params& c, real f[2], real& s) {
  f[0] = f[1] = 0;
  const real dx = b[0] - a[0], dy = b[1] - a[1];
  const real len2 = dx * dx + dy * dy;
  s = ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2;
  if (!(s >= 0 && s <= 1)) return;
  const real len = sqrt(len2);
  const real nx = dy / len, ny = -dx / len;  // outward normal of the edge's triangle
  const real g = (p[0] - a[0]) * nx + (p[1] - a[1]) * ny;
  if (!(g < 0 && g > -0.5 * len)) return;
  const real fn = -c.stiffness * g;  // > 0, pushes the node out along n
  const real tx = -ny, ty = nx;
  const real vrel = (vp[0] - ((1 - s) * va[0] + s * vb[0])) * tx + (vp[1] - ((1 - s) * va[1] + s * vb[1])) * ty;
  real ft = -m_red * vrel / dt;
  const real cap = c.tan_phi * fn;
  if (ft > cap) ft = cap;
  if (ft < -cap) ft = -cap;
  f[0] = fn * nx + ft * tx;
  f[1] = fn * ny + ft * ty;
}

/// Forces of every candidate pair into its 6 slots (the triangle kernel gathers them). With `work` (1 per
/// pair), adds the step's work of the pair's forces at the step's start velocities (penalty and friction).
template <class B>
void forces(B, PairView pv, Span<const real> x, Span<const real> y, Span<const real> vx, Span<const real> vy,
            Span<const real> corner_mass, Params c, real dt, Span<real> work = {}) {
  forall(B{}, pv.count, HFDEM_LAMBDA(idx k) {
    const idx n = pv.node[k], a = pv.e0[k], b = pv.e1[k];
    const real p[2] = {x[n], y[n]}, pa[2] = {x[a], y[a]}, pb[2] = {x[b], y[b]};
    const real vp[2] = {vx[n], vy[n]}, va[2] = {vx[a], vy[a]}, vb[2] = {vx[b], vy[b]};
    const real mn = corner_mass[n / 3], me = corner_mass[a / 3];
    real f[2], s;
    node_edge(p, pa, pb, vp, va, vb, mn * me / (mn + me), dt, c, f, s);
    pv.force[6 * k] = f[0];
    pv.force[6 * k + 1] = f[1];
    pv.force[6 * k + 2] = -(1 - s) * f[0];
    pv.force[6 * k + 3] = -(1 - s) * f[1];
    pv.force[6 * k + 4] = -s * f[0];
    pv.force[6 * k + 5] = -s * f[1];
    if (f[0] == 0 && f[1] == 0) {
      for (int i = 2; i < 6; ++i) pv.force[6 * k + i] = 0;
    } else if (work.size > 0) {
      work[k] -= dt * (f[0] * (vp[0] - (1 - s) * va[0] - s * vb[0]) + f[1] * (vp[1] - (1 - s) * va[1] - s * vb[1]));
    }
  });
}

}  // namespace hfdem::contact
