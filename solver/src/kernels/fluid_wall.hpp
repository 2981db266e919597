// Implicit fluid walls (mechanics.fluid_wall = "implicit", docs/robustness.md "Closed walls holding fluid
// ring"). The fracture pressure p = K_w (F - V) / V (eq 3) pushes the walls (eq 23) with a stiffness the
// solid's step does not resolve. After the step's fracture flow (FluidWallModule), each node's pressure is
// set to the root of p V(p) = K_w (F - V(p)), F the fluid the flow left, V(p) its room from the openings at
// its own vertex (fracture_volume_nodal) after the walls take the change dp from the pressure the step
// applied: the corners tied by intact joints at a vertex (a fan) move as one body of
// their summed mass, so dp moves each fan by dt^2 / M sum (+-L/2 n) dp. Backward Euler for the fluid's
// spring; the fans' own springs are left alone.
#pragma once
#include <cmath>
#include <cstdint>

#include "backend/array.hpp"
#include "kernels/coupling.hpp"
#include "kernels/joints.hpp"
#include "kernels/mechanics.hpp"

namespace hfdem::fluid_wall {

constexpr int kMaxEnds = 12;  // wet joint ends per node taken (more: the node keeps its explicit pressure)

struct WallVertexView {
  joints::VertexView v;                 // corners and implicit ends per vertex
  Span<const idx> fend_begin, fend;     // the other ends that can hold fluid
  Span<const std::int8_t> fend_local;
};

/// The directions a boundary constraint holds at corner c: bit 1 x, bit 2 y.
HFDEM_HD inline std::int8_t held_directions(Span<const idx> bc, Span<const std::int8_t> fix, idx c) {
  const idx row = bc[c / 3];
  return row >= 0 ? fix[3 * row + c % 3] : std::int8_t(0);
}

/// Every corner its own fan (once: the corners of no vertex group keep it).
template <class B>
void single_fans(B, Span<const real> mass, Span<real> fan_mass, Span<idx> fan_root) {
  forall(B{}, fan_root.size, HFDEM_LAMBDA(idx c) {
    fan_root[c] = c;
    fan_mass[c] = mass[c / 3];
  });
}

/// Per vertex the corners joined by intact springs this step (union-find): fan_root the fan's first
/// corner, fan_mass its summed mass. Corners at larger fans than kMaxFan: root -1.
template <class B>
void fans(B, WallVertexView w, Span<const real> spring, Span<const real> mass, Span<real> fan_mass, Span<idx> fan_root) {
  const joints::VertexView v = w.v;
  forall(B{}, v.count, HFDEM_LAMBDA(idx i) {
    const idx c0 = v.corner_begin[i], n = v.corner_begin[i + 1] - c0;
    if (n > joints::kMaxFan) {
      for (idx p = 0; p < n; ++p) fan_root[v.corner[c0 + p]] = -1;
      return;
    }
    int parent[joints::kMaxFan];
    for (idx p = 0; p < n; ++p) parent[p] = static_cast<int>(p);
    auto find = [&](int a) {
      while (parent[a] != a) a = parent[a] = parent[parent[a]];
      return a;
    };
    for (idx q = v.end_begin[i]; q < v.end_begin[i + 1]; ++q)
      if (spring.size > 0 && spring[3 * v.end[q]] > 0) {
        const int a = find(v.end_local[2 * q]), b = find(v.end_local[2 * q + 1]);
        if (a != b) parent[a > b ? a : b] = a < b ? a : b;
      }
    real m[joints::kMaxFan];
    for (idx p = 0; p < n; ++p) m[p] = 0;
    for (idx p = 0; p < n; ++p) m[find(static_cast<int>(p))] += mass[v.corner[c0 + p] / 3];
    for (idx p = 0; p < n; ++p) {
      const int r = find(static_cast<int>(p));
      fan_root[v.corner[c0 + p]] = v.corner[c0 + r];
      fan_mass[v.corner[c0 + p]] = m[r];
    }
  });
}

struct NodeInput {
  coupling::FractureLink fl;
  Span<const real> length;         // per segment: L
  Span<const idx> seg_begin, seg;  // per node: its segments
  Span<const idx> end_node;        // 2 per joint: the fracture node at each end
  Span<const std::int8_t> fixed;   // per node: pressure held by a boundary condition
  Span<const real> fluid;          // per node: fluid held, F [m^2]
  Span<const real> pressure;       // per node: p^n, the pressure the step applied
  Span<const real> fan_mass;       // per corner
  Span<const idx> fan_root;        // per corner (-1: not moved)
  Span<const idx> bc;              // per triangle: boundary row or -1
  Span<const std::int8_t> fix;     // 3 per boundary row
};

/// The change dp per node that makes its pressure consistent with its room once the fans have moved.
template <class B>
void pressure_change(B, NodeInput in, Span<const real> x, Span<const real> y, real bulk_modulus, real dt,
                     Span<real> dp) {
  forall(B{}, dp.size, HFDEM_LAMBDA(idx c) {
    dp[c] = 0;
    if (in.fixed[c]) return;
    const coupling::FractureLink& fl = in.fl;
    real w[kMaxEnds], hl[kMaxEnds], a0[kMaxEnds], nx[kMaxEnds], ny[kMaxEnds], r[kMaxEnds];
    idx ra[kMaxEnds], rb[kMaxEnds];
    bool wet[kMaxEnds];
    int ne = 0;
    for (idx k = in.seg_begin[c]; k < in.seg_begin[c + 1]; ++k) {
      const idx g = in.seg[k];
      const idx j = fl.joint[g];
      if (!fl.conductive[g] || (fl.dormant[g] && fl.damage[j] < 1)) continue;
      const int i = in.end_node[2 * j] == c ? 0 : (in.end_node[2 * j + 1] == c ? 1 : -1);
      if (i < 0) continue;
      if (ne == kMaxEnds) return;  // a crowded junction: explicit
      const idx a0c = fl.corner[4 * g], a1c = fl.corner[4 * g + 1], b0c = fl.corner[4 * g + 2], b1c = fl.corner[4 * g + 3];
      real dx, dy, len = joints::midline(x, y, a0c, a1c, b0c, b1c, dx, dy);
      if (!(len > 0)) len = in.length[g];
      const idx ca = i == 0 ? a0c : a1c, cb = i == 0 ? b1c : b0c;
      nx[ne] = dy / len;
      ny[ne] = -dx / len;
      w[ne] = (x[cb] - x[ca]) * nx[ne] + (y[cb] - y[ca]) * ny[ne];
      hl[ne] = 0.5 * in.length[g];
      a0[ne] = fl.aperture0[g];
      ra[ne] = in.fan_root[ca];
      rb[ne] = in.fan_root[cb];
      wet[ne] = fl.damage[j] >= 1;  // eq 23 acts on broken joints only
      ++ne;
    }
    if (ne == 0) return;
    // Each fan's motion per unit dp: G = (1/M) sum over the wet ends it carries of (+-L/2 n), its fixed
    // directions zeroed; an end's opening per unit dp, r = dt^2 (G_b - G_a) . n.
    auto fan_g = [&](idx root, real& gx, real& gy) {
      gx = gy = 0;
      if (root < 0) return;
      for (int e = 0; e < ne; ++e) {
        if (!wet[e]) continue;
        if (rb[e] == root) gx += hl[e] * nx[e], gy += hl[e] * ny[e];
        if (ra[e] == root) gx -= hl[e] * nx[e], gy -= hl[e] * ny[e];
      }
      const real m = in.fan_mass[root];
      gx /= m;
      gy /= m;
      const std::int8_t f = held_directions(in.bc, in.fix, root);
      if (f & 1) gx = 0;
      if (f & 2) gy = 0;
    };
    for (int e = 0; e < ne; ++e) {
      real gax, gay, gbx, gby;
      fan_g(ra[e], gax, gay);
      fan_g(rb[e], gbx, gby);
      r[e] = dt * dt * ((gbx - gax) * nx[e] + (gby - gay) * ny[e]);
      if (!(r[e] > 0)) r[e] = 0;
    }
    const real p0 = in.pressure[c], F = in.fluid[c], K = bulk_modulus;
    auto room = [&](real p, real& dv) {
      real v = 0;
      dv = 0;
      for (int e = 0; e < ne; ++e) {
        const real o = w[e] + r[e] * (p - p0);
        v += hl[e] * coupling::room_aperture(a0[e], o);
        dv += hl[e] * r[e] * coupling::room_slope(a0[e], o);
      }
      return v;
    };
    real dv0;
    const real v0 = room(0, dv0);
    if (!(v0 > 0)) return;
    if (F <= v0) {  // dry even with no pressure on the walls: cavitated
      dp[c] = -p0;
      return;
    }
    // g(p) = p V(p) - K (F - V(p)) rises with p; its root lies in [0, K (F - V(0)) / V(0)]
    real lo = 0, hi = K * (F - v0) / v0, p = p0 > lo && p0 < hi ? p0 : 0.5 * (lo + hi);
    for (int it = 0; it < 80; ++it) {
      real dv;
      const real v = room(p, dv);
      const real gp = p * v - K * (F - v);
      if (gp > 0) hi = p;
      else lo = p;
      const real slope = v + (p + K) * dv;
      real next = slope > 0 ? p - gp / slope : 0.5 * (lo + hi);
      if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
      const bool done = fabs(next - p) <= 1e-13 * (p + K) || hi - lo <= 1e-13 * (hi + K);
      p = next;
      if (done) break;
    }
    dp[c] = p - p0;
  });
}

/// Per broken joint its wall normal and length (nx, ny, L) from the positions before `apply` moves any
/// fan; 0 where it is not broken. Taken once, so no vertex reads corners another moves.
template <class B>
void wall_normals(B, Span<const idx> corner4, Span<const real> damage, Span<const real> x, Span<const real> y,
                  Span<real> normal) {
  forall(B{}, damage.size, HFDEM_LAMBDA(idx j) {
    real dx = 0, dy = 0, len = 0;
    if (damage[j] >= 1)
      len = joints::midline(x, y, corner4[4 * j], corner4[4 * j + 1], corner4[4 * j + 2], corner4[4 * j + 3], dx, dy);
    if (!(len > 0)) len = dx = dy = 0;
    normal[3 * j] = len > 0 ? dy / len : 0;
    normal[3 * j + 1] = len > 0 ? -dx / len : 0;
    normal[3 * j + 2] = len;
  });
}

/// Per vertex: each fan takes the force dp L/2 n of the wet ends on its corners (n, L from wall_normals)
/// and moves as one body, dv = dt f / M, dx = dt dv, in its free directions.
template <class B>
void apply(B, WallVertexView w, Span<const real> normal, Span<const real> damage, Span<const idx> end_node,
           Span<const real> dp, Span<const idx> fan_root, Span<const real> fan_mass, Span<real> x, Span<real> y,
           Span<real> vx, Span<real> vy, Span<const idx> bc, Span<const std::int8_t> fix, real dt,
           Span<real> work = {}, Span<const real> rate = {}) {
  const joints::VertexView v = w.v;
  forall(B{}, v.count, HFDEM_LAMBDA(idx i) {
    const idx c0 = v.corner_begin[i], n = v.corner_begin[i + 1] - c0;
    if (n > joints::kMaxFan) return;
    real fx[joints::kMaxFan], fy[joints::kMaxFan];
    for (idx p = 0; p < n; ++p) fx[p] = fy[p] = 0;
    bool any = false;
    real wk = 0;  // the work of dp: as joints::forces takes p^n's, so the two sum to p^(n+1)'s
    auto local_root = [&](int l) {
      const idx root = fan_root[v.corner[c0 + l]];
      for (idx p = 0; p < n; ++p)
        if (v.corner[c0 + p] == root) return static_cast<int>(p);
      return l;
    };
    auto take = [&](idx code, int la, int lb) {
      const idx j = code / 2;
      const idx fn = end_node[code];
      if (fn < 0 || damage[j] < 1 || dp[fn] == 0) return;
      const real nx = normal[3 * j], ny = normal[3 * j + 1], len = normal[3 * j + 2];
      if (!(len > 0)) return;
      const real f = dp[fn] * 0.5 * len;
      const int ra = local_root(la), rb = local_root(lb);
      fx[ra] -= f * nx, fy[ra] -= f * ny;
      fx[rb] += f * nx, fy[rb] += f * ny;
      if (rate.size > 0) {  // on the end's opening rate at the step's start, less its constrained part
        auto held = [&](idx c) {  // the velocity a constraint holds, along n (now: exact for a constant one)
          const std::int8_t fc = held_directions(bc, fix, c);
          return ((fc & 1) ? vx[c] * nx : 0.0) + ((fc & 2) ? vy[c] * ny : 0.0);
        };
        wk += dt * f * (rate[code] - held(v.corner[c0 + lb]) + held(v.corner[c0 + la]));
      }
      any = true;
    };
    for (idx q = v.end_begin[i]; q < v.end_begin[i + 1]; ++q) take(v.end[q], v.end_local[2 * q], v.end_local[2 * q + 1]);
    if (w.fend_begin.size > 0)
      for (idx q = w.fend_begin[i]; q < w.fend_begin[i + 1]; ++q)
        take(w.fend[q], w.fend_local[2 * q], w.fend_local[2 * q + 1]);
    if (!any) return;
    for (idx p = 0; p < n; ++p) {
      const idx c = v.corner[c0 + p];
      const int r = local_root(static_cast<int>(p));
      const real m = fan_mass[c];
      const std::int8_t f = held_directions(bc, fix, c);
      if (!(f & 1)) {
        vx[c] += dt * fx[r] / m;
        x[c] += dt * dt * fx[r] / m;
      }
      if (!(f & 2)) {
        vy[c] += dt * fy[r] / m;
        y[c] += dt * dt * fy[r] / m;
      }
    }
    if (work.size > 0) work[i] += wk;
  });
}

}  // namespace hfdem::fluid_wall
