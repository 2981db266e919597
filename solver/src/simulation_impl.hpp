// Definition of run<B>: module set-up, step order, time stepping, checks, outputs; instantiated in backend/.
// Step order: (1) pore triangles -> corner inflows, (2) fracture segments -> fluxes and exchange,
// (3) fracture node update, (4) pore node update. (2)-(4) read only the previous step's pressures.
// Mechanics: (5) joints -> per-joint nodal forces from the current positions, (6) triangles: stress,
// gathered joint forces, loads (with the pore pressure of step n when coupled, eq 25-26), integration of
// their corners, (7) coupled: each triangle's volume change leaves its pore nodes (eq 11); then (4).
#pragma once
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "backend/array.hpp"
#include "contact_search.hpp"
#include "fracture_implicit.hpp"
#include "error.hpp"
#include "progress.hpp"
#include "results_io.hpp"
#include "schema.hpp"
#include "simulation.hpp"
#include "state.hpp"
#include "steady.hpp"

namespace hfdem {

namespace detail {
using Clock = std::chrono::steady_clock;
inline double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}
}  // namespace detail

/// Combinations not yet in this version refuse to run rather than silently doing nothing.
inline void require_implemented(const Params& p) {
  const Physics& ph = p.physics;
  if (ph.mechanics && p.steady)
    throw Error("time.steady: mechanics runs transient (quasi-static loading is damped dynamics); drop steady");
}

/// Host-side set-up of the modules the scene switches on.
struct Setups {
  PoreSetup pore;
  FractureSetup fracture;
  MechanicsSetup mech;
};

/// Couples the fracture segments to the joints they lie on: corners, apertures, and the fracture node at
/// each end of every such joint (eq 23).
template <class B>
void link_fractures(const Model& m, const MechanicsSetup& ms, const FractureSetup& fs, State<B>& s) {
  auto& fr = *s.fracture;
  const idx ns = m.n_fsegs(), nj = m.n_joints();
  std::vector<idx> corner(4 * ns), end_node(2 * nj, -1), joint(ns), segment(nj, -1);
  std::vector<std::int8_t> dormant(ns);
  for (idx g = 0; g < ns; ++g) {
    const idx j = m.fseg_joint[g];
    joint[g] = j;
    segment[j] = g;
    dormant[g] = m.joint_kind[j] == static_cast<std::int8_t>(JointKind::Path);
    for (int k = 0; k < 4; ++k) corner[4 * g + k] = ms.j_corner[4 * j + k];
    for (int end = 0; end < 2; ++end) {
      const idx c = m.fseg_node[2 * g + end];
      const idx v = m.fnode_vertex[c];
      if (m.tri_vertex[ms.j_corner[4 * j]] == v) end_node[2 * j] = c;
      if (m.tri_vertex[ms.j_corner[4 * j + 1]] == v) end_node[2 * j + 1] = c;
    }
  }
  fr.link_corner = Array<idx, B>("fracture_flow", corner);
  fr.aperture0 = Array<real, B>("fracture_flow", fs.aperture0);
  fr.permeability = Array<real, B>("fracture_flow", fs.permeability);
  fr.conductive = Array<std::int8_t, B>("fracture_flow", fs.conductive);
  fr.aperture = Array<real, B>("fracture_flow", fs.aperture0);
  fr.fluid = Array<real, B>("fracture_flow", static_cast<idx>(fs.volume.size()));
  fr.link_joint = Array<idx, B>("fracture_flow", joint);
  fr.dormant = Array<std::int8_t, B>("fracture_flow", dormant);
  fr.viscosity = m.params.viscosity;
  if (s.pore) {  // exchange with the faces' pore nodes: off on intact path segments, meaned over substeps
    fr.exchange0 = Array<real, B>("fracture_flow", fs.exchange);
    fr.ex_step = Array<real, B>("fracture_flow", 4 * ns);
  }
  s.mech->j_end_fnode = Array<idx, B>("mechanics", end_node);
  s.mech->j_segment = Array<idx, B>("mechanics", segment);
}

/// The fracture segments' apertures, transmissivities and exchange from the joints' current opening
/// (eq 2), and the nodes' room for fluid from them (eq 3).
template <class B>
void fracture_room(B b, FractureFlowState<B>& fr, MechanicsState<B>& me) {
  coupling::fracture_aperture(b, fr.link(me.j_damage.cspan()), me.x.cspan(), me.y.cspan(), fr.aperture.span(),
                              fr.transmissivity.span(), fr.exchange.span());
  coupling::fracture_volume(b, fr.seg_begin.cspan(), fr.seg.cspan(), fr.length.cspan(), fr.aperture.cspan(),
                            fr.conductive.cspan(), fr.volume.span());
}

/// Makes the coupled flow state match the solid's current positions and damage (at the start, and after
/// a restart has loaded them): fracture apertures, transmissivities, node volumes and the fluid they hold
/// at their pressures, and the triangle areas the pore balance measures its next volume change from.
template <class B>
void sync_coupling(B b, State<B>& s) {
  if (!s.mech) return;
  auto& me = *s.mech;
  if (s.pore) coupling::current_areas(b, me.x.cspan(), me.y.cspan(), me.area_prev.span());
  if (!s.fracture) return;
  auto& fr = *s.fracture;
  fracture_room(b, fr, me);
  fracture_flow::fluid_from_pressure(b, fr.nodes(), fr.bulk_modulus, fr.fluid.span());
}

/// Eq 27 (rock.permeability_beta > 0): keeps k0/mu and sets every triangle's mobility from its current
/// stress and pore pressure (at the start, before the stable steps, and after a restart).
template <class B>
void sync_permeability(B b, State<B>& s, const MechanicsSetup& ms, const Params& p) {
  if (!s.pore || !s.mech || !(p.permeability_beta > 0)) return;
  auto& pr = *s.pore;
  if (pr.mobility0.size() != pr.mobility.size()) pr.mobility0 = Array<real, B>("pore_flow", pr.mobility.download());
  const mechanics::PoreLoad pl{pr.pressure.cspan(), pr.tri_pore.cspan(), p.biot_coefficient};
  coupling::stress_mobility(b, s.mech->triangles(), ms.material, pl,
                            {pr.mobility0.cspan(), p.permeability_beta, p.permeability_modulus, p.poisson_ratio},
                            pr.mobility.span());
}

/// Growth starts from a notch: the fracture-path joints at each injection node are broken at t = 0.
inline void notch_injections(const Model& m, MechanicsSetup& ms) {
  for (idx c : m.inj_node)
    for (idx k = m.fnode_seg_begin[c]; k < m.fnode_seg_begin[c + 1]; ++k) {
      const idx j = m.fseg_joint[m.fnode_seg[k]];
      if (m.joint_kind[j] != static_cast<std::int8_t>(JointKind::Path)) continue;
      ms.j_damage[j] = 1;
      ms.j_break_time[j] = 0;
      ms.j_mode[j] = joints::kPreexisting;
    }
}

template <class B>
void build_pore_groups(const Model& m, State<B>& s);

/// Builds the state: only the modules the scene switches on allocate anything.
template <class B>
State<B> make_state(const Model& m, Setups* su) {
  require_implemented(m.params);
  const Physics& ph = m.params.physics;
  State<B> s;
  if (ph.pore_flow) {
    su->pore = make_pore_setup(m);
    if (ph.fracture_flow) add_exchange_slots(m, su->pore);
    s.pore.emplace(m, su->pore);
  }
  if (ph.fracture_flow) {
    su->fracture = make_fracture_setup(m, ph.pore_flow);
    s.fracture.emplace(m, su->fracture, ph.pore_flow);
  }
  if (ph.mechanics) {
    su->mech = make_mechanics_setup(m);
    if (ph.fracture_flow && ph.fracturing) notch_injections(m, su->mech);
    s.mech.emplace(su->mech);
  }
  if (ph.mechanics && ph.fracture_flow) link_fractures(m, su->mech, su->fracture, s);
  sync_coupling(B{}, s);
  sync_permeability(B{}, s, su->mech, m.params);
  build_pore_groups(m, s);
  return s;
}

template <class B>
void fail_at(const char* module, const char* entity, idx i, double x, double y, real v, double t, long long step,
             ResultsWriter& out, RunReport& rep) {
  char msg[320];
  std::snprintf(msg, sizeof msg, "%s: %s %d at (%.6g, %.6g): pressure %.6g %s at t = %.6g s (step %lld)", module,
                entity, i, x, y, v, is_finite(v) ? "blew up" : "is not finite", t, step);
  rep.status = std::string("failed: ") + msg;
  out.finish({{"steps", double(step)}, {"time", t}}, {{"status", rep.status}});
  throw Error(msg);
}

/// Mechanics fields of one output (schema.hpp names): displacements and velocities per corner, stress per
/// triangle, joint state, and the reaction of each mechanical [[boundary]] entry.
template <class B>
void write_mechanics(B b, MechanicsState<B>& me, const MechanicsSetup& su, const Model& m, mechanics::PoreLoad pl,
                     std::map<std::string, std::vector<double>>& f) {
  auto x = me.x.download(), y = me.y.download();
  for (std::size_t c = 0; c < x.size(); ++c) {
    x[c] -= su.x0[c];
    y[c] -= su.y0[c];
  }
  f[schema::kDisplacementX] = std::move(x);
  f[schema::kDisplacementY] = std::move(y);
  f[schema::kVelocityX] = me.vx.download();
  f[schema::kVelocityY] = me.vy.download();
  mechanics::element_stress(b, me.triangles(), su.material, pl, me.stress.span());
  const auto s = me.stress.download();
  const std::size_t ne = s.size() / 3;
  std::vector<double> sxx(ne), syy(ne), sxy(ne);
  for (std::size_t e = 0; e < ne; ++e) {
    sxx[e] = s[3 * e];
    syy[e] = s[3 * e + 1];
    sxy[e] = s[3 * e + 2];
  }
  f[schema::kStressXX] = std::move(sxx);
  f[schema::kStressYY] = std::move(syy);
  f[schema::kStressXY] = std::move(sxy);
  f[schema::kDamage] = me.j_damage.download();
  f[schema::kBreakTime] = me.j_break_time.download();
  const auto mode = me.j_mode.download();
  f[schema::kBreakMode] = std::vector<double>(mode.begin(), mode.end());
  f[schema::kSlip] = me.j_slip.download();
  f[schema::kJointWork] = me.j_work.download();
  const auto r = me.b_reaction.download();
  std::vector<double> force(2 * static_cast<std::size_t>(m.n_mech_bc()), 0.0);
  for (std::size_t k = 0; k < su.b_entry.size(); ++k)
    if (su.b_entry[k] >= 0) {
      force[2 * su.b_entry[k]] += r[2 * k];
      force[2 * su.b_entry[k] + 1] += r[2 * k + 1];
    }
  f[schema::kBoundaryForce] = std::move(force);
}

/// The pore pressure acting on the triangles when pore flow and mechanics are both on (eq 25-26).
template <class B>
mechanics::PoreLoad pore_load(State<B>& st, const Params& p) {
  if (!st.pore || !st.mech) return {};
  return {st.pore->pressure.cspan(), st.pore->tri_pore.cspan(), p.biot_coefficient};
}

/// Eq 20: groups of pore nodes joined across the intact joints of fracture paths (the mesher splits the
/// pore nodes along paths when pore flow, mechanics and fracturing are on). Built on the host from the
/// joints' damage; a group with a fixed member takes its value (pore_flow::equalize_groups).
template <class B>
void build_pore_groups(const Model& m, State<B>& s) {
  if (!s.pore || !s.mech) return;
  auto& pr = *s.pore;
  const std::vector<real> damage = s.mech->j_damage.download();  // transfer: once per change of breakage
  const idx np = m.n_pore();
  std::vector<idx> parent(np);
  for (idx k = 0; k < np; ++k) parent[k] = k;
  auto find = [&](idx k) {
    while (parent[k] != k) k = parent[k] = parent[parent[k]];
    return k;
  };
  bool any = false;
  idx broken = 0;
  for (idx j = 0; j < m.n_joints(); ++j) {
    broken += damage[j] >= 1;
    if (m.joint_kind[j] != static_cast<std::int8_t>(JointKind::Path) || damage[j] >= 1) continue;
    const idx e0 = m.joint_tri[2 * j], k0 = m.joint_edge[2 * j], e1 = m.joint_tri[2 * j + 1];
    for (int end = 0; end < 2; ++end) {
      const idx v = m.tri_vertex[3 * e0 + (k0 + end) % 3];
      idx a = m.tri_pore[3 * e0 + (k0 + end) % 3], b = -1;
      for (int c = 0; c < 3; ++c)
        if (m.tri_vertex[3 * e1 + c] == v) b = m.tri_pore[3 * e1 + c];
      if (b < 0 || a == b) continue;
      a = find(a);
      b = find(b);
      if (a != b) {
        parent[std::max(a, b)] = std::min(a, b);
        any = true;
      }
    }
  }
  pr.grouped_broken = broken;
  std::vector<idx> begin{0}, node;
  if (any) {
    std::vector<std::vector<idx>> members(np);
    for (idx k = 0; k < np; ++k) members[find(k)].push_back(k);
    for (idx r = 0; r < np; ++r) {
      if (members[r].size() < 2) continue;
      node.insert(node.end(), members[r].begin(), members[r].end());
      begin.push_back(static_cast<idx>(node.size()));
    }
  }
  if (begin.size() < 2) begin.clear();
  pr.group_begin = Array<idx, B>("pore_flow", begin);
  pr.group_node = Array<idx, B>("pore_flow", node);
}

/// The fracture exchange the pore step must allow for: with mechanics, the set-up exchange of every
/// segment, intact path segments included (they start exchanging when their joint breaks).
template <class B>
Span<const real> pore_exchange(State<B>& st) {
  if (!st.fracture) return {};
  if (st.fracture->exchange0.size() > 0) return st.fracture->exchange0.cspan();
  return st.fracture->exchange.cspan();
}

/// Broken joints (damage 1) now.
template <class B>
idx count_broken(B b, MechanicsState<B>& me) {
  const Span<const real> d = me.j_damage.cspan();
  return static_cast<idx>(reduce_sum(b, d.size, HFDEM_LAMBDA(idx j) { return d[j] >= 1 ? 1.0 : 0.0; }));
}

/// New contact candidates at the current positions (host grid search, contact_search.cpp).
template <class B>
void search_contacts(B b, MechanicsState<B>& me, const MechanicsSetup& su, const Model& m) {
  const auto x = me.x.download(), y = me.y.download();  // transfer: contact search
  const ContactList cl = find_contacts(m, su, x, y, me.j_damage.download(), su.skin);
  const bool any = !cl.node.empty();
  me.c_node = Array<idx, B>("mechanics", cl.node);
  me.c_e0 = Array<idx, B>("mechanics", cl.e0);
  me.c_e1 = Array<idx, B>("mechanics", cl.e1);
  me.c_tri_row = Array<idx, B>("mechanics", any ? cl.tri_row : std::vector<idx>());
  me.c_row_begin = Array<idx, B>("mechanics", cl.row_begin);
  me.c_slot = Array<idx, B>("mechanics", cl.slot);
  me.c_force = Array<real, B>("mechanics", static_cast<idx>(6 * cl.node.size()));
  me.x_search = Array<real, B>("mechanics", x);
  me.y_search = Array<real, B>("mechanics", y);
  me.searched_broken = count_broken(b, me);
  ++me.searches;
}

/// Stops the run with `msg`: the results keep every output so far and say why.
inline void fail_with(const std::string& msg, double t, long long step, ResultsWriter& out, RunReport& rep) {
  rep.status = "failed: " + msg;
  out.finish({{"steps", double(step)}, {"time", t}}, {{"status", rep.status}});
  throw Error(msg);
}

/// Checks the solid: finite, bounded velocities and positions, no inverted triangle.
template <class B>
void check_mechanics(B b, MechanicsState<B>& me, const MechanicsSetup& su, double t, long long step,
                     ResultsWriter& out, RunReport& rep) {
  auto tri = me.triangles();
  char msg[320];
  const real vlim = su.wave_speed, xlim = su.coord_scale + 10 * su.extent;
  const Span<const real> vals[4] = {me.vx.cspan(), me.vy.cspan(), me.x.cspan(), me.y.cspan()};
  const char* names[4] = {"velocity x", "velocity y", "position x", "position y"};
  for (int k = 0; k < 4; ++k) {
    const idx bad = first_bad_value(b, vals[k], k < 2 ? vlim : xlim);
    if (bad < 0) continue;
    const idx e = bad / 3;
    const real v = (k == 0 ? me.vx : k == 1 ? me.vy : k == 2 ? me.x : me.y).download()[bad];
    std::snprintf(msg, sizeof msg,
                  "mechanics: triangle %d corner %d at (%.6g, %.6g): %s %.6g %s at t = %.6g s (step %lld); "
                  "lower time.dt_safety or raise the damping",
                  e, bad % 3, su.x0[bad], su.y0[bad], names[k], v,
                  is_finite(v) ? (k < 2 ? "exceeds the P-wave speed (blow-up)" : "left the domain (blow-up)")
                               : "is not finite",
                  t, step);
    fail_with(msg, t, step, out, rep);
  }
  const idx inv = mechanics::first_inverted(b, tri);
  if (inv >= 0) {
    const real cx = (su.x0[3 * inv] + su.x0[3 * inv + 1] + su.x0[3 * inv + 2]) / 3;
    const real cy = (su.y0[3 * inv] + su.y0[3 * inv + 1] + su.y0[3 * inv + 2]) / 3;
    std::snprintf(msg, sizeof msg, "mechanics: triangle %d at (%.6g, %.6g) is inverted (det F <= 0) at t = %.6g s (step %lld)",
                  inv, cx, cy, t, step);
    fail_with(msg, t, step, out, rep);
  }
}

template <class B>
RunReport run(B b, const Model& m, const RunOptions& o) {
  using detail::Clock;
  const auto t_start = Clock::now();
  const Params& p = m.params;
  RunReport rep;
  Setups su;
  State<B> st = make_state<B>(m, &su);
  const real rho_g = p.physics.gravity ? p.fluid_density * pore_flow::kGravity : 0.0;
  const Span<const real> no_real{};

  // Stable steps (each module its own criterion), reported at start.
  real dt = 1e300;
  real frac_step = 1e300;  // stable step of fracture flow (subcycled when coupled to mechanics)
  real pore_step = 1e300;  // stable step of pore flow (subcycled when faster than mechanics)
  long long pore_sub = 1, pore_substeps = 0;
  long long frac_substeps = 0;
  std::optional<ImplicitFractureFlow> implicit;  // time.fracture_flow = "implicit"
  if (st.pore) {
    const Span<const real> seg_ex = pore_exchange(st);
    const real c = pore_flow::critical_dt(b, st.pore->triangles(), st.pore->nodes(), st.pore->q_corner.span(), seg_ex,
                                          st.pore->dt_node.span());
    rep.critical_dt["pore_flow"] = c;
    pore_step = p.dt_safety * c;
    if (!st.mech) dt = std::fmin(dt, pore_step);  // with mechanics: subcycled inside the solid's step
  }
  if (st.fracture) {
    const real c = fracture_flow::critical_dt(b, st.fracture->nodes(), st.fracture->segments(),
                                              st.fracture->bulk_modulus, st.fracture->dt_node.span());
    rep.critical_dt["fracture_flow"] = c;
    frac_step = p.dt_safety * c;
    if (!st.mech) dt = std::fmin(dt, frac_step);  // with mechanics: subcycled inside the solid's step
  }
  if (st.mech) {
    rep.critical_dt["mechanics"] = su.mech.critical_dt;
    dt = std::fmin(dt, p.dt_safety * su.mech.critical_dt);
  }
  if (!(dt < 1e299)) dt = p.output_interval;  // nothing limits the step (e.g. impermeable matrix)
  rep.dt = dt;
  auto pore_substeps_for = [&](real step) {
    const double n = std::ceil(dt / step - 1e-9);
    return n > 1 ? static_cast<long long>(std::fmin(n, 1e18)) : 1LL;
  };
  if (st.pore && st.mech) pore_sub = pore_substeps_for(pore_step);
  if (pore_sub > 100000)
    throw Error("pore_flow: its stable step " + std::to_string(pore_step / p.dt_safety) + " s would need " +
                std::to_string(pore_sub) + " substeps per mechanics step; the matrix is too permeable for this mesh");
  if (pore_sub > 1 && st.fracture) {
    // The exchange is taken once per mechanics step: it must be stable at that step on its own.
    const real c = pore_flow::exchange_critical_dt(b, st.pore->nodes(), pore_exchange(st), st.pore->dt_node.span());
    if (p.dt_safety * c < dt * (1 - 1e-9))
      throw Error("pore_flow: the exchange with the fractures needs a step of " + std::to_string(c) +
                  " s, below the mechanics step " + std::to_string(dt) +
                  " s, and is not subcycled; lower the fractures' exchange (exchange_coefficient or normal_permeability)");
  }

  ResultsWriter out(o.results_path, o.model_path, o.restart_path);
  const bool restart = !o.restart_path.empty();
  if (restart) {
    // transfer: load of the stopped run's last state
    auto field = [&](const char* name, std::size_t n) -> const std::vector<double>& {
      auto it = o.restart_fields.find(name);
      if (it == o.restart_fields.end() || it->second.size() != n)
        throw Error(o.restart_path + ": last output has no usable " + name + " to restart from");
      return it->second;
    };
    if (st.pore) {
      st.pore->pressure.upload(field(schema::kPorePressure, m.n_pore()));
      st.pore->check.upload(field(schema::kPorePressure, m.n_pore()));
    }
    if (st.fracture) {
      st.fracture->pressure.upload(field(schema::kFracturePressure, m.n_fnodes()));
      st.fracture->check.upload(field(schema::kFracturePressure, m.n_fnodes()));
    }
    if (st.mech) {
      auto& me = *st.mech;
      const std::size_t nc = su.mech.x0.size(), nj = static_cast<std::size_t>(m.n_joints());
      std::vector<real> x = field(schema::kDisplacementX, nc), y = field(schema::kDisplacementY, nc);
      for (std::size_t c = 0; c < nc; ++c) {
        x[c] += su.mech.x0[c];
        y[c] += su.mech.y0[c];
      }
      me.x.upload(x);
      me.y.upload(y);
      me.vx.upload(field(schema::kVelocityX, nc));
      me.vy.upload(field(schema::kVelocityY, nc));
      me.j_damage.upload(field(schema::kDamage, nj));
      me.j_break_time.upload(field(schema::kBreakTime, nj));
      me.j_slip.upload(field(schema::kSlip, 2 * nj));
      me.j_work.upload(field(schema::kJointWork, nj));
      const auto& mode = field(schema::kBreakMode, nj);
      me.j_mode.upload(std::vector<std::int8_t>(mode.begin(), mode.end()));
      sync_coupling(b, st);
      sync_permeability(b, st, su.mech, p);
      build_pore_groups(m, st);
      // The fluid held by cavitated (partly filled) fracture nodes is not in their pressure.
      if (st.fracture) st.fracture->fluid.upload(field(schema::kFractureFluid, m.n_fnodes()));
      if (st.pore && p.permeability_beta > 0) {  // eq 27: the restart state's mobilities set the substeps
        const real c = pore_flow::critical_dt(b, st.pore->triangles(), st.pore->nodes(), st.pore->q_corner.span(),
                                              pore_exchange(st), st.pore->dt_node.span());
        pore_sub = std::max(pore_sub, pore_substeps_for(p.dt_safety * c));
      }
    }
    rep.steps = o.restart_step;
  }
  if (!o.quiet)
    for (const auto& [mod, c] : rep.critical_dt)
      std::fprintf(stderr, "hfdem-solve: %s: critical step %.4g s (safety %.2f)\n", mod.c_str(), c, p.dt_safety);
  if (st.mech && su.mech.contact) search_contacts(b, *st.mech, su.mech, m);
  if (st.pore && st.mech && pore_sub > 1 && !o.quiet)
    std::fprintf(stderr, "hfdem-solve: pore_flow: subcycled %lld times inside each mechanics step\n", pore_sub);
  if (st.mech && st.fracture && !o.quiet)
    std::fprintf(stderr, p.fracture_implicit
                             ? "hfdem-solve: fracture_flow: implicit (backward Euler), one solve per mechanics step\n"
                             : "hfdem-solve: fracture_flow: subcycled inside each mechanics step at its own step, "
                               "re-evaluated every step from the apertures\n");
  if (st.mech && !o.quiet)
    std::fprintf(stderr,
                 "hfdem-solve: mechanics: P-wave speed %.4g m/s, smallest height %.4g m, element / joint frequency "
                 "%.4g / %.4g 1/s, damping %.4g Pa s\n",
                 su.mech.wave_speed, su.mech.min_height, su.mech.omega_element, su.mech.omega_joint,
                 su.mech.material.eta);
  double t_out = 0;
  // `next_out` is the next regular output time, stored with each output so that a restart continues
  // with exactly the same steps.
  auto write = [&](double t, double next_out) {
    const auto t0 = Clock::now();
    std::map<std::string, std::vector<double>> f;
    if (st.pore) f[schema::kPorePressure] = st.pore->pressure.download();  // transfer: output time
    if (st.fracture) f[schema::kFracturePressure] = st.fracture->pressure.download();  // transfer: output time
    if (st.mech) write_mechanics(b, *st.mech, su.mech, m, pore_load(st, p), f);  // transfer: output time
    if (st.mech && st.fracture) {
      f[schema::kAperture] = st.fracture->aperture.download();
      f[schema::kFractureFluid] = st.fracture->fluid.download();
    }
    if (!o.fields.empty())
      for (auto it = f.begin(); it != f.end();)
        it = std::find(o.fields.begin(), o.fields.end(), it->first) == o.fields.end() ? f.erase(it) : std::next(it);
    out.write_output(t, rep.steps, next_out, f);
    t_out += detail::seconds_since(t0);
  };
  if (!restart) write(0.0, p.output_interval);

  std::map<std::string, double> extra;
  const bool direct = p.steady && o.steady_route == "direct" && !p.physics.mechanics;
  if (direct) {
    const auto t0 = Clock::now();
    const SteadyResult sr = solve_steady(m, st.pore ? &su.pore : nullptr, st.fracture ? &su.fracture : nullptr, rho_g);
    if (st.pore) st.pore->pressure.upload(sr.pore);  // transfer: load of the steady solution
    if (st.fracture) st.fracture->pressure.upload(sr.fracture);
    rep.module_seconds["steady_solve"] = detail::seconds_since(t0);
    rep.converged = true;
    rep.route = sr.method;
    rep.time = p.t_end;
    rep.status = "steady";
    extra["steady_unknowns"] = sr.unknowns;
    extra["steady_residual"] = sr.residual;
    if (!o.quiet)
      std::fprintf(stderr, "hfdem-solve: steady state by %s: %d unknowns, residual %.2e, %.3f s\n",
                   sr.method.c_str(), sr.unknowns, sr.residual, rep.module_seconds["steady_solve"]);
    write(p.t_end, p.t_end);
  } else {
    // A steady scene marched explicitly takes local pseudo-time steps (each node dt_safety times its own
    // stable step: a damped Jacobi iteration with the same fixed point); a transient one the global step.
    const bool local = p.steady;
    rep.route = local ? "explicit, local pseudo-time steps" : "explicit";
    if (!o.quiet) std::fprintf(stderr, "hfdem-solve: %s, step %.4g s\n", rep.route.c_str(), dt);
    if (local) {
      // A node coupled to nothing has no pseudo-time step; with an inflow it has no steady state either.
      auto refuse = [&](const std::vector<real>& dtn, const std::vector<real>& inflow, const std::vector<std::int8_t>& fixed,
                        const char* what, const std::vector<std::int32_t>& vertex) {
        for (std::size_t k = 0; k < dtn.size(); ++k)
          if (!fixed[k] && !(dtn[k] < 1e299) && inflow[k] != 0)
            throw Error(std::string("steady: ") + what + " " + std::to_string(k) + " at (" +
                        std::to_string(m.vx[vertex[k]]) + ", " + std::to_string(m.vy[vertex[k]]) +
                        ") takes an inflow but is coupled to nothing (zero permeability?): it has no steady state");
      };
      if (st.pore) refuse(st.pore->dt_node.download(), su.pore.inflow, su.pore.fixed, "pore node", m.pore_vertex);
      if (st.fracture)
        refuse(st.fracture->dt_node.download(), su.fracture.inflow, su.fracture.fixed, "fracture node", m.fnode_vertex);
    }
    const Span<const real> pore_dt = local && st.pore ? Span<const real>(st.pore->dt_node.cspan()) : no_real;
    const Span<const real> frac_dt = local && st.fracture ? Span<const real>(st.fracture->dt_node.cspan()) : no_real;
    const double t_end = p.t_end;
    const double eps = 1e-12 * t_end;
    double t = restart ? o.restart_time : 0, next_out = restart ? o.restart_next_output : p.output_interval;
    double t_check = t;
    real local_span = 0;  // sum of step factors since the last check (local steps)
    const long long check_every = 64;
    double rate = INFINITY;
    double t_pore = 0, t_frac = 0, t_mech = 0;
    const bool frac_mech = st.fracture && st.mech;  // apertures follow the joints: steps re-checked
    if (frac_mech && p.fracture_implicit) implicit.emplace(m, su.fracture, st.fracture->bulk_modulus);
    Progress bar(o.progress, t_end);
    bool wrote_last = true;
    const real scale = std::fmax(st.pore ? su.pore.pressure_scale : 0.0, st.fracture ? su.fracture.pressure_scale : 0.0);
    while (t < t_end - eps) {
      const double h = std::fmin(dt, std::fmin(next_out, t_end) - t);
      const real step_factor = local ? p.dt_safety * h / dt : h;  // local: fraction of each node's own step
      local_span += step_factor;
      auto t0 = Clock::now();
      if (st.pore)
        pore_flow::compute_inflow(b, st.pore->triangles(), st.pore->nodes().pressure, st.pore->q_corner.span(), rho_g);
      if (st.fracture) {
        fence(b);
        t_pore += detail::seconds_since(t0);
        t0 = Clock::now();
        auto& fr = *st.fracture;
        const Span<const real> pp = st.pore ? Span<const real>(st.pore->pressure.cspan()) : no_real;
        if (!frac_mech) {  // coupled: after the solid has moved (below)
          fracture_flow::segment_fluxes(b, fr.segments(), fr.pressure.cspan(), pp, fr.q.span(), fr.ex.span());
          fracture_flow::update_pressure(b, fr.nodes(), fr.segments(), fr.q.cspan(), fr.ex.cspan(), fr.bulk_modulus,
                                         step_factor, frac_dt);
        }
        fence(b);
        t_frac += detail::seconds_since(t0);
        t0 = Clock::now();
      }
      if (st.mech) {
        t0 = Clock::now();
        auto& me = *st.mech;
        const joints::FluidLoad fluid =
            frac_mech ? joints::FluidLoad{me.j_end_fnode.cspan(), st.fracture->pressure.cspan(), me.j_segment.cspan(),
                                          st.fracture->aperture.cspan()}
                      : joints::FluidLoad{};
        joints::forces(b, me.joints(), me.x.cspan(), me.y.cspan(), me.vx.cspan(), me.vy.cspan(), me.materials.cspan(),
                       su.mech.loading, t, h, me.j_force.span(), fluid);
        if (me.c_node.size() > 0)
          contact::forces(b, me.pairs(), me.x.cspan(), me.y.cspan(), me.vx.cspan(), me.vy.cspan(), me.mass.cspan(),
                          su.mech.contact_params, h);
        mechanics::step(b, me.triangles(), me.boundary(), me.j_force.cspan(), me.gather(), pore_load(st, p),
                        su.mech.material, su.mech.gravity_y, su.mech.mass_damping, h);
        if (st.pore)  // eq 11: the step's volume change of each triangle leaves its corners' pore nodes
          coupling::volume_change(b, me.x.cspan(), me.y.cspan(), me.area_prev.span(), p.biot_coefficient, h,
                                  st.pore->q_corner.span(), me.volume_rate.span());
        if (st.pore && p.permeability_beta > 0)  // eq 27, for the next step's pore fluxes
          coupling::stress_mobility(b, me.triangles(), su.mech.material, pore_load(st, p),
                                    {st.pore->mobility0.cspan(), p.permeability_beta, p.permeability_modulus,
                                     p.poisson_ratio},
                                    st.pore->mobility.span());
        fence(b);
        t_mech += detail::seconds_since(t0);
        t0 = Clock::now();
      }
      if (frac_mech) {
        // Aperture from the joints' opening (eq 2), the nodes' new room and its pressure (eq 3), then the update.
        auto& fr = *st.fracture;
        auto& me = *st.mech;
        fracture_room(b, fr, me);
        fracture_flow::pressure_from_fluid(b, fr.nodes(), fr.bulk_modulus, fr.fluid.cspan());
        if (implicit) {  // transfer: the fracture network's state, once per step (small next to the solid)
          std::vector<real> fluid = fr.fluid.download(), pf = fr.pressure.download(), ex;
          if (st.pore) {
            implicit->step(h, fr.transmissivity.download(), fr.volume.download(), fluid, pf, fr.exchange.download(),
                           st.pore->pressure.download(), &ex);
            fr.ex_step.upload(ex);
          } else {
            implicit->step(h, fr.transmissivity.download(), fr.volume.download(), fluid, pf);
          }
          fr.fluid.upload(fluid);
          fr.pressure.upload(pf);
          ++frac_substeps;
          fence(b);
          t_frac += detail::seconds_since(t0);
          t0 = Clock::now();
        }
      }
      if (frac_mech && !implicit) {
        auto& fr = *st.fracture;
        // Subcycles at the fracture's own stable step for the new apertures (cubic law: V / T ~ 1/a^2).
        frac_step = p.dt_safety * fracture_flow::critical_dt(b, fr.nodes(), fr.segments(), fr.bulk_modulus,
                                                             fr.dt_node.span());
        rep.critical_dt["fracture_flow"] = std::fmin(rep.critical_dt["fracture_flow"], frac_step / p.dt_safety);
        const double subs = std::ceil(h / frac_step - 1e-9);
        if (!(subs <= 1e5)) {
          char msg[320];
          std::snprintf(msg, sizeof msg,
                        "fracture_flow: its stable step %.3g s would need %.3g substeps per mechanics step at t = %.6g s "
                        "(step %lld); the apertures grew too fast or fluid.bulk_modulus is too stiff for this mesh",
                        frac_step / p.dt_safety, subs, t, rep.steps);
          fail_with(msg, t, rep.steps, out, rep);
        }
        const long long n_sub = std::max(1LL, static_cast<long long>(subs));
        const real h_sub = h / n_sub;
        const Span<const real> pp = st.pore ? Span<const real>(st.pore->pressure.cspan()) : no_real;
        for (long long k = 0; k < n_sub; ++k) {
          fracture_flow::segment_fluxes(b, fr.segments(), fr.pressure.cspan(), pp, fr.q.span(), fr.ex.span(), true);
          if (st.pore) fracture_flow::add_exchange(b, fr.ex.cspan(), 1.0 / n_sub, k == 0, fr.ex_step.span());
          fracture_flow::update_fluid(b, fr.nodes(), fr.segments(), fr.q.cspan(), fr.ex.cspan(), fr.bulk_modulus,
                                      h_sub, fr.fluid.span());
        }
        frac_substeps += n_sub;
        fence(b);
        t_frac += detail::seconds_since(t0);
        t0 = Clock::now();
      }
      if (st.pore) {
        // Exchange with the fractures: this step's fluxes, or their mean over the substeps when coupled.
        const Span<const real> ex = !st.fracture ? no_real
                                    : frac_mech  ? Span<const real>(st.fracture->ex_step.cspan())
                                                 : Span<const real>(st.fracture->ex.cspan());
        // Subcycled when its step is below the solid's: later substeps recompute the corner inflows and take
        // the step's volume change and exchange again.
        for (long long k = 0; k < pore_sub; ++k) {
          if (k > 0) {
            pore_flow::compute_inflow(b, st.pore->triangles(), st.pore->nodes().pressure, st.pore->q_corner.span(),
                                      rho_g);
            if (st.mech) coupling::add_volume_change(b, st.mech->volume_rate.cspan(), st.pore->q_corner.span());
          }
          pore_flow::update_pressure(b, st.pore->nodes(), st.pore->q_corner.cspan(), ex, step_factor / pore_sub,
                                     pore_dt);
          pore_flow::equalize_groups(b, st.pore->nodes(), st.pore->group_begin.cspan(), st.pore->group_node.cspan());
        }
        pore_substeps += pore_sub;
        fence(b);
        t_pore += detail::seconds_since(t0);
      }
      t += h;
      ++rep.steps;
      wrote_last = false;
      const bool at_output = t >= next_out - eps;
      if (rep.steps % check_every == 0 || at_output || t >= t_end - eps) {
        const real limit = 1e6 * scale;
        if (st.pore) {
          const idx bad = first_bad_value(b, st.pore->pressure.cspan(), limit);
          if (bad >= 0) {
            const idx v = m.pore_vertex[bad];
            fail_at<B>("pore_flow", "pore node", bad, m.vx[v], m.vy[v], st.pore->pressure.download()[bad], t,
                       rep.steps, out, rep);
          }
        }
        if (frac_mech) {  // a cavitated node draining below empty (gravity, or into a pore node under suction)
          const Span<const real> fl = st.fracture->fluid.cspan();
          const real lowest = reduce_min(b, fl.size, 0.0, HFDEM_LAMBDA(idx c) { return fl[c]; });
          if (lowest < 0) {
            const std::vector<real> f = st.fracture->fluid.download();  // transfer: failure report only
            const idx c = static_cast<idx>(std::min_element(f.begin(), f.end()) - f.begin());
            const idx v = m.fnode_vertex[c];
            char msg[320];
            std::snprintf(msg, sizeof msg,
                          "fracture_flow: fracture node %lld at (%.6g, %.6g) holds %.3g m^2 of fluid, below empty, at "
                          "t = %.6g s (step %lld): a dry node kept draining (gravity, or a pore node under suction)",
                          static_cast<long long>(c), m.vx[v], m.vy[v], f[c], t, rep.steps);
            fail_with(msg, t, rep.steps, out, rep);
          }
        }
        if (st.fracture) {
          const idx bad = first_bad_value(b, st.fracture->pressure.cspan(), limit);
          if (bad >= 0) {
            const idx v = m.fnode_vertex[bad];
            fail_at<B>("fracture_flow", "fracture node", bad, m.vx[v], m.vy[v], st.fracture->pressure.download()[bad],
                       t, rep.steps, out, rep);
          }
        }
        if (st.pore && st.mech && p.permeability_beta > 0) {
          // Eq 27 changes k: the pore step must stay above the run's step.
          const Span<const real> seg_ex = pore_exchange(st);
          const real c = pore_flow::critical_dt(b, st.pore->triangles(), st.pore->nodes(), st.pore->q_corner.span(),
                                                seg_ex, st.pore->dt_node.span());
          rep.critical_dt["pore_flow"] = std::fmin(rep.critical_dt["pore_flow"], c);
          pore_sub = std::max(pore_sub, pore_substeps_for(p.dt_safety * c));
          if (pore_sub > 100000) {
            char msg[320];
            std::snprintf(msg, sizeof msg,
                          "pore_flow: permeability from stress (eq 27) raised k until the pore step %.3g s would need "
                          "%lld substeps per mechanics step at t = %.6g s (step %lld); lower rock.permeability_beta",
                          c, pore_sub, t, rep.steps);
            fail_with(msg, t, rep.steps, out, rep);
          }
        }
        if (st.pore && st.mech && st.pore->group_begin.size() > 0 && count_broken(b, *st.mech) != st.pore->grouped_broken)
          build_pore_groups(m, st);  // eq 20: a path joint broke, its faces' pore nodes part
        if (st.mech) {
          auto& me = *st.mech;
          check_mechanics(b, me, su.mech, t, rep.steps, out, rep);
          if (su.mech.contact &&
              (mechanics::max_moved(b, me.x.cspan(), me.y.cspan(), me.x_search.cspan(), me.y_search.cspan()) >
                   0.5 * su.mech.skin ||
               count_broken(b, me) != me.searched_broken))
            search_contacts(b, me, su.mech, m);
        }
        if (p.steady && t > t_check) {
          // Largest |dp/dt| / scale: over the elapsed time, or over each node's own pseudo-time.
          real change = 0;
          if (st.pore)
            change = std::fmax(change, pore_flow::max_relative_change(b, st.pore->nodes(), st.pore->check.span(),
                                                                      scale, pore_dt, local_span));
          if (st.fracture)
            change = std::fmax(change, fracture_flow::max_relative_change(b, st.fracture->nodes(),
                                                                          st.fracture->check.span(), scale, frac_dt,
                                                                          local_span));
          rate = change;  // steady scenes march with local steps: change is already per unit pseudo-time
          local_span = 0;
          t_check = t;
          if (rate < p.steady_tolerance) rep.converged = true;
        }
        bar.update(t, rep.steps, p.steady ? rate : -1);
      }
      if (at_output) {
        next_out += p.output_interval;
        write(t, next_out);
        wrote_last = true;
      }
      if (rep.converged) break;
      if (stop_requested() || (o.max_steps > 0 && rep.steps >= o.max_steps)) {
        rep.interrupted = true;
        rep.status = "interrupted";
        break;
      }
    }
    if (!wrote_last) write(t, next_out);
    bar.finish();
    rep.time = t;
    if (st.pore) rep.module_seconds["pore_flow"] = t_pore;
    if (st.fracture) rep.module_seconds["fracture_flow"] = t_frac;
    if (st.mech) rep.module_seconds["mechanics"] = t_mech;
    if (p.steady && !rep.interrupted) rep.status = rep.converged ? "steady" : "not converged";
    extra["steady_rate"] = std::isfinite(rate) ? rate : -1.0;
  }
  rep.outputs = out.outputs();
  rep.module_seconds["output"] = t_out;
  rep.module_seconds["total"] = detail::seconds_since(t_start);
  std::map<std::string, double> nums{{"steps", double(rep.steps)},
                                     {"time", rep.time},
                                     {"dt", dt},
                                     {"converged", rep.converged ? 1.0 : 0.0},
                                     {"threads", double(o.threads)},
                                     {"peak_host_bytes", double(MemoryLedger::peak_host_bytes())},
                                     {"peak_device_bytes", double(MemoryLedger::peak_device_bytes())}};
  if (st.mech) {
    auto& me = *st.mech;
    nums["kinetic_energy"] = mechanics::kinetic_energy(b, me.triangles());
    nums["strain_energy"] = mechanics::strain_energy(b, me.triangles(), su.mech.material);
    const auto d = me.j_damage.download();
    const auto w = me.j_work.download();
    double broken = 0, work = 0;
    for (std::size_t j = 0; j < d.size(); ++j) {
      broken += d[j] >= 1 && m.joint_kind[j] != static_cast<std::int8_t>(JointKind::Fracture);
      work += w[j];
    }
    nums["broken_joints"] = broken;
    nums["joint_work"] = work;
    nums["wave_speed"] = su.mech.wave_speed;
    nums["contact_searches"] = double(me.searches);
    if (st.fracture) nums["fracture_flow_steps"] = double(frac_substeps);
    if (implicit) nums["fracture_implicit_solves"] = double(implicit->solves());
    if (st.pore) nums["pore_flow_steps"] = double(pore_substeps);
    nums["contact_pairs"] = double(me.c_node.size());
    nums["damping"] = su.mech.material.eta;
  }
  nums.insert(extra.begin(), extra.end());
  for (const auto& [k, v] : rep.module_seconds) nums["wall_" + k] = v;
  for (const auto& [k, v] : rep.critical_dt) nums["critical_dt_" + k] = v;
  out.finish(nums, {{"status", rep.status}, {"backend", B::name}, {"route", rep.route}});
  return rep;
}

}  // namespace hfdem
