// Backward-Euler fracture flow for coupled runs (time.fracture_flow = "implicit"; docs/numerics.md).
// One sparse solve per mechanics step on the host, for either backend. Only the conductive network travels:
// its state is packed on the device into one buffer, downloaded once, solved, and its result uploaded once;
// the lists of what travels are rebuilt when the network changes (a joint breaks into it).
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "backend/array.hpp"
#include "model.hpp"
#include "modules/fracture_flow.hpp"
#include "state.hpp"

namespace hfdem {

/// The active network (ImplicitFractureFlow::set_active): the segments with T > 0 (or exchange > 0, when
/// X is given) and, both ascending, their end nodes and the fixed nodes. `seg_node`: 2 per segment.
void active_network(const std::vector<idx>& seg_node, const std::vector<real>& T, const std::vector<real>& X,
                    const std::vector<std::int8_t>& fixed, std::vector<idx>& segments, std::vector<idx>& nodes);

class ImplicitFractureFlow {
 public:
  ImplicitFractureFlow(const Model& m, const FractureSetup& fs, real bulk_modulus);
  /// Advances the fluid held per node over h with the segments' transmissivity T and the nodes' room V
  /// (eq 1-3, integrated). Nodes whose room exceeds their fluid cavitate at p = 0 (an active set, settled
  /// by repeated solves). Updates `fluid` and `pressure` in place; returns the number of solves.
  /// With pore flow: the segments' exchange h L / 2 per face end and the pore pressures (held over the
  /// step); `ex` gets the exchange fluxes into the pore nodes, 4 per segment as fracture_flow::segment_fluxes.
  /// `face_pressure`: the pore pressure at each exchange slot 4g + 2f + end (face f, segment end).
  /// `junction`: the junctions' conductances per branch node (FractureFlowState::update_junctions), or empty.
  /// Reads and writes only the entries of the active network (set_active; all until it is called).
  int step(real h, const std::vector<real>& transmissivity, const std::vector<real>& volume,
           std::vector<real>& fluid, std::vector<real>& pressure, const std::vector<real>& exchange = {},
           const std::vector<real>& face_pressure = {}, std::vector<real>* ex = nullptr,
           const std::vector<real>& junction = {});
  /// Narrows the solve to these segments (every one with T > 0 or exchange > 0) and nodes (their ends
  /// and the fixed nodes), both ascending: the same system as over all, in the same order.
  void set_active(std::vector<idx> segments, std::vector<idx> nodes);
  long long solves() const { return solves_; }
  /// Solves that had to redo the ordering (the pattern changed: unknowns or conductive segments).
  long long analyses() const { return analyses_; }

 private:
  std::vector<idx> node_;  // 2 per segment
  std::vector<idx> aseg_, anode_;  // the active network
  bool active_set_ = false;
  std::vector<int> uid_;         // per node: its unknown in the current pass, or -1
  std::vector<real> fluid_new_;  // per node: the fluid the fluxes give known nodes
  std::vector<idx> j_begin_, j_node_;  // junctions under the intersection rule
  std::vector<real> length_, head_drop_, inflow_, fixed_value_;
  std::vector<std::int8_t> fixed_;
  std::vector<std::int8_t> cavitated_;
  real bulk_modulus_;
  long long solves_ = 0;
  struct Factor;                    // the sparse LDL^T, kept with the pattern it was ordered for
  std::shared_ptr<Factor> factor_;  // shared by copies: every solve refactorizes, so that is safe
  long long analyses_ = 0;
};

namespace fracture_implicit {

/// What the host solve reads, in one buffer: per active node its fluid, pressure and room; per active
/// segment its transmissivity, then (with pore flow) its exchange and the pore pressure at its 4 slots;
/// then the junctions' conductances. Layout of `buf`: [3 na | sa | sa | 4 sa | nb] (the pore parts empty
/// without pore flow).
template <class B>
void pack(B, Span<const idx> anode, Span<const idx> aseg, Span<const real> fluid, Span<const real> pressure,
          Span<const real> volume, Span<const real> T, Span<const real> X, Span<const idx> face_pore,
          Span<const real> pore, Span<const real> G, Span<real> buf) {
  const idx na = anode.size, sa = aseg.size, nb = G.size;
  const bool with_pore = pore.size > 0;
  const idx seg_width = with_pore ? 6 : 1;
  forall(B{}, na + sa + nb, HFDEM_LAMBDA(idx i) {
    if (i < na) {
      const idx c = anode[i];
      buf[i] = fluid[c];
      buf[na + i] = pressure[c];
      buf[2 * na + i] = volume[c];
    } else if (i < na + sa) {
      const idx k = i - na, g = aseg[k];
      buf[3 * na + k] = T[g];
      if (!with_pore) return;
      buf[3 * na + sa + k] = X[g];
      for (int s = 0; s < 4; ++s) buf[3 * na + 2 * sa + 4 * k + s] = pore[face_pore[4 * g + s]];
    } else {
      buf[3 * na + seg_width * sa + (i - na - sa)] = G[i - na - sa];
    }
  });
}

/// What the host solve returns, from one buffer [2 na | 4 sa]: per active node its fluid and pressure;
/// per active segment (with pore flow) its 4 exchange fluxes.
template <class B>
void unpack(B, Span<const idx> anode, Span<const idx> aseg, Span<const real> buf, Span<real> fluid, Span<real> pressure,
            Span<real> ex) {
  const idx na = anode.size, sa = ex.size > 0 ? aseg.size : 0;
  forall(B{}, na + sa, HFDEM_LAMBDA(idx i) {
    if (i < na) {
      fluid[anode[i]] = buf[i];
      pressure[anode[i]] = buf[na + i];
    } else {
      const idx k = i - na, g = aseg[k];
      for (int s = 0; s < 4; ++s) ex[4 * g + s] = buf[2 * na + 4 * k + s];
    }
  });
}

/// A fingerprint of the active segments (T > 0, or exchange > 0 with pore flow): sum of g + 1 over them.
/// Segments only join the network, so any change of the set changes the sum.
template <class B>
real fingerprint(B b, Span<const real> T, Span<const real> X) {
  const bool with_x = X.size > 0;
  return reduce_sum(b, T.size, HFDEM_LAMBDA(idx g) { return T[g] > 0 || (with_x && X[g] > 0) ? g + 1.0 : 0.0; });
}

template <class B>
void zero(B, Span<real> v) {
  forall(B{}, v.size, HFDEM_LAMBDA(idx k) { v[k] = 0; });
}

}  // namespace fracture_implicit

/// The coupled fracture network advanced by one backward-Euler solve per mechanics step (the checks,
/// fields and exchange of the explicit module; its stable step is reported, not used).
template <class B>
class FractureImplicitModule final : public FractureFlowModule<B> {
 public:
  FractureImplicitModule(B b, const Model& m, const Setups& su, FractureFlowState<B>& fr,
                         const PoreFlowState<B>* pore)
      : FractureFlowModule<B>(b, m, su, fr, pore ? pore->pressure.cspan() : Span<const real>{}, true, false),
        pore_state_(pore),
        solver_(m, su.fracture, fr.bulk_modulus),
        node_(m.fseg_node.begin(), m.fseg_node.end()),
        fixed_(su.fracture.fixed) {
    const std::size_t nc = static_cast<std::size_t>(m.n_fnodes()), ns = static_cast<std::size_t>(m.n_fsegs());
    fluid_.assign(nc, 0.0), p_.assign(nc, 0.0), volume_.assign(nc, 0.0), T_.assign(ns, 0.0);
    if (pore) X_.assign(ns, 0.0), face_p_.assign(4 * ns, 0.0), ex_.assign(4 * ns, 0.0);
  }
  void advance(const StepInfo& s) override {
    auto& fr = this->fr_;
    const B b = this->b_;
    if (this->junctions_) fr.update_junctions(b);
    const Span<const real> X = pore_state_ ? fr.exchange.cspan() : Span<const real>{};
    const real print = fracture_implicit::fingerprint(b, fr.transmissivity.cspan(), X);
    if (print != print_) rebuild(print);
    const Span<const real> pore = pore_state_ ? pore_state_->pressure.cspan() : Span<const real>{};
    const Span<const real> G = this->junctions_ ? fr.j_conductance.cspan() : Span<const real>{};
    fracture_implicit::pack(b, anode_d_.cspan(), aseg_d_.cspan(), fr.fluid.cspan(), fr.pressure.cspan(),
                            fr.volume.cspan(), fr.transmissivity.cspan(), X, fr.face_pore.cspan(), pore, G,
                            in_d_.span());
    const std::vector<real> in = in_d_.download();  // transfer: the active network, once per step
    const std::size_t na = anode_.size(), sa = aseg_.size();
    for (std::size_t i = 0; i < na; ++i) {
      const idx c = anode_[i];
      fluid_[c] = in[i], p_[c] = in[na + i], volume_[c] = in[2 * na + i];
    }
    std::size_t off = 3 * na;
    for (std::size_t k = 0; k < sa; ++k) T_[aseg_[k]] = in[off + k];
    off += sa;
    if (pore_state_) {
      for (std::size_t k = 0; k < sa; ++k) X_[aseg_[k]] = in[off + k];
      off += sa;
      for (std::size_t k = 0; k < sa; ++k)
        for (int q = 0; q < 4; ++q) face_p_[4 * aseg_[k] + q] = in[off + 4 * k + q];
      off += 4 * sa;
    }
    G_.assign(in.begin() + static_cast<std::ptrdiff_t>(off), in.end());
    solver_.step(s.h, T_, volume_, fluid_, p_, X_, face_p_, pore_state_ ? &ex_ : nullptr, G_);
    for (std::size_t i = 0; i < na; ++i) out_[i] = fluid_[anode_[i]], out_[na + i] = p_[anode_[i]];
    if (pore_state_)
      for (std::size_t k = 0; k < sa; ++k)
        for (int q = 0; q < 4; ++q) out_[2 * na + 4 * k + q] = ex_[4 * aseg_[k] + q];
    out_d_.upload(out_);  // transfer: the solve's result, once per step
    fracture_implicit::unpack(b, anode_d_.cspan(), aseg_d_.cspan(), out_d_.cspan(), fr.fluid.span(), fr.pressure.span(),
                              pore_state_ ? fr.ex_step.span() : Span<real>{});
    ++this->steps_;
  }
  void summary(std::map<std::string, double>& nums) const override {
    FractureFlowModule<B>::summary(nums);
    nums["fracture_implicit_solves"] = double(solver_.solves());
    nums["fracture_implicit_analyses"] = double(solver_.analyses());
    nums["fracture_implicit_network_changes"] = double(changes_);
  }
  std::string describe() const override {
    return "fracture_flow: implicit (backward Euler), one solve per mechanics step";
  }

 private:
  /// The network changed (an event): the lists of what travels, on both sides.
  void rebuild(real print) {
    auto& fr = this->fr_;
    const std::vector<real> T = fr.transmissivity.download();  // transfer: on network changes only
    const std::vector<real> X = pore_state_ ? fr.exchange.download() : std::vector<real>{};
    active_network(node_, T, X, fixed_, aseg_, anode_);
    aseg_d_ = Array<idx, B>("fracture_flow", aseg_);
    anode_d_ = Array<idx, B>("fracture_flow", anode_);
    const std::size_t na = anode_.size(), sa = aseg_.size(), nb = this->junctions_ ? fr.j_conductance.size() : 0;
    in_d_ = Array<real, B>("fracture_flow", static_cast<idx>(3 * na + (pore_state_ ? 6 : 1) * sa + nb));
    out_.assign(2 * na + (pore_state_ ? 4 * sa : 0), 0.0);
    out_d_ = Array<real, B>("fracture_flow", static_cast<idx>(out_.size()));
    if (pore_state_) fracture_implicit::zero(this->b_, fr.ex_step.span());
    solver_.set_active(aseg_, anode_);
    print_ = print;
    ++changes_;
  }

  const PoreFlowState<B>* pore_state_;
  ImplicitFractureFlow solver_;
  std::vector<idx> node_;
  std::vector<std::int8_t> fixed_;
  real print_ = -1;  // no network yet
  long long changes_ = 0;
  std::vector<idx> aseg_, anode_;  // the active network (host copies of aseg_d_, anode_d_)
  Array<idx, B> aseg_d_, anode_d_;
  Array<real, B> in_d_, out_d_;    // the packed transfer buffers
  std::vector<real> fluid_, p_, volume_, T_, X_, face_p_, ex_, G_, out_;  // full-size host mirrors
};

}  // namespace hfdem
