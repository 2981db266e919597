// 4-node cohesive joints on internal edges: penalty before the peak, linear softening in mode I, II and
// mixed mode with G_I, G_II and a Mohr-Coulomb shear strength; a joint whose damage reaches 1 breaks for
// good and then acts as a contact pair of its two faces: normal penalty in compression, Coulomb friction.
// Each joint writes its four nodal forces into its own 8 slots; the triangle kernel gathers them.
#pragma once
#include <cmath>
#include <cstdint>

#include "backend/array.hpp"

namespace hfdem::joints {

/// Joint material (rock, one per fracture path, one per pre-existing fracture).
struct JointMaterial {
  real tensile = 0;   // f_t [Pa]
  real cohesion = 0;  // c [Pa]
  real tan_phi = 0;   // friction of intact joints (Mohr-Coulomb) and of broken faces
  real g1 = 1, g2 = 1;  // G_I, G_II [J/m^2]
};

/// Break modes recorded per joint.
enum BreakMode : std::int8_t { kIntact = 0, kModeI = 1, kModeII = 2, kMixed = 3, kPreexisting = 4 };

/// State of one joint end the law needs: openings (normal and tangential, relative to the face of side 0),
/// their rates, the initial traction (in-situ stress on the joint) and the stiffnesses.
struct EndInput {
  real dn, dt, rn, rt;  // opening, slip, their rates
  real sn0, tau0;       // initial normal (tension +) and shear traction [Pa]
};

struct LawParams {
  real kn, kt;   // penalty stiffness per unit length [Pa/m]
  real visc;     // viscous coefficient of intact joints [Pa s/m]
};

/// Softening measure of one end (eq of docs/theory.md): sqrt(o^2 + s^2), o and s the openings past the
/// peak normalised by the softening lengths of mode I and mode II; 1 = fully softened. `k_peak` is the
/// stiffness the joint had before its peak (the released law of an implicit joint: its softening branch
/// keeps G = the area under the whole curve); 0: kn, the same law throughout.
HFDEM_HD inline void softening(const EndInput& in, const LawParams& p, const JointMaterial& m, real& o_r, real& s_r,
                               real k_peak = 0) {
  const real o = in.sn0 / p.kn + in.dn;  // total opening: traction kn*o
  const real st = in.tau0 / p.kt + in.dt;
  const real sn_el = p.kn * o;
  const real fs = m.cohesion + (sn_el < 0 ? -sn_el * m.tan_phi : 0.0);
  const real onp = m.tensile / p.kn, otp = fs / p.kt;
  real onc = 2 * m.g1 / fmax(m.tensile, 1e-300), otc = 2 * m.g2 / fmax(fs, 1e-300);
  if (k_peak > 0) {  // the released branch keeps the past-peak lengths of the stiffer law
    onc += onp - m.tensile / k_peak;
    otc += otp - fs / k_peak;
  }
  o_r = (o > onp) ? (onc > onp ? (o - onp) / (onc - onp) : 1.0) : 0.0;
  s_r = (fabs(st) > otp) ? (otc > otp ? (fabs(st) - otp) / (otc - otp) : 1.0) : 0.0;
}

/// Traction (normal, tension +; shear) of an intact joint end with damage D in [0, 1): elastic up to the
/// softened strength f(1 - D); the shear cap keeps at least the residual friction.
HFDEM_HD inline void intact_traction(const EndInput& in, const LawParams& p, const JointMaterial& m, real damage,
                                     real& sn, real& tau) {
  const real o = in.sn0 / p.kn + in.dn;
  const real st = in.tau0 / p.kt + in.dt;
  sn = p.kn * o;
  if (o > 0) sn = fmin(sn, m.tensile * (1 - damage));
  const real comp = sn < 0 ? -sn : 0.0;
  const real cap = fmax((m.cohesion + comp * m.tan_phi) * (1 - damage), comp * m.tan_phi);
  tau = p.kt * st;
  if (fabs(tau) > cap) tau = tau > 0 ? cap : -cap;
  sn += p.visc * in.rn;
  tau += p.visc * in.rt;
}

/// Traction of a broken joint end: contact only (no tension), Coulomb friction with an elastic stick
/// spring; `slip` is the end's plastic slip, updated in place.
HFDEM_HD inline void broken_traction(const EndInput& in, const LawParams& p, const JointMaterial& m, real& slip,
                                     real& sn, real& tau) {
  const real o = in.sn0 / p.kn + in.dn;
  const real st = in.tau0 / p.kt + in.dt;
  sn = o < 0 ? p.kn * o : 0.0;
  const real cap = -sn * m.tan_phi;
  tau = p.kt * (st - slip);
  if (fabs(tau) > cap) {
    tau = tau > 0 ? cap : -cap;
    slip = st - tau / p.kt;
  }
}

/// Mid-line of a joint's two faces, from end 0 (the mean of corners a0, b1) to end 1 (of a1, b0): its
/// length (0 for a collapsed joint) and the differences dx, dy; tangent (dx, dy) / len, normal into side 1
/// (dy, -dx) / len.
template <class S>
HFDEM_HD inline real midline(const S& x, const S& y, idx a0, idx a1, idx b0, idx b1, real& dx, real& dy) {
  const real ex0 = 0.5 * (x[a0] + x[b1]), ey0 = 0.5 * (y[a0] + y[b1]);
  const real ex1 = 0.5 * (x[a1] + x[b0]), ey1 = 0.5 * (y[a1] + y[b0]);
  dx = ex1 - ex0;
  dy = ey1 - ey0;
  return sqrt(dx * dx + dy * dy);
}

/// Joints: the four corner slots (side 0 node 0, node 1; side 1 node 0, node 1; side 1 node 0 lies on
/// side 0 node 1), initial length, material, and the state written by the step.
struct JointView {
  idx count = 0;
  Span<const idx> corner;          // 4 per joint
  Span<const real> length0;        // initial length [m]
  Span<const std::int8_t> material;  // index into the material table
  Span<real> damage, slip, break_time, work;  // slip: 2 per joint; work: traction work per unit thickness [J/m]
  Span<std::int8_t> mode;          // BreakMode
  // Implicit intact joints (Loading::intact_penalty > 0); empty otherwise.
  Span<const std::int8_t> implicit;  // 1 per joint: its ends go to the vertex solve while intact
  Span<real> shift;                // 4 per joint: opening and slip offsets of each end since its release
  Span<real> spring;               // 6 per joint: per end the spring kn L / 2 left to the vertex solve (0: none)
                                   // and the gap x_b - x_a, y_b - y_a at the step's start
  Span<real> rate;                 // 4 per joint or empty: per end the gap's rate at the step's start (the
                                   // energy balance of the vertex solve, implicit_solve)
  Span<const real> young;          // 1 per joint with rock zones: the E its stiffness takes; empty: Loading::young
};

struct Loading {
  real sxx0 = 0, syy0 = 0, sxy0 = 0;  // initial (in-situ) stress, tension positive
  real penalty = 10;                  // joint stiffness kn = kt = penalty * E / L0
  real young = 0;
  real beta = 0;                      // stiffness-proportional damping eta / G [s] (intact joints)
  real intact_penalty = 0;            // > 0: intact joints marked implicit have kn = this * E / L0, in the
                                      // vertex solve; released (damage > 0) they go on at `penalty`
};

/// The E of joint k's stiffnesses, penalty E / L0 (its own with rock zones).
HFDEM_HD inline real young_of(const JointView& j, const Loading& ld, idx k) {
  return j.young.size > 0 ? j.young[k] : ld.young;
}

/// Forces of every joint on its four corners into `force` (8 per joint), damage and breakage at time t.
/// Fluid in the fracture on a joint (eq 23): the fracture node at each end of the joint (2 per joint, -1
/// none) and the fracture pressures; it acts once the joint is broken. Empty when not coupled.
/// With `segment` (the fracture segment on each joint, -1 none) and the segments' `aperture`, the flow's
/// viscous drag a (p_0 - p_1) / 2 pulls each wall along the flow (eq 24).
struct FluidLoad {
  Span<const idx> end_node;
  Span<const real> pressure;
  Span<const idx> segment;
  Span<const real> aperture;
};

/// With `energy` (4 per joint), adds the step's fluid work on the walls (eq 23-24) and the viscous
/// dissipation of the explicit joints, at the step's start velocities. The wall pressure's work: with
/// `wall_rate` (implicit fluid walls) at the step's start rate, kept per end for the wall solve's share;
/// without, explicit walls, by the trapezoid rule over the step's pressure and the last step's (kept in
/// slots 2-3: the fluid is stiff against the walls; docs/numerics.md, energy balance).
template <class B>
void forces(B, JointView j, Span<const real> x, Span<const real> y, Span<const real> vx, Span<const real> vy,
            Span<const JointMaterial> table, Loading ld, real t, real dt, Span<real> force, FluidLoad fluid = {},
            Span<real> energy = {}, Span<real> wall_rate = {}, bool moved = false) {
  forall(B{}, j.count, HFDEM_LAMBDA(idx k) {
    const idx a0 = j.corner[4 * k], a1 = j.corner[4 * k + 1], b0 = j.corner[4 * k + 2], b1 = j.corner[4 * k + 3];
    // Mid-line of the two faces: tangent t from end 0 (a0, b1) to end 1 (a1, b0), normal n into side 1.
    real dx, dy, len = midline(x, y, a0, a1, b0, b1, dx, dy);
    if (!(len > 0)) len = j.length0[k];
    const real tx = dx / len, ty = dy / len;
    const real nx = ty, ny = -tx;
    const JointMaterial mat = table[j.material[k]];
    const real kn = ld.penalty * young_of(j, ld, k) / j.length0[k];
    // Implicit intact joints: stiffness ki while intact (the vertex solve integrates it), then kn from the
    // traction they carried at release on (the shift keeps the force continuous; docs/numerics.md).
    const bool imp = ld.intact_penalty > 0 && j.implicit.size > 0 && j.implicit[k];
    const real ki = imp ? ld.intact_penalty * young_of(j, ld, k) / j.length0[k] : kn;
    real damage = j.damage[k];
    bool released = !imp || damage > 0;
    LawParams p = released ? LawParams{kn, kn, ld.beta * kn} : LawParams{ki, ki, ld.beta * ki};
    const real k_peak = imp ? ki : 0.0;
    const real sn0 = nx * (ld.sxx0 * nx + ld.sxy0 * ny) + ny * (ld.sxy0 * nx + ld.syy0 * ny);
    const real tau0 = tx * (ld.sxx0 * nx + ld.sxy0 * ny) + ty * (ld.sxy0 * nx + ld.syy0 * ny);
    const idx na[2] = {a0, a1}, nb[2] = {b1, b0};
    EndInput in[2];
    real gap[4], moved_n[2], moved_t[2];  // the gaps' move over the last step, for the traction's work
    for (int i = 0; i < 2; ++i) {
      const real gx = x[nb[i]] - x[na[i]], gy = y[nb[i]] - y[na[i]];
      const real wx = vx[nb[i]] - vx[na[i]], wy = vy[nb[i]] - vy[na[i]];
      in[i] = {gx * nx + gy * ny, gx * tx + gy * ty, wx * nx + wy * ny, wx * tx + wy * ty, sn0, tau0};
      gap[2 * i] = gx;
      gap[2 * i + 1] = gy;
      // From the positions where the last step's gap is kept (implicit joints): a motion of the corners
      // below their coordinates' last bit is not counted, as the stored energy, from positions, does not
      // count it (docs/numerics.md); else dt times the step-start rate.
      if (imp && moved) {
        const real mx = gx - j.spring[6 * k + 3 * i + 1], my = gy - j.spring[6 * k + 3 * i + 2];
        moved_n[i] = mx * nx + my * ny;
        moved_t[i] = mx * tx + my * ty;
      } else {
        moved_n[i] = dt * in[i].rn;
        moved_t[i] = dt * in[i].rt;
      }
      if (imp && released) {
        in[i].dn -= j.shift[4 * k + 2 * i];
        in[i].dt -= j.shift[4 * k + 2 * i + 1];
      }
    }
    const bool was_broken = damage >= 1;
    if (!was_broken) {
      real d = damage, om = 0, sm = 0;
      auto measure = [&]() {
        for (int i = 0; i < 2; ++i) {
          real o_r, s_r;
          softening(in[i], p, mat, o_r, s_r, k_peak);
          const real di = sqrt(o_r * o_r + s_r * s_r);
          if (di > d) {
            d = di;
            om = o_r;
            sm = s_r;
          }
        }
      };
      measure();
      if (!released && d > 0) {
        // Release: offsets such that kn (o - shift) is the traction ki o of now, up to the strength; past
        // it (the step overshot) the opening past the peak carries over instead, so D stays as measured.
        for (int i = 0; i < 2; ++i) {
          const real tn = sn0 + ki * in[i].dn, tt = tau0 + ki * in[i].dt;
          const real fs = mat.cohesion + (tn < 0 ? -tn * mat.tan_phi : 0.0);
          const real tn_c = fmin(tn, mat.tensile), tt_c = fmax(-fs, fmin(tt, fs));
          const real sh_n = (tn_c - sn0) / ki * (1 - ki / kn), sh_t = (tt_c - tau0) / ki * (1 - ki / kn);
          j.shift[4 * k + 2 * i] = sh_n;
          j.shift[4 * k + 2 * i + 1] = sh_t;
          in[i].dn -= sh_n;
          in[i].dt -= sh_t;
        }
        released = true;
        p = LawParams{kn, kn, ld.beta * kn};
        d = damage;
        measure();
      }
      if (d >= 1) {
        d = 1;
        j.break_time[k] = t;
        j.mode[k] = om > 9 * sm ? kModeI : (sm > 9 * om ? kModeII : kMixed);
        j.slip[2 * k] = in[0].dt + tau0 / p.kt;  // faces start sliding from where they are
        j.slip[2 * k + 1] = in[1].dt + tau0 / p.kt;
      }
      damage = d;
      j.damage[k] = d;
    }
    if (imp)  // what the vertex solve integrates this step
      for (int i = 0; i < 2; ++i) {
        j.spring[6 * k + 3 * i] = released ? 0.0 : ki * 0.5 * len;
        j.spring[6 * k + 3 * i + 1] = gap[2 * i];
        j.spring[6 * k + 3 * i + 2] = gap[2 * i + 1];
        if (j.rate.size > 0 && !released) {
          j.rate[4 * k + 2 * i] = vx[nb[i]] - vx[na[i]];
          j.rate[4 * k + 2 * i + 1] = vy[nb[i]] - vy[na[i]];
        }
      }
    real sn[2], tau[2];
    for (int i = 0; i < 2; ++i) {
      if (damage >= 1) {
        real s = j.slip[2 * k + i];
        broken_traction(in[i], p, mat, s, sn[i], tau[i]);
        j.slip[2 * k + i] = s;
      } else {
        intact_traction(in[i], p, mat, damage, sn[i], tau[i]);
      }
    }
    const real half = 0.5 * len;
    const real vis = damage < 1 ? p.visc : 0.0;  // viscous part of the intact traction
    real sn_el[2], tau_el[2];  // the elastic traction, for the work
    for (int i = 0; i < 2; ++i) {
      sn_el[i] = sn[i] - vis * in[i].rn;
      tau_el[i] = tau[i] - vis * in[i].rt;
      if (!released) {  // the vertex solve applies the spring and its viscosity; the in-situ part stays here
        sn[i] = sn0;
        tau[i] = tau0;
      }
    }
    const bool wet = fluid.end_node.size > 0 && damage >= 1;
    real pf[2] = {0, 0};
    for (int i = 0; i < 2; ++i) {
      const idx fn = wet ? fluid.end_node[2 * k + i] : -1;
      pf[i] = fn >= 0 ? fluid.pressure[fn] : 0.0;
    }
    // eq 24: drag on each wall, half per node, the same way on both walls
    const idx sg = wet && fluid.segment.size > 0 ? fluid.segment[k] : -1;
    const real drag = sg >= 0 && fluid.end_node[2 * k] >= 0 && fluid.end_node[2 * k + 1] >= 0
                          ? 0.25 * fluid.aperture[sg] * (pf[0] - pf[1]) : 0.0;
    real w = 0, w_fluid = 0, w_visc = 0;
    for (int i = 0; i < 2; ++i) {
      if (energy.size > 0) {  // pressure p L/2 on the opening rate, drag on both walls' tangential motion
        const idx c0 = na[i], c1 = nb[i];
        if (wet) {
          const real f = pf[i] * half, f_prev = energy[4 * k + 2 + i];
          // implicit walls: p^n now and the wall solve's dp (fluid_wall::apply) on the same start rate
          const real pw = wall_rate.size > 0 ? f : 0.5 * (f + f_prev);
          w_fluid += pw * in[i].rn + drag * ((vx[c0] + vx[c1]) * tx + (vy[c0] + vy[c1]) * ty);
          energy[4 * k + 2 + i] = f;
          if (wall_rate.size > 0) wall_rate[2 * k + i] = in[i].rn;
        }
        if (released) w_visc += half * vis * (in[i].rn * in[i].rn + in[i].rt * in[i].rt);
      }
      // eq 23: the fracture pressure at this end pushes the two faces apart
      const real fx = ((sn[i] - pf[i]) * nx + tau[i] * tx) * half, fy = ((sn[i] - pf[i]) * ny + tau[i] * ty) * half;
      // side 0 node i is na[i]; its partner on side 1 is nb[i] (side 1 node 1 - i)
      force[8 * k + 2 * i] = fx + drag * tx;
      force[8 * k + 2 * i + 1] = fy + drag * ty;
      force[8 * k + 4 + 2 * (1 - i)] = -fx + drag * tx;
      force[8 * k + 4 + 2 * (1 - i) + 1] = -fy + drag * ty;
      w += half * (sn_el[i] * moved_n[i] + tau_el[i] * moved_t[i]);
    }
    j.work[k] += w;
    if (energy.size > 0 && wet) energy[4 * k] += dt * w_fluid;  // only where there is something to add
    if (energy.size > 0 && released && vis > 0) energy[4 * k + 1] += dt * w_visc;
  });
}

/// Largest angular frequency^2 of the fracture fluid's wall spring, K_w L / (4 a) per wet joint end
/// between its two wall corners (p = K_w (F - V) / V on the faces, eq 3 and 23, explicit in the solid's
/// step): over broken joints whose fracture node holds pressure > 0, a the joint's segment aperture.
template <class B>
real fluid_wall_omega2(B b, JointView j, FluidLoad fluid, Span<const real> mass, real bulk_modulus) {
  if (fluid.end_node.size == 0 || fluid.segment.size == 0) return 0;
  return reduce_max(b, j.count, 0.0, HFDEM_LAMBDA(idx k) {
    const idx sg = fluid.segment[k];
    if (j.damage[k] < 1 || sg < 0 || !(fluid.aperture[sg] > 0)) return 0.0;
    const real ma = mass[j.corner[4 * k] / 3], mb = mass[j.corner[4 * k + 2] / 3];
    real w = 0;
    for (int i = 0; i < 2; ++i) {
      const idx fn = fluid.end_node[2 * k + i];
      if (fn < 0 || !(fluid.pressure[fn] > 0)) continue;
      const real kf = bulk_modulus * j.length0[k] / (4 * fluid.aperture[sg]);
      w = fmax(w, kf * (1 / ma + 1 / mb));
    }
    return w;
  });
}

/// Elastic energy held by the joints (penalty springs, both ends) [J/m], from the in-situ state as the
/// triangles' (mechanics::stored_energy): (s^2 - s0^2) / 2k per component, the work of the traction s
/// (in-situ part s0 included, as `forces` sums it into j.work) on the way back to s0 along the spring.
template <class B>
real elastic_energy(B b, JointView j, Span<const real> x, Span<const real> y, Span<const JointMaterial> table,
                    Loading ld) {
  return reduce_sum(b, j.count, HFDEM_LAMBDA(idx k) {
    const idx a0 = j.corner[4 * k], a1 = j.corner[4 * k + 1], b0 = j.corner[4 * k + 2], b1 = j.corner[4 * k + 3];
    real dx, dy, len = midline(x, y, a0, a1, b0, b1, dx, dy);
    if (!(len > 0)) len = j.length0[k];
    const real tx = dx / len, ty = dy / len, nx = ty, ny = -tx;
    const JointMaterial mat = table[j.material[k]];
    const bool imp = ld.intact_penalty > 0 && j.implicit.size > 0 && j.implicit[k];
    const bool intact_imp = imp && j.damage[k] == 0;
    const real kn = (intact_imp ? ld.intact_penalty : ld.penalty) * young_of(j, ld, k) / j.length0[k];
    const LawParams p{kn, kn, 0};
    const real sn0 = nx * (ld.sxx0 * nx + ld.sxy0 * ny) + ny * (ld.sxy0 * nx + ld.syy0 * ny);
    const real tau0 = tx * (ld.sxx0 * nx + ld.sxy0 * ny) + ty * (ld.sxy0 * nx + ld.syy0 * ny);
    const idx na[2] = {a0, a1}, nb[2] = {b1, b0};
    real e = 0;
    for (int i = 0; i < 2; ++i) {
      const real gx = x[nb[i]] - x[na[i]], gy = y[nb[i]] - y[na[i]];
      EndInput in{gx * nx + gy * ny, gx * tx + gy * ty, 0, 0, sn0, tau0};
      if (imp && !intact_imp) {
        in.dn -= j.shift[4 * k + 2 * i];
        in.dt -= j.shift[4 * k + 2 * i + 1];
      }
      real sn, tau;
      if (j.damage[k] >= 1) {
        real s = j.slip[2 * k + i];
        broken_traction(in, p, mat, s, sn, tau);
      } else {
        intact_traction(in, p, mat, j.damage[k], sn, tau);
      }
      e += 0.25 * len * (sn * sn + tau * tau - sn0 * sn0 - tau0 * tau0) / kn;
    }
    return e;
  });
}

/// Mesh vertices whose corners implicit intact joints tie: per vertex its corner slots and the joint ends
/// there (code 2 joint + end; end 0 joins corners a0 and b1, end 1 a1 and b0), with the local index of
/// each end's two corners in the vertex's list.
struct VertexView {
  idx count = 0;
  Span<const idx> corner_begin, corner;  // count + 1; corner slots
  Span<const idx> end_begin, end;        // count + 1; end codes
  Span<const std::int8_t> end_local;     // 2 per end entry
};
constexpr int kMaxFan = 16;  // corners per vertex the solve takes; joints at larger fans stay explicit

/// The vertex solve of the implicit intact joints, after the triangles' explicit step (which left v* and
/// x* = x + dt v*): the ends' springs k (and their viscosity beta k) act at the step's end,
/// (M + (dt^2 + dt beta) L) v = M v* + dt k g over the corners of each vertex, L the springs' Laplacian
/// and g the gaps at the step's start; then x = x* + dt (v - v*). A constrained direction is left as is
/// (every corner of a vertex shares the vertex's constraint). With `work` (1 per vertex) and the gap rates
/// at the step's start (`rate`, JointView), adds the energy the springs take beyond `joint_work`'s
/// step-start sum k g^n . dg^(n-1/2): their force at the step's end, k g^(n+1) + beta k dg/dt^(n+1/2), on
/// the mean of the gap rates before and after the step (docs/numerics.md, energy balance).
template <class B>
void implicit_solve(B, VertexView v, Span<real> x, Span<real> y, Span<real> vx, Span<real> vy, Span<const real> mass,
                    Span<const idx> bc, Span<const std::int8_t> fix, Span<const real> spring, real beta, real dt,
                    Span<const real> rate = {}, Span<real> work = {}) {
  forall(B{}, v.count, HFDEM_LAMBDA(idx i) {
    const idx c0 = v.corner_begin[i], n = v.corner_begin[i + 1] - c0;
    const idx q0 = v.end_begin[i], nq = v.end_begin[i + 1] - q0;
    if (n < 2 || n > kMaxFan) return;
    const idx first = v.corner[c0];
    const idx r = bc[first / 3];
    const std::int8_t f = r >= 0 ? fix[3 * r + first % 3] : 0;
    if (f == 3) return;
    // The lower triangle of the vertex's matrix, packed by rows: entry (r, c), c <= r, at r (r + 1) / 2 + c.
    real a[kMaxFan * (kMaxFan + 1) / 2], bx[kMaxFan], by[kMaxFan];
    auto at = [](idx r, idx c) { return r * (r + 1) / 2 + c; };
    for (idx p = 0; p < n * (n + 1) / 2; ++p) a[p] = 0;
    const real s = dt * dt + dt * beta;
    bool any = false;
    for (idx q = 0; q < nq; ++q) {
      const idx code = v.end[q0 + q];
      const real k = spring[3 * code];
      if (!(k > 0)) continue;
      any = true;
      const int la = v.end_local[2 * (q0 + q)], lb = v.end_local[2 * (q0 + q) + 1];
      a[at(la, la)] += s * k;
      a[at(lb, lb)] += s * k;
      a[la > lb ? at(la, lb) : at(lb, la)] -= s * k;
    }
    if (!any) return;
    for (idx p = 0; p < n; ++p) {
      const idx c = v.corner[c0 + p];
      const real m = mass[c / 3];
      a[at(p, p)] += m;
      bx[p] = m * vx[c];
      by[p] = m * vy[c];
    }
    for (idx q = 0; q < nq; ++q) {
      const idx code = v.end[q0 + q];
      const real k = spring[3 * code];
      if (!(k > 0)) continue;
      const int la = v.end_local[2 * (q0 + q)], lb = v.end_local[2 * (q0 + q) + 1];
      const real gx = dt * k * spring[3 * code + 1], gy = dt * k * spring[3 * code + 2];
      bx[la] += gx;
      bx[lb] -= gx;
      by[la] += gy;
      by[lb] -= gy;
    }
    // L D L^T in place (unit lower L below the diagonal; D kept apart), then both directions at once.
    real dd[kMaxFan], inv[kMaxFan], w[kMaxFan];
    for (idx c = 0; c < n; ++c) {
      real d = a[at(c, c)];
      for (idx k = 0; k < c; ++k) {
        w[k] = a[at(c, k)] * dd[k];
        d -= a[at(c, k)] * w[k];
      }
      dd[c] = d;
      inv[c] = 1 / d;
      for (idx r2 = c + 1; r2 < n; ++r2) {
        real o = a[at(r2, c)];
        for (idx k = 0; k < c; ++k) o -= a[at(r2, k)] * w[k];
        a[at(r2, c)] = o * inv[c];
      }
    }
    for (idx r2 = 0; r2 < n; ++r2)
      for (idx k = 0; k < r2; ++k) {
        bx[r2] -= a[at(r2, k)] * bx[k];
        by[r2] -= a[at(r2, k)] * by[k];
      }
    for (idx r2 = n - 1; r2 >= 0; --r2) {
      bx[r2] *= inv[r2];
      by[r2] *= inv[r2];
      for (idx k = r2 + 1; k < n; ++k) {
        bx[r2] -= a[at(k, r2)] * bx[k];
        by[r2] -= a[at(k, r2)] * by[k];
      }
    }
    for (idx p = 0; p < n; ++p) {
      const idx c = v.corner[c0 + p];
      if (!(f & 1)) {
        x[c] += dt * (bx[p] - vx[c]);
        vx[c] = bx[p];
      }
      if (!(f & 2)) {
        y[c] += dt * (by[p] - vy[c]);
        vy[c] = by[p];
      }
    }
    if (work.size == 0) return;
    real wk = 0;
    for (idx q = 0; q < nq; ++q) {
      const idx code = v.end[q0 + q];
      const real k = spring[3 * code];
      if (!(k > 0)) continue;
      const idx ca = v.corner[c0 + v.end_local[2 * (q0 + q)]], cb = v.corner[c0 + v.end_local[2 * (q0 + q) + 1]];
      const real g0x = spring[3 * code + 1], g0y = spring[3 * code + 2];  // gap and its rate at the start
      const real r0x = rate[2 * code], r0y = rate[2 * code + 1];
      const real r1x = vx[cb] - vx[ca], r1y = vy[cb] - vy[ca];  // after the step
      const real fx = k * (g0x + dt * r1x) + beta * k * r1x, fy = k * (g0y + dt * r1y) + beta * k * r1y;
      wk += dt * (0.5 * (fx * (r0x + r1x) + fy * (r0y + r1y)) - k * (g0x * r0x + g0y * r0y));
    }
    work[i] += wk;
  });
}

}  // namespace hfdem::joints
