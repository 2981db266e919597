// Pore-flow module: the matrix seepage of eq 4-12 stepped by the run loop (kernels/pore_flow.hpp).
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "kernels/checks.hpp"
#include "kernels/coupling.hpp"
#include "kernels/pore_flow.hpp"
#include "make_state.hpp"
#include "modules/module.hpp"
#include "schema.hpp"

namespace hfdem {

/// Substeps of `step` that fill `dt` (1 when it fits).
inline long long substeps_for(real dt, real step) {
  const double n = std::ceil(dt / step - 1e-9);
  return n > 1 ? static_cast<long long>(std::fmin(n, 1e18)) : 1LL;
}

/// A node coupled to nothing has no pseudo-time step; with an inflow it has no steady state either.
inline void refuse_uncoupled(const Model& m, const std::vector<real>& dt_node, const std::vector<real>& inflow,
                             const std::vector<std::int8_t>& fixed, const char* what,
                             const std::vector<std::int32_t>& vertex) {
  for (std::size_t k = 0; k < dt_node.size(); ++k)
    if (!fixed[k] && !(dt_node[k] < 1e299) && inflow[k] != 0)
      throw Error(std::string("steady: ") + what + " " + std::to_string(k) + " at (" + std::to_string(m.vx[vertex[k]]) +
                  ", " + std::to_string(m.vy[vertex[k]]) +
                  ") takes an inflow but is coupled to nothing (zero permeability?): it has no steady state");
}

/// The pore nodes: corner inflows at the step's start, then the eq 11 update with the fractures'
/// exchange and (with mechanics) the triangles' volume change, subcycled when its eq 12 step is below
/// the solid's.
template <class B>
class PoreFlowModule final : public Module<B> {
 public:
  /// `exchange`: the fractures' exchange fluxes of the step (4 per segment) and `allowance` the exchange
  /// the eq 12 step must allow for (empty without fracture flow). `inside_solid`: subcycled inside the
  /// mechanics step. `local`: steady pseudo-time, each node at its own step.
  PoreFlowModule(B b, const Model& m, const Setups& su, PoreFlowState<B>& pr, Span<const real> exchange,
                 Span<const real> allowance, bool inside_solid, bool local)
      : b_(b), m_(m), su_(su.pore), pr_(pr), p_(m.params), exchange_(exchange), allowance_(allowance),
        inside_solid_(inside_solid), local_(local),
        rho_g_(m.params.physics.gravity ? m.params.fluid_density * pore_flow::kGravity : 0.0) {
    this->begins = true;
  }
  const char* name() const override { return "pore_flow"; }

  /// With mechanics (the couplings set these): the triangles' volume change of the step, taken again by
  /// every later substep (eq 11); and whether eq 27 changes k, so that the step is re-checked.
  void take_volume_change(Span<const real> rate) { volume_rate_ = rate; }
  void step_follows_permeability() { step_varies_ = true; }

  void read(const RestartFields& r) override {
    pr_.pressure.upload(r.get(schema::kPorePressure, m_.n_pore()));
    pr_.check.upload(r.get(schema::kPorePressure, m_.n_pore()));
  }
  StepWish stable_step() override {
    critical_ = current_critical_dt();
    return {p_.dt_safety * critical_, inside_solid_};
  }
  real critical_dt() const override { return critical_; }
  void set_step(real dt) override {
    dt_ = dt;
    const real own = p_.dt_safety * critical_;
    if (inside_solid_) sub_ = substeps_for(dt, own);
    if (sub_ > 100000)
      throw Error("pore_flow: its stable step " + std::to_string(own / p_.dt_safety) + " s would need " +
                  std::to_string(sub_) + " substeps per mechanics step; the matrix is too permeable for this mesh");
    if (sub_ > 1 && allowance_.data) {
      // The exchange is taken once per mechanics step: it must be stable at that step on its own.
      const real c = pore_flow::exchange_critical_dt(b_, pr_.nodes(), allowance_, pr_.dt_node.span());
      if (p_.dt_safety * c < dt * (1 - 1e-9))
        throw Error("pore_flow: the exchange with the fractures needs a step of " + std::to_string(c) +
                    " s, below the mechanics step " + std::to_string(dt) +
                    " s, and is not subcycled; lower the fractures' exchange (exchange_coefficient or normal_permeability)");
    }
    if (local_) refuse_uncoupled(m_, pr_.dt_node.download(), su_.inflow, su_.fixed, "pore node", m_.pore_vertex);
  }
  void begin_step(const StepInfo&) override {  // eq 4-10 from the pressures at the step's start
    pore_flow::compute_inflow(b_, pr_.triangles(), pr_.nodes().pressure, pr_.q_corner.span(), rho_g_);
  }
  void advance(const StepInfo& s) override {
    const Span<const real> dt_node = local_ ? Span<const real>(pr_.dt_node.cspan()) : Span<const real>{};
    for (long long k = 0; k < sub_; ++k) {
      if (k > 0) {  // later substeps: new corner inflows, the step's volume change again
        pore_flow::compute_inflow(b_, pr_.triangles(), pr_.nodes().pressure, pr_.q_corner.span(), rho_g_);
        if (volume_rate_.data) coupling::add_volume_change(b_, volume_rate_, pr_.q_corner.span());
      }
      pore_flow::update_pressure(b_, pr_.nodes(), pr_.q_corner.cspan(), exchange_, s.factor / sub_, dt_node);
      pore_flow::equalize_groups(b_, pr_.nodes(), pr_.group_begin.cspan(), pr_.group_node.cspan());  // eq 20
    }
    steps_ += sub_;
  }
  void check(double t, long long step, real scale) override {
    const idx bad = first_bad_value(b_, pr_.pressure.cspan(), 1e6 * scale);
    if (bad >= 0) {
      const idx v = m_.pore_vertex[bad];
      throw Failure(blow_up_message("pore_flow", "pore node", bad, m_.vx[v], m_.vy[v], pr_.pressure.download()[bad],
                                    t, step));
    }
    if (!step_varies_) return;
    // Eq 27 changes k: the pore step must stay above the run's step.
    const real c = current_critical_dt();
    critical_ = std::fmin(critical_, c);
    sub_ = std::max(sub_, substeps_for(dt_, p_.dt_safety * c));
    if (sub_ > 100000) {
      char msg[320];
      std::snprintf(msg, sizeof msg,
                    "pore_flow: permeability from stress (eq 27) raised k until the pore step %.3g s would need "
                    "%lld substeps per mechanics step at t = %.6g s (step %lld); lower rock.permeability_beta",
                    c, sub_, t, step);
      throw Failure(msg);
    }
  }
  real steady_change(real scale, real local_span) override {
    const Span<const real> dt_node = local_ ? Span<const real>(pr_.dt_node.cspan()) : Span<const real>{};
    return pore_flow::max_relative_change(b_, pr_.nodes(), pr_.check.span(), scale, dt_node, local_span);
  }
  real pressure_scale() const override { return su_.pressure_scale; }
  void write(Fields& f) override { f[schema::kPorePressure] = pr_.pressure.download(); }
  void summary(std::map<std::string, double>& nums) const override {
    if (inside_solid_) nums["pore_flow_steps"] = double(steps_);
  }
  std::string describe() const override {
    return inside_solid_ && sub_ > 1
               ? "pore_flow: subcycled " + std::to_string(sub_) + " times inside each mechanics step"
               : std::string();
  }

 private:
  real current_critical_dt() {
    return pore_flow::critical_dt(b_, pr_.triangles(), pr_.nodes(), pr_.q_corner.span(), allowance_,
                                  pr_.dt_node.span());
  }
  B b_;
  const Model& m_;
  const PoreSetup& su_;
  PoreFlowState<B>& pr_;
  const Params& p_;
  Span<const real> exchange_, allowance_, volume_rate_;
  bool inside_solid_, local_, step_varies_ = false;
  real rho_g_;
  real critical_ = NAN, dt_ = 0;
  long long sub_ = 1, steps_ = 0;
};

}  // namespace hfdem
