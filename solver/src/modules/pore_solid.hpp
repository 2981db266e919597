// Coupling of pore flow and the solid (kernels/coupling.hpp): the pore pressure on the triangles (eq 25-26),
// their volume change into the pore nodes (eq 11), stress-dependent permeability (eq 27), and the pore
// nodes split along fracture paths that act as one while the path is intact (eq 20).
#pragma once
#include <algorithm>
#include <vector>

#include "kernels/coupling.hpp"
#include "make_state.hpp"
#include "modules/mechanics.hpp"
#include "modules/module.hpp"
#include "modules/pore_flow.hpp"

namespace hfdem {

/// Eq 20: groups of pore nodes joined across the intact joints of fracture paths (the mesher splits the
/// pore nodes along paths when pore flow, mechanics and fracturing are on). Built on the host from the
/// joints' damage; a group with a fixed member takes its value (pore_flow::equalize_groups).
template <class B>
void build_pore_groups(const Model& m, PoreFlowState<B>& pr, const MechanicsState<B>& me) {
  const std::vector<real> damage = me.j_damage.download();  // transfer: once per change of breakage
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

template <class B>
class PoreSolidCoupling final : public Module<B> {
 public:
  PoreSolidCoupling(B b, const Model& m, const Setups& su, State<B>& st, MechanicsModule<B>& mech,
                    PoreFlowModule<B>& pore)
      : b_(b), m_(m), su_(su.mech), p_(m.params), pr_(*st.pore), me_(*st.mech), mech_(mech) {
    mech.take_pore_load({pr_.pressure.cspan(), pr_.tri_pore.cspan(), p_.biot_coefficient});  // eq 25-26
    pore.take_volume_change(me_.volume_rate.cspan());                                       // eq 11
    if (eq27()) pore.step_follows_permeability();
  }
  const char* name() const override { return "pore_solid"; }

  /// The triangle areas the next volume change is measured from, eq 27's mobilities from the current
  /// stress and pore pressure (k0/mu kept), and the eq 20 groups from the current damage.
  void sync() override {
    coupling::current_areas(b_, me_.x.cspan(), me_.y.cspan(), me_.area_prev.span());
    if (eq27()) {
      if (pr_.mobility0.size() != pr_.mobility.size())
        pr_.mobility0 = Array<real, B>("pore_flow", pr_.mobility.download());
      stress_mobility();
    }
    build_pore_groups(m_, pr_, me_);
  }
  void advance(const StepInfo& s) override {
    // eq 11: the step's volume change of each triangle leaves its corners' pore nodes
    coupling::volume_change(b_, me_.x.cspan(), me_.y.cspan(), me_.area_prev.span(), p_.biot_coefficient, s.h,
                            pr_.q_corner.span(), me_.volume_rate.span());
    if (eq27()) stress_mobility();  // for the next step's pore fluxes
  }
  void check(double, long long, real) override {
    if (pr_.group_begin.size() > 0 && count_broken(b_, me_) != pr_.grouped_broken)
      build_pore_groups(m_, pr_, me_);  // eq 20: a path joint broke, its faces' pore nodes part
  }

 private:
  bool eq27() const { return p_.permeability_beta > 0; }
  void stress_mobility() {
    coupling::stress_mobility(b_, me_.triangles(), su_.material, mech_.pore_load(),
                              {pr_.mobility0.cspan(), p_.permeability_beta, p_.permeability_modulus, p_.poisson_ratio},
                              pr_.mobility.span());
  }
  B b_;
  const Model& m_;
  const MechanicsSetup& su_;
  const Params& p_;
  PoreFlowState<B>& pr_;
  MechanicsState<B>& me_;
  MechanicsModule<B>& mech_;
};

}  // namespace hfdem
