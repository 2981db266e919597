// FDEM solid (eq 21-22): large-strain constant-strain triangles with viscous damping, lumped masses,
// explicit central differences. One fused triangle kernel: stress, nodal forces, gathered joint forces,
// external loads, constraints and integration of its own three corner nodes (docs/theory.md §mechanics).
#pragma once
#include <cmath>
#include <cstdint>

#include "backend/array.hpp"

namespace hfdem::mechanics {

/// Elastic constants of the triangles and the damping of eq 21.
struct Material {
  real dev = 0;      // E/(1+nu): deviatoric coefficient (twice the shear modulus)
  real vol = 0;      // E/((1+nu)(1-2nu)): spherical coefficient (plane strain)
  real eta = 0;      // viscous damping mu of eq 21 [Pa s]
  real sxx0 = 0, syy0 = 0, sxy0 = 0;  // initial (in-situ) stress, tension positive [Pa]
};

/// Plane-strain P-wave modulus E(1-nu)/((1+nu)(1-2nu)).
HFDEM_HD inline real p_wave_modulus(real E, real nu) { return E * (1 - nu) / ((1 + nu) * (1 - 2 * nu)); }

/// 2x2 matrices as [a00, a01, a10, a11].
HFDEM_HD inline real det2(const real a[4]) { return a[0] * a[3] - a[1] * a[2]; }
HFDEM_HD inline void inv2(const real a[4], real o[4]) {
  const real d = det2(a);
  o[0] = a[3] / d;
  o[1] = -a[1] / d;
  o[2] = -a[2] / d;
  o[3] = a[0] / d;
}
HFDEM_HD inline void mul2(const real a[4], const real b[4], real o[4]) {
  o[0] = a[0] * b[0] + a[1] * b[2];
  o[1] = a[0] * b[1] + a[1] * b[3];
  o[2] = a[2] * b[0] + a[3] * b[2];
  o[3] = a[2] * b[1] + a[3] * b[3];
}

/// Edge matrix [p1 - p0, p2 - p0] (columns) of a triangle.
HFDEM_HD inline void edge_matrix(const real x[3], const real y[3], real d[4]) {
  d[0] = x[1] - x[0];
  d[1] = x[2] - x[0];
  d[2] = y[1] - y[0];
  d[3] = y[2] - y[0];
}

/// Cauchy stress of eq 21 from the deformation gradient F = Ds Dm^-1 and the velocity gradient
/// L = Dv Ds^-1: T = [E/(1+nu) E_d + E/((1+nu)(1-2nu)) E_s + 2 mu D] / sqrt|det F| + initial stress,
/// with E = (F F^T - I)/2 split into its deviatoric (E_d) and spherical (E_s) parts. A rigid rotation
/// gives F F^T = I and no stress. Returns det F (<= 0: inverted). With `pw` (energy balance): pw[0] the
/// viscous stress's power a T_visc : L [W/m], pw[1] the current area times tr L [m^2/s] (0 if inverted).
HFDEM_HD inline real stress(const real x[3], const real y[3], const real vx[3], const real vy[3],
                            const real dm_inv[4], const Material& mat, real s[3], real* pw = nullptr) {
  real ds[4], f[4];
  edge_matrix(x, y, ds);
  mul2(ds, dm_inv, f);
  const real J = det2(f);
  // E = (F F^T - I) / 2
  const real exx = 0.5 * (f[0] * f[0] + f[1] * f[1] - 1);
  const real eyy = 0.5 * (f[2] * f[2] + f[3] * f[3] - 1);
  const real exy = 0.5 * (f[0] * f[2] + f[1] * f[3]);
  const real sph = 0.5 * (exx + eyy);
  real sxx = mat.dev * (exx - sph) + mat.vol * sph;
  real syy = mat.dev * (eyy - sph) + mat.vol * sph;
  real sxy = mat.dev * exy;
  const real scale = 1 / sqrt(fabs(J));
  if (pw) pw[0] = pw[1] = 0;
  if ((mat.eta > 0 || pw) && J > 0) {
    real dv[4], dsi[4], l[4];
    dv[0] = vx[1] - vx[0];
    dv[1] = vx[2] - vx[0];
    dv[2] = vy[1] - vy[0];
    dv[3] = vy[2] - vy[0];
    inv2(ds, dsi);
    mul2(dv, dsi, l);  // velocity gradient
    if (mat.eta > 0) {
      sxx += 2 * mat.eta * l[0];
      syy += 2 * mat.eta * l[3];
      sxy += mat.eta * (l[1] + l[2]);
    }
    if (pw) {
      const real a = 0.5 * det2(ds);
      pw[0] = a * scale * mat.eta * (2 * (l[0] * l[0] + l[3] * l[3]) + (l[1] + l[2]) * (l[1] + l[2]));
      pw[1] = a * (l[0] + l[3]);
    }
  }
  s[0] = sxx * scale + mat.sxx0;
  s[1] = syy * scale + mat.syy0;
  s[2] = sxy * scale + mat.sxy0;
  return J;
}

/// Nodal forces of eq 22: each edge carries T n L (outward normal n, current length L), half to each of
/// its two corners, acting on the element's nodes with the opposite sign (internal force -int B^T T).
HFDEM_HD inline void nodal_forces(const real x[3], const real y[3], const real s[3], real fx[3], real fy[3]) {
  for (int m = 0; m < 3; ++m) fx[m] = fy[m] = 0;
  for (int m = 0; m < 3; ++m) {
    const int n = (m + 1) % 3;
    const real nlx = y[n] - y[m], nly = -(x[n] - x[m]);  // outward normal times length (counter-clockwise)
    const real tx = 0.5 * (s[0] * nlx + s[2] * nly), ty = 0.5 * (s[2] * nlx + s[1] * nly);
    fx[m] -= tx;
    fy[m] -= ty;
    fx[n] -= tx;
    fy[n] -= ty;
  }
}

/// Triangles and their corner nodes (slot 3e+m). Positions stay FP64.
struct TriangleView {
  idx count = 0;
  Span<real> x, y, vx, vy;       // 3 per triangle: current positions and velocities
  Span<const real> dm_inv;       // 4 per triangle: inverse of the initial edge matrix
  Span<const real> mass;         // 1 per triangle: lumped mass of each corner, rho A / 3 [kg/m]
  Span<const idx> edge_joint;    // 3 per triangle: 2*joint + side of the joint on edge m, or -1
  Span<const idx> bc;            // 1 per triangle: row in the boundary arrays, or -1
  Span<const Material> zone;     // rock zones ([[rock_zone]]): 0 the [rock], 1 + each zone; empty: one rock
  Span<const std::int8_t> zone_of;  // 1 per triangle: its zone (with `zone`)
};

/// The material of triangle e: its rock zone's, else `base` (the scene's one rock).
HFDEM_HD inline const Material& material_of(const TriangleView& t, const Material& base, idx e) {
  return t.zone_of.size > 0 ? t.zone[t.zone_of[e]] : base;
}

/// Boundary corners, by row (3 per boundary triangle): constraint mask (bit 0: x, bit 1: y), prescribed
/// velocity, dead load (tractions, held in-situ stress), and the reaction the constraint exerts.
struct BoundaryView {
  Span<const std::int8_t> fix;   // 3 per row
  Span<const real> velocity;     // 6 per row: vx, vy per corner
  Span<const real> load;         // 6 per row: fx, fy per corner [N/m]
  Span<real> reaction;           // 6 per row
  Span<const real> ramped;       // 6 per row: a load that rises linearly over `ramp` (tractions with a ramp)
  Span<const real> ramp;         // 3 per row: its ramp time [s] (0: none)
};

/// The load on boundary corner k (3 row + m) at time t: the dead load plus the ramped one's share.
HFDEM_HD inline void boundary_load(const BoundaryView& bv, idx k, real t, real& fx, real& fy) {
  fx = bv.load[2 * k];
  fy = bv.load[2 * k + 1];
  const real T = bv.ramp.size > 0 ? bv.ramp[k] : 0.0;
  if (T > 0) {
    const real f = t < T ? t / T : 1.0;
    fx += f * bv.ramped[2 * k];
    fy += f * bv.ramped[2 * k + 1];
  }
}

/// Contact forces gathered by the triangles (contact.hpp): per triangle a row of 3 corner ranges of
/// slots into the pair force buffer; empty when contact is off.
struct ContactGather {
  Span<const idx> tri_row, row_begin, slot;
  Span<const real> force;
};

/// Pore pressure on the solid (coupling.hpp, eq 25-26): the triangle's total stress is its effective
/// stress minus alpha times the mean pressure of its corners' pore nodes. Empty when uncoupled.
struct PoreLoad {
  Span<const real> pressure;
  Span<const idx> tri_pore;
  real alpha = 0;
};

HFDEM_HD inline void add_pore_pressure(const PoreLoad& pl, idx e, real s[3]) {
  if (pl.pressure.size == 0) return;
  const real p = (pl.pressure[pl.tri_pore[3 * e]] + pl.pressure[pl.tri_pore[3 * e + 1]] +
                  pl.pressure[pl.tri_pore[3 * e + 2]]) / 3;
  s[0] -= pl.alpha * p;
  s[1] -= pl.alpha * p;
}

/// Energy the triangles' forces exchange, summed over the steps until the module reduces them (each
/// entity its own slot): dissipation (viscous eq 21, mass damping) per triangle, pore-fluid work (eq 25) per
/// triangle with the last step's pore pressure (2 per triangle, empty uncoupled), and the work of the loads
/// and constraints per boundary row. Gravity's work
/// is a potential, taken from the positions (gravity_work). Empty `dissipated`: not accumulated.
struct EnergyView {
  Span<real> dissipated, pore, boundary;
};

/// One explicit step of every triangle: forces from eq 21-22, the joint forces gathered from their
/// per-joint buffer (8 per joint: side 0 node 0, node 1, side 1 node 0, node 1), external loads,
/// gravity, mass damping, then v += dt f/m and x += dt v for its own corners. With `en`, adds the step's
/// work of each force family: the powers at the step's start velocities, a constrained component's at the
/// mean of its velocities before and after (docs/numerics.md, energy balance).
template <class B>
void step(B, TriangleView t, BoundaryView bv, Span<const real> joint_force, ContactGather cg, PoreLoad pl,
          Material mat, real gy, real mass_damping, real t_now, real dt, EnergyView en = {}) {
  const bool acc = en.dissipated.size > 0;
  forall(B{}, t.count, HFDEM_LAMBDA(idx e) {
    real x[3], y[3], vx[3], vy[3], s[3], fx[3], fy[3];
    for (int m = 0; m < 3; ++m) {
      x[m] = t.x[3 * e + m];
      y[m] = t.y[3 * e + m];
      vx[m] = t.vx[3 * e + m];
      vy[m] = t.vy[3 * e + m];
    }
    real dmi[4];
    for (int k = 0; k < 4; ++k) dmi[k] = t.dm_inv[4 * e + k];
    real pw[2] = {0, 0};
    stress(x, y, vx, vy, dmi, material_of(t, mat, e), s, acc ? pw : nullptr);
    real w_ext = 0, w_diss = dt * pw[0];  // viscous power (eq 21)
    if (acc && en.pore.size > 0) {  // the pore pressure's power a alpha p tr D (eq 25), trapezoid in p
      const real p = (pl.pressure[pl.tri_pore[3 * e]] + pl.pressure[pl.tri_pore[3 * e + 1]] +
                      pl.pressure[pl.tri_pore[3 * e + 2]]) / 3;
      en.pore[2 * e] += dt * pl.alpha * 0.5 * (p + en.pore[2 * e + 1]) * pw[1];
      en.pore[2 * e + 1] = p;
    }
    add_pore_pressure(pl, e, s);
    nodal_forces(x, y, s, fx, fy);
    for (int m = 0; m < 3; ++m) {
      const idx a = t.edge_joint[3 * e + m];  // edge m: this corner is node 0 of the joint side
      if (a >= 0) {
        fx[m] += joint_force[4 * a + 0];
        fy[m] += joint_force[4 * a + 1];
      }
      const idx b = t.edge_joint[3 * e + (m + 2) % 3];  // edge m-1: node 1
      if (b >= 0) {
        fx[m] += joint_force[4 * b + 2];
        fy[m] += joint_force[4 * b + 3];
      }
    }
    if (cg.tri_row.size > 0) {
      const idx row = cg.tri_row[e];
      if (row >= 0)
        for (int m = 0; m < 3; ++m)
          for (idx k = cg.row_begin[3 * row + m]; k < cg.row_begin[3 * row + m + 1]; ++k) {
            fx[m] += cg.force[cg.slot[k]];
            fy[m] += cg.force[cg.slot[k] + 1];
          }
    }
    const real mass = t.mass[e];
    const idx r = t.bc[e];
    for (int m = 0; m < 3; ++m) {
      real gx_m = fx[m];
      real gy_m = fy[m] + mass * gy;
      real lx = 0, ly = 0;
      std::int8_t fix = 0;
      if (r >= 0) {
        const idx k = 3 * r + m;
        boundary_load(bv, k, t_now, lx, ly);
        gx_m += lx;
        gy_m += ly;
        fix = bv.fix[k];
        bv.reaction[2 * k] = (fix & 1) ? -gx_m : 0.0;  // what the constraint exerts (no damping force)
        bv.reaction[2 * k + 1] = (fix & 2) ? -gy_m : 0.0;
      }
      const real nvx = (fix & 1) ? bv.velocity[2 * (3 * r + m)] : vx[m] + dt * (gx_m - mass_damping * mass * vx[m]) / mass;
      const real nvy = (fix & 2) ? bv.velocity[2 * (3 * r + m) + 1] : vy[m] + dt * (gy_m - mass_damping * mass * vy[m]) / mass;
      if (acc) {
        // free: the loads at v_n-1/2, mass damping c m v^2; constrained: the loads and the constraint's
        // force m dv/dt - (internal + loads + gravity) at the mean velocity (exact for the kinetic energy)
        if (fix & 1) w_ext += (mass * (nvx - vx[m]) - dt * (gx_m - lx)) * 0.5 * (nvx + vx[m]);
        else w_ext += dt * lx * vx[m], w_diss += dt * mass_damping * mass * vx[m] * vx[m];
        if (fix & 2) w_ext += (mass * (nvy - vy[m]) - dt * (gy_m - ly)) * 0.5 * (nvy + vy[m]);
        else w_ext += dt * ly * vy[m], w_diss += dt * mass_damping * mass * vy[m] * vy[m];
      }
      t.vx[3 * e + m] = nvx;
      t.vy[3 * e + m] = nvy;
      t.x[3 * e + m] = x[m] + dt * nvx;
      t.y[3 * e + m] = y[m] + dt * nvy;
    }
    if (acc) {
      en.dissipated[e] += w_diss;
      if (r >= 0) en.boundary[r] += w_ext;
    }
  });
}

/// Largest distance of a corner from its position at the last contact search [m].
template <class B>
real max_moved(B b, Span<const real> x, Span<const real> y, Span<const real> xb, Span<const real> yb) {
  return reduce_max(b, x.size, 0.0, HFDEM_LAMBDA(idx c) {
    const real dx = x[c] - xb[c], dy = y[c] - yb[c];
    return sqrt(dx * dx + dy * dy);
  });
}

/// Total stress of triangle e at its current corners: eq 21 (with the in-situ part) less alpha p (eq 25).
HFDEM_HD inline void total_stress(const TriangleView& t, const Material& mat, const PoreLoad& pl, idx e, real s[3]) {
  real x[3], y[3], vx[3], vy[3], dmi[4];
  for (int m = 0; m < 3; ++m) {
    x[m] = t.x[3 * e + m];
    y[m] = t.y[3 * e + m];
    vx[m] = t.vx[3 * e + m];
    vy[m] = t.vy[3 * e + m];
  }
  for (int k = 0; k < 4; ++k) dmi[k] = t.dm_inv[4 * e + k];
  stress(x, y, vx, vy, dmi, material_of(t, mat, e), s);
  add_pore_pressure(pl, e, s);
}

/// Total stress of every triangle (3 per triangle: xx, yy, xy) for output.
template <class B>
void element_stress(B, TriangleView t, Material mat, PoreLoad pl, Span<real> out) {
  forall(B{}, t.count, HFDEM_LAMBDA(idx e) {
    real s[3];
    total_stress(t, mat, pl, e, s);
    for (int k = 0; k < 3; ++k) out[3 * e + k] = s[k];
  });
}

/// Reference gradient D Dm^-1 of a corner field (u, v) of triangle e (positions: F; velocities: their gradient).
HFDEM_HD inline void corner_gradient(Span<real> u, Span<real> v, Span<const real> dm_inv, idx e, real f[4]) {
  real x[3], y[3], ds[4], dmi[4];
  for (int m = 0; m < 3; ++m) {
    x[m] = u[3 * e + m];
    y[m] = v[3 * e + m];
  }
  for (int k = 0; k < 4; ++k) dmi[k] = dm_inv[4 * e + k];
  edge_matrix(x, y, ds);
  mul2(ds, dmi, f);
}

/// Deformation gradient F = Ds Dm^-1 of triangle e at its current corner positions.
HFDEM_HD inline void deformation_gradient(const TriangleView& t, idx e, real f[4]) {
  corner_gradient(t.x, t.y, t.dm_inv, e, f);
}

/// Elastic energy per area of a strain (exx, eyy, exy) with the deviatoric and spherical moduli of eq 21,
/// times the triangle's initial area from its inverse edge matrix.
HFDEM_HD inline real elastic_energy(const Material& mat, real exx, real eyy, real exy, const real dmi[4]) {
  const real sph = 0.5 * (exx + eyy);
  const real dxx = exx - sph, dyy = eyy - sph;
  const real w = 0.5 * mat.dev * (dxx * dxx + dyy * dyy + 2 * exy * exy) + mat.vol * sph * sph;
  return w * (0.5 / (dmi[0] * dmi[3] - dmi[1] * dmi[2]));
}

/// First triangle whose deformation gradient has det F <= 0 (inverted) or is not finite; -1 if none.
template <class B>
idx first_inverted(B b, TriangleView t) {
  const real first = reduce_min(b, t.count, 1e300, HFDEM_LAMBDA(idx e) {
    real f[4];
    deformation_gradient(t, e, f);
    const real J = det2(f);
    return (is_finite(J) && J > 0) ? 1e300 : static_cast<real>(e);
  });
  return first < 1e299 ? static_cast<idx>(first) : -1;
}

/// Kinetic energy sum m v^2 / 2 [J/m].
template <class B>
real kinetic_energy(B b, TriangleView t) {
  return reduce_sum(b, t.count, HFDEM_LAMBDA(idx e) {
    real s = 0;
    for (int m = 0; m < 3; ++m) s += t.vx[3 * e + m] * t.vx[3 * e + m] + t.vy[3 * e + m] * t.vy[3 * e + m];
    return 0.5 * t.mass[e] * s;
  });
}

/// Sum of m |x - x0|^2 over the corners [kg m/m]: the denominator of the Rayleigh quotient
/// omega^2 = 2 W / sum m |u|^2 of the current displacement shape (docs/numerics.md, quasi-static).
template <class B>
real mass_displacement2(B b, TriangleView t, Span<const real> x0, Span<const real> y0) {
  return reduce_sum(b, t.count, HFDEM_LAMBDA(idx e) {
    real s = 0;
    for (int m = 0; m < 3; ++m) {
      const real ux = t.x[3 * e + m] - x0[3 * e + m], uy = t.y[3 * e + m] - y0[3 * e + m];
      s += ux * ux + uy * uy;
    }
    return t.mass[e] * s;
  });
}

/// Sum over the free corners of the force left unbalanced by the step just taken (damping force taken
/// out): |m (v - v_before) / dt + c m v_before| [N/m]; `v_before` the velocities before the step.
template <class B>
real unbalanced_force(B b, TriangleView t, BoundaryView bv, Span<const real> vx0, Span<const real> vy0, real c,
                      real dt) {
  return reduce_sum(b, t.count, HFDEM_LAMBDA(idx e) {
    real s = 0;
    const idx r = t.bc[e];
    for (int m = 0; m < 3; ++m) {
      const std::int8_t fix = r >= 0 ? bv.fix[3 * r + m] : 0;
      const idx k = 3 * e + m;
      const real fx = (fix & 1) ? 0.0 : (t.vx[k] - vx0[k]) / dt + c * vx0[k];
      const real fy = (fix & 2) ? 0.0 : (t.vy[k] - vy0[k]) / dt + c * vy0[k];
      s += sqrt(fx * fx + fy * fy);
    }
    return t.mass[e] * s;
  });
}

/// Sum of the applied force magnitudes per corner: dead loads, the reactions of the constraints, and
/// gravity [N/m] (the unbalanced-force ratio's denominator).
template <class B>
real applied_force(B b, TriangleView t, BoundaryView bv, real gy, real t_now) {
  return reduce_sum(b, t.count, HFDEM_LAMBDA(idx e) {
    real s = 3 * t.mass[e] * fabs(gy);
    const idx r = t.bc[e];
    if (r >= 0)
      for (int m = 0; m < 3; ++m) {
        const idx k = 3 * r + m;
        real lx, ly;
        boundary_load(bv, k, t_now, lx, ly);
        s += sqrt(lx * lx + ly * ly) +
             sqrt(bv.reaction[2 * k] * bv.reaction[2 * k] + bv.reaction[2 * k + 1] * bv.reaction[2 * k + 1]);
      }
    return s;
  });
}

/// Power of the loads on the free corner components at the current velocities [W/m].
template <class B>
real external_power(B b, TriangleView t, BoundaryView bv, real t_now) {
  return reduce_sum(b, t.count, HFDEM_LAMBDA(idx e) {
    const idx r = t.bc[e];
    real s = 0;
    for (int m = 0; m < 3; ++m) {
      real lx = 0, ly = 0;
      std::int8_t fix = 0;
      if (r >= 0) {
        boundary_load(bv, 3 * r + m, t_now, lx, ly);
        fix = bv.fix[3 * r + m];
      }
      if (!(fix & 1)) s += lx * t.vx[3 * e + m];
      if (!(fix & 2)) s += ly * t.vy[3 * e + m];
    }
    return s;
  });
}

/// Work of gravity since the initial positions, m g (y - back vy - y0) over every corner [J/m].
template <class B>
real gravity_work(B b, TriangleView t, Span<const real> y0, real gy, real back) {
  return reduce_sum(b, t.count, HFDEM_LAMBDA(idx e) {
    real s = 0;
    for (int m = 0; m < 3; ++m) s += t.y[3 * e + m] - back * t.vy[3 * e + m] - y0[3 * e + m];
    return t.mass[e] * gy * s;
  });
}

/// Small-strain energy of the velocity field taken as a displacement, v^T K v / 2 of the triangles: over
/// sum m |v|^2 = 2 KE, the Rayleigh quotient of the current motion's shape.
template <class B>
real velocity_strain_energy(B b, TriangleView t, Material mat) {
  return reduce_sum(b, t.count, HFDEM_LAMBDA(idx e) {
    real g[4];
    corner_gradient(t.vx, t.vy, t.dm_inv, e, g);
    const real dmi[4] = {t.dm_inv[4 * e], t.dm_inv[4 * e + 1], t.dm_inv[4 * e + 2], t.dm_inv[4 * e + 3]};
    return elastic_energy(material_of(t, mat, e), g[0], g[3], 0.5 * (g[1] + g[2]), dmi);
  });
}

/// Copies the velocities (the start of the step whose unbalanced force is measured).
template <class B>
void copy_velocities(B, TriangleView t, Span<real> vx0, Span<real> vy0) {
  forall(B{}, 3 * t.count, HFDEM_LAMBDA(idx k) {
    vx0[k] = t.vx[k];
    vy0[k] = t.vy[k];
  });
}

/// Strain energy of the triangles, A0 (E:C:E)/2 with the elastic part of eq 21 (no initial stress) [J/m].
template <class B>
real strain_energy(B b, TriangleView t, Material mat) {
  return reduce_sum(b, t.count, HFDEM_LAMBDA(idx e) {
    real f[4];
    deformation_gradient(t, e, f);
    const real exx = 0.5 * (f[0] * f[0] + f[1] * f[1] - 1);
    const real eyy = 0.5 * (f[2] * f[2] + f[3] * f[3] - 1);
    const real exy = 0.5 * (f[0] * f[2] + f[1] * f[3]);
    const real dmi[4] = {t.dm_inv[4 * e], t.dm_inv[4 * e + 1], t.dm_inv[4 * e + 2], t.dm_inv[4 * e + 3]};
    return elastic_energy(material_of(t, mat, e), exx, eyy, exy, dmi);
  });
}

/// Energy held by the triangles relative to the undeformed state, the in-situ stress's part included [J/m]:
/// the strain energy above plus A0 [p0 (J - 1) + s0 : E], p0 the in-situ stress's mean and s0 its deviator:
/// the mean part's work is exactly p0 dA, the deviator's to first order in the strain (docs/numerics.md).
/// Evaluated at the positions x - back v (back = h/2: the half step x^{n-1/2} of the central differences).
template <class B>
real stored_energy(B b, TriangleView t, Material mat, real back = 0) {
  return reduce_sum(b, t.count, HFDEM_LAMBDA(idx e) {
    real x[3], y[3], ds[4], dmi_[4], f[4];
    for (int m = 0; m < 3; ++m) {
      x[m] = t.x[3 * e + m] - back * t.vx[3 * e + m];
      y[m] = t.y[3 * e + m] - back * t.vy[3 * e + m];
    }
    for (int k = 0; k < 4; ++k) dmi_[k] = t.dm_inv[4 * e + k];
    edge_matrix(x, y, ds);
    mul2(ds, dmi_, f);
    const real exx = 0.5 * (f[0] * f[0] + f[1] * f[1] - 1);
    const real eyy = 0.5 * (f[2] * f[2] + f[3] * f[3] - 1);
    const real exy = 0.5 * (f[0] * f[2] + f[1] * f[3]);
    const real dmi[4] = {t.dm_inv[4 * e], t.dm_inv[4 * e + 1], t.dm_inv[4 * e + 2], t.dm_inv[4 * e + 3]};
    const real a0 = 0.5 / (dmi[0] * dmi[3] - dmi[1] * dmi[2]);
    const real p0 = 0.5 * (mat.sxx0 + mat.syy0);
    const real pre = p0 * (det2(f) - 1) + (mat.sxx0 - p0) * exx + (mat.syy0 - p0) * eyy + 2 * mat.sxy0 * exy;
    return elastic_energy(material_of(t, mat, e), exx, eyy, exy, dmi) + a0 * pre;
  });
}

}  // namespace hfdem::mechanics
