// Allocation of a run's state: only the modules the scene switches on hold arrays (state.hpp).
#pragma once
#include <algorithm>
#include <vector>

#include "error.hpp"
#include "model.hpp"
#include "state.hpp"

namespace hfdem {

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
  if (m.params.fluid_wall_implicit) {
    std::vector<std::int8_t> end0(ns);
    for (idx g = 0; g < ns; ++g) end0[g] = end_node[2 * m.fseg_joint[g]] == m.fseg_node[2 * g] ? 0 : 1;
    fr.end0 = Array<std::int8_t, B>("fracture_flow", end0);
    fr.open_end = Array<real, B>("fracture_flow", 2 * ns);
  }
  s.mech->j_end_fnode = Array<idx, B>("mechanics", end_node);
  s.mech->j_segment = Array<idx, B>("mechanics", segment);
}

/// Growth starts from a notch: the fracture-path joints at each injection node are broken at t = 0.
/// With growth anywhere, an injection on a [[fracture]] (a starter: a perforation, a notch) starts from
/// that fracture alone, so the rock joints around its node stay intact.
inline void notch_injections(const Model& m, MechanicsSetup& ms) {
  const bool anywhere = !m.path_tensile.empty() && std::none_of(m.joint_kind.begin(), m.joint_kind.end(), [](std::int8_t k) {
    return k == static_cast<std::int8_t>(JointKind::Intact);
  });
  std::vector<idx> at;  // the injection nodes, and every branch node of a junction they belong to
  const std::vector<idx> junction = m.fnode_junction();
  for (idx c : m.inj_node) {
    const idx jj = junction[c];
    std::vector<idx> here;
    if (jj < 0) here.push_back(c);
    else here.assign(m.fjunc_node.begin() + m.fjunc_begin[jj], m.fjunc_node.begin() + m.fjunc_begin[jj + 1]);
    bool on_fracture = false;  // the injection's own node (where its fluid goes) is on a [[fracture]]
    for (idx k = m.fnode_seg_begin[c]; k < m.fnode_seg_begin[c + 1]; ++k)
      on_fracture |= m.joint_kind[m.fseg_joint[m.fnode_seg[k]]] == static_cast<std::int8_t>(JointKind::Fracture);
    if (!(anywhere && on_fracture)) at.insert(at.end(), here.begin(), here.end());
  }
  for (idx c : at)
    for (idx k = m.fnode_seg_begin[c]; k < m.fnode_seg_begin[c + 1]; ++k) {
      const idx j = m.fseg_joint[m.fnode_seg[k]];
      if (m.joint_kind[j] != static_cast<std::int8_t>(JointKind::Path)) continue;
      ms.j_damage[j] = 1;
      ms.j_break_time[j] = 0;
      ms.j_mode[j] = joints::kPreexisting;
    }
}

/// Allocates the state: only the modules the scene switches on allocate anything. What follows from
/// the state (apertures, areas, eq 27 mobilities, eq 20 groups) is derived by the modules' sync().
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
  return s;
}

}  // namespace hfdem
