// Fracture-flow module, explicit: the network of eq 1-3 and 13-18 (kernels/fracture_flow.hpp). Alone it
// updates pressures at the run's step; coupled to the solid it holds a fluid volume per node and is
// subcycled at its own step, re-evaluated every step from the apertures (docs/numerics.md).
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "kernels/checks.hpp"
#include "kernels/fracture_flow.hpp"
#include "make_state.hpp"
#include "modules/module.hpp"
#include "modules/pore_flow.hpp"
#include "schema.hpp"

namespace hfdem {

template <class B>
class FractureFlowModule : public Module<B> {
 public:
  /// `pore_pressure`: the pore nodes its segments exchange with (empty without pore flow). `coupled`:
  /// mechanics moves the walls (fluid volume form, subcycled). `local`: steady pseudo-time.
  FractureFlowModule(B b, const Model& m, const Setups& su, FractureFlowState<B>& fr, Span<const real> pore_pressure,
                     bool coupled, bool local)
      : b_(b), m_(m), su_(su.fracture), fr_(fr), p_(m.params), pore_(pore_pressure), coupled_(coupled),
        local_(local), junctions_(m.n_rule_junctions() > 0) {}
  const char* name() const override { return "fracture_flow"; }

  /// The exchange fluxes into the pore nodes of the step: this step's, or their mean over the substeps.
  Span<const real> exchange_fluxes() const { return coupled_ ? fr_.ex_step.cspan() : fr_.ex.cspan(); }
  /// The exchange the pore step must allow for: with mechanics, every segment's set-up exchange, intact
  /// path segments included (they start exchanging when their joint breaks).
  Span<const real> exchange_allowance() const {
    return fr_.exchange0.size() > 0 ? fr_.exchange0.cspan() : fr_.exchange.cspan();
  }

  void read(const RestartFields& r) override {
    fr_.pressure.upload(r.get(schema::kFracturePressure, m_.n_fnodes()));
    fr_.check.upload(r.get(schema::kFracturePressure, m_.n_fnodes()));
  }
  StepWish stable_step() override {
    critical_ = fracture_flow::critical_dt(b_, fr_.nodes(), fr_.segments(), fr_.bulk_modulus, fr_.dt_node.span());
    return {p_.dt_safety * critical_, coupled_};
  }
  real critical_dt() const override { return critical_; }
  void set_step(real) override {
    if (local_) refuse_uncoupled(m_, fr_.dt_node.download(), su_.inflow, su_.fixed, "fracture node", m_.fnode_vertex);
  }
  void advance(const StepInfo& s) override {
    if (!coupled_) {
      const Span<const real> dt_node = local_ ? Span<const real>(fr_.dt_node.cspan()) : Span<const real>{};
      fracture_flow::segment_fluxes(b_, fr_.segments(), fr_.pressure.cspan(), pore_, fr_.q.span(), fr_.ex.span());
      fracture_flow::update_pressure(b_, fr_.nodes(), fr_.segments(), fr_.q.cspan(), fr_.ex.cspan(), fr_.bulk_modulus,
                                     s.factor, dt_node);
      if (junctions_) {
        if (!junctions_ready_) fr_.update_junctions(b_);  // fixed apertures: once
        junctions_ready_ = true;
        fracture_flow::junction_relax(b_, fr_.junctions(), fr_.nodes(), fr_.j_conductance.cspan(), fr_.bulk_modulus,
                                      s.factor, dt_node);
      }
      return;
    }
    // Subcycles at the fracture's own stable step for the new apertures (cubic law: V / T ~ 1/a^2).
    const real own = p_.dt_safety * fracture_flow::critical_dt(b_, fr_.nodes(), fr_.segments(), fr_.bulk_modulus,
                                                               fr_.dt_node.span());
    critical_ = std::fmin(critical_, own / p_.dt_safety);
    const double subs = std::ceil(s.h / own - 1e-9);
    if (!(subs <= 1e5)) {
      char msg[320];
      std::snprintf(msg, sizeof msg,
                    "fracture_flow: its stable step %.3g s would need %.3g substeps per mechanics step at t = %.6g s "
                    "(step %lld); the apertures grew too fast or fluid.bulk_modulus is too stiff for this mesh",
                    own / p_.dt_safety, subs, s.t, s.step);
      throw Failure(msg);
    }
    const long long n_sub = std::max(1LL, static_cast<long long>(subs));
    const real h_sub = s.h / n_sub;
    if (junctions_) fr_.update_junctions(b_);  // from this step's apertures
    for (long long k = 0; k < n_sub; ++k) {
      fracture_flow::segment_fluxes(b_, fr_.segments(), fr_.pressure.cspan(), pore_, fr_.q.span(), fr_.ex.span(), true);
      if (pore_.size > 0) fracture_flow::add_exchange(b_, fr_.ex.cspan(), 1.0 / n_sub, k == 0, fr_.ex_step.span());
      fracture_flow::update_fluid(b_, fr_.nodes(), fr_.segments(), fr_.q.cspan(), fr_.ex.cspan(), fr_.bulk_modulus,
                                  h_sub, fr_.fluid.span());
      if (junctions_)
        fracture_flow::junction_relax(b_, fr_.junctions(), fr_.nodes(), fr_.j_conductance.cspan(), fr_.bulk_modulus,
                                      h_sub, {}, fr_.fluid.span());
    }
    steps_ += n_sub;
  }
  void check(double t, long long step, real scale) override {
    if (coupled_) {  // a cavitated node draining below empty (gravity, or into a pore node under suction)
      const Span<const real> fl = fr_.fluid.cspan();
      const real lowest = reduce_min(b_, fl.size, 0.0, HFDEM_LAMBDA(idx c) { return fl[c]; });
      if (lowest < 0) {
        const std::vector<real> f = fr_.fluid.download();  // transfer: failure report only
        const idx c = static_cast<idx>(std::min_element(f.begin(), f.end()) - f.begin());
        const idx v = m_.fnode_vertex[c];
        char msg[320];
        std::snprintf(msg, sizeof msg,
                      "fracture_flow: fracture node %lld at (%.6g, %.6g) holds %.3g m^2 of fluid, below empty, at "
                      "t = %.6g s (step %lld): a dry node kept draining (gravity, or a pore node under suction)",
                      static_cast<long long>(c), m_.vx[v], m_.vy[v], f[c], t, step);
        throw Failure(msg);
      }
    }
    const idx bad = first_bad_value(b_, fr_.pressure.cspan(), 1e6 * scale);
    if (bad >= 0) {
      const idx v = m_.fnode_vertex[bad];
      throw Failure(blow_up_message("fracture_flow", "fracture node", bad, m_.vx[v], m_.vy[v],
                                    fr_.pressure.download()[bad], t, step));
    }
  }
  real steady_change(real scale, real local_span) override {
    const Span<const real> dt_node = local_ ? Span<const real>(fr_.dt_node.cspan()) : Span<const real>{};
    return fracture_flow::max_relative_change(b_, fr_.nodes(), fr_.check.span(), scale, dt_node, local_span);
  }
  real pressure_scale() const override { return su_.pressure_scale; }
  void write(Fields& f) override { f[schema::kFracturePressure] = fr_.pressure.download(); }
  void summary(std::map<std::string, double>& nums) const override {
    if (coupled_) nums["fracture_flow_steps"] = double(steps_);
  }
  std::string describe() const override {
    return coupled_ ? "fracture_flow: subcycled inside each mechanics step at its own step, re-evaluated every step "
                      "from the apertures"
                    : std::string();
  }

 protected:
  B b_;
  const Model& m_;
  const FractureSetup& su_;
  FractureFlowState<B>& fr_;
  const Params& p_;
  Span<const real> pore_;
  bool coupled_, local_;
  bool junctions_, junctions_ready_ = false;
  real critical_ = NAN;
  long long steps_ = 0;
};

}  // namespace hfdem
