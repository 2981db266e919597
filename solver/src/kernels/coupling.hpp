// Hydro-mechanical coupling of pore flow and the solid (eq 25-26, 11): Biot effective stress, the pore
// pressure acting on the triangles as -alpha p I in their total stress (mechanics.hpp), and the
// triangles' volume change entering the pore-node balance as -alpha dV / dt (the Delta V_mech of eq 11).
#pragma once
#include <cmath>

#include "backend/array.hpp"
#include "kernels/joints.hpp"
#include "kernels/mechanics.hpp"

namespace hfdem::coupling {

/// Current area of triangle e from its corner positions.
HFDEM_HD inline real area(Span<const real> x, Span<const real> y, idx e) {
  return 0.5 * ((x[3 * e + 1] - x[3 * e]) * (y[3 * e + 2] - y[3 * e]) -
                (x[3 * e + 2] - x[3 * e]) * (y[3 * e + 1] - y[3 * e]));
}

/// Current area of every triangle into `area_prev` (the reference of the next step's volume change).
template <class B>
void current_areas(B, Span<const real> x, Span<const real> y, Span<real> area_prev) {
  forall(B{}, area_prev.size, HFDEM_LAMBDA(idx e) { area_prev[e] = area(x, y, e); });
}

/// Volume change of every triangle over the step just taken, shared by its three corners as an outflow
/// alpha dA / (3 dt) from their pore nodes (eq 11); `area_prev` is updated to the current area and
/// `rate` keeps the outflow per corner for the pore substeps.
template <class B>
void volume_change(B, Span<const real> x, Span<const real> y, Span<real> area_prev, real alpha, real dt,
                   Span<real> q_corner, Span<real> rate) {
  forall(B{}, area_prev.size, HFDEM_LAMBDA(idx e) {
    const real a = area(x, y, e);
    const real q = alpha * (a - area_prev[e]) / (3 * dt);
    area_prev[e] = a;
    rate[e] = q;
    for (int m = 0; m < 3; ++m) q_corner[3 * e + m] -= q;
  });
}

/// The step's volume-change outflow again, for a later pore substep (its corner inflows recomputed).
template <class B>
void add_volume_change(B, Span<const real> rate, Span<real> q_corner) {
  forall(B{}, rate.size, HFDEM_LAMBDA(idx e) {
    for (int m = 0; m < 3; ++m) q_corner[3 * e + m] -= rate[e];
  });
}

/// Stress-dependent matrix permeability (eq 27): the mobility of every triangle from its stress and mean
/// pore pressure, k/mu = (k0/mu) exp(-beta sigma'_m / H), with sigma'_m = -(sxx + syy + szz)/3 - p the
/// mean effective stress, compression positive, and the plane-strain szz = nu (sxx + syy)' - alpha p.
struct StressPermeability {
  Span<const real> mobility0;  // k0 / mu per triangle
  real beta = 0, modulus = 1, nu = 0;
};

HFDEM_HD inline real stress_factor(real sxx, real syy, real p, real alpha, real nu, real beta, real modulus) {
  const real szz = nu * (sxx + syy + 2 * alpha * p) - alpha * p;  // total; effective szz' = nu (sxx' + syy')
  const real mean_eff = -(sxx + syy + szz) / 3 - p;                 // eq 27: sigma_ii / 3 - p
  return exp(-beta * mean_eff / modulus);
}

template <class B>
void stress_mobility(B, mechanics::TriangleView t, mechanics::Material mat, mechanics::PoreLoad pl,
                     StressPermeability sp, Span<real> mobility) {
  forall(B{}, t.count, HFDEM_LAMBDA(idx e) {
    real s[3];
    mechanics::total_stress(t, mat, pl, e, s);
    const real p = (pl.pressure[pl.tri_pore[3 * e]] + pl.pressure[pl.tri_pore[3 * e + 1]] +
                    pl.pressure[pl.tri_pore[3 * e + 2]]) / 3;
    const mechanics::Material& me = mechanics::material_of(t, mat, e);  // rock zones: its own nu
    const real nu = t.zone_of.size > 0 ? 0.5 * (1 - me.dev / me.vol) : sp.nu;
    mobility[e] = sp.mobility0[e] * stress_factor(s[0], s[1], p, pl.alpha, nu, sp.beta, sp.modulus);
  });
}

/// Fracture segments coupled to the joints they lie on: the joint's four corners, the initial (residual)
/// aperture, and the tangential permeability k_f (<= 0: cubic law).
struct FractureLink {
  Span<const idx> corner;        // 4 per segment: side 0 node 0, node 1, side 1 node 0, node 1
  Span<const real> aperture0;    // residual aperture [m]
  Span<const real> permeability; // k_f [m^2], <= 0: a^3/12 (cubic law)
  Span<const std::int8_t> conductive;
  Span<const idx> joint;              // the joint each segment lies on
  Span<const std::int8_t> dormant;    // 1: on a fracture path, carries nothing until its joint breaks
  Span<const real> damage;            // per joint
  real viscosity = 1e-3;
  Span<const real> exchange0;         // with pore flow: the segments' exchange h L / 2, else empty
  Span<const std::int8_t> end0;       // mechanics.fluid_wall: the joint end at each segment's node 0, else empty
};

/// mechanics.fluid_wall = "implicit": the room's aperture at one end, a0 + w open, a0 exp(w / a0) closed past
/// the loaded state (the room keeps responding to closure; docs/robustness.md), and its slope.
HFDEM_HD inline real room_aperture(real a0, real w) { return w >= 0 ? a0 + w : a0 * exp(w / a0); }
HFDEM_HD inline real room_slope(real a0, real w) { return w >= 0 ? 1.0 : exp(w / a0); }

/// Hydraulic aperture of every segment from the normal opening of its joint (mean of the two ends),
/// a = a_0 + max(0, opening), and its transmissivity a^3/(12 mu) or k_f a / mu (eq 2).
template <class B>
void fracture_aperture(B, FractureLink fl, Span<const real> x, Span<const real> y, Span<real> aperture,
                       Span<real> transmissivity, Span<real> exchange = {}, Span<real> open_end = {}) {
  const bool with_ex = fl.exchange0.size > 0;
  forall(B{}, aperture.size, HFDEM_LAMBDA(idx g) {
    const idx a0 = fl.corner[4 * g], a1 = fl.corner[4 * g + 1], b0 = fl.corner[4 * g + 2], b1 = fl.corner[4 * g + 3];
    real dx, dy;
    const real len = joints::midline(x, y, a0, a1, b0, b1, dx, dy);
    const real nx = dy / len, ny = -dx / len;
    const real open = 0.5 * ((x[b1] - x[a0]) * nx + (y[b1] - y[a0]) * ny + (x[b0] - x[a1]) * nx + (y[b0] - y[a1]) * ny);
    if (open_end.size > 0) {  // per segment node: the opening of the joint end there
      const real w0 = (x[b1] - x[a0]) * nx + (y[b1] - y[a0]) * ny, w1 = (x[b0] - x[a1]) * nx + (y[b0] - y[a1]) * ny;
      open_end[2 * g] = fl.end0[g] == 0 ? w0 : w1;
      open_end[2 * g + 1] = fl.end0[g] == 0 ? w1 : w0;
    }
    if (fl.dormant[g] && fl.damage[fl.joint[g]] < 1) {  // growth: joins the network (eq 19) once broken
      aperture[g] = 0;
      transmissivity[g] = 0;
      if (with_ex) exchange[g] = 0;  // and exchanges with the faces' pore nodes from then on
      return;
    }
    if (with_ex) exchange[g] = fl.exchange0[g];
    const real a = fl.aperture0[g] + (open > 0 ? open : 0.0);
    aperture[g] = a;
    if (fl.conductive[g])
      transmissivity[g] = fl.permeability[g] > 0 ? fl.permeability[g] * a / fl.viscosity : a * a * a / (12 * fl.viscosity);
  });
}

/// mechanics.fluid_wall = "implicit": each node's room from the openings at its own vertex,
/// sum L / 2 room_aperture(a0, w at the node), over its active (a > 0) conductive segments.
template <class B>
void fracture_volume_nodal(B, Span<const idx> seg_begin, Span<const idx> seg, Span<const idx> node,
                           Span<const real> length, Span<const real> aperture, Span<const real> aperture0,
                           Span<const std::int8_t> conductive, Span<const real> open_end, Span<real> volume) {
  forall(B{}, volume.size, HFDEM_LAMBDA(idx c) {
    real v = 0;
    for (idx k = seg_begin[c]; k < seg_begin[c + 1]; ++k) {
      const idx g = seg[k];
      if (!conductive[g] || !(aperture[g] > 0)) continue;
      const real w = open_end[2 * g + (node[2 * g] == c ? 0 : 1)];
      v += 0.5 * length[g] * room_aperture(aperture0[g], w);
    }
    volume[c] = v;
  });
}

/// Fracture-node volumes (room for fluid) sum a L / 2 from the current apertures; dormant segments have a = 0.
template <class B>
void fracture_volume(B, Span<const idx> seg_begin, Span<const idx> seg, Span<const real> length,
                     Span<const real> aperture, Span<const std::int8_t> conductive, Span<real> volume) {
  forall(B{}, volume.size, HFDEM_LAMBDA(idx c) {
    real v = 0;
    for (idx k = seg_begin[c]; k < seg_begin[c + 1]; ++k) {
      const idx g = seg[k];
      if (conductive[g]) v += 0.5 * aperture[g] * length[g];
    }
    volume[c] = v;
  });
}

}  // namespace hfdem::coupling
