// Backward-Euler fracture flow for coupled runs (time.fracture_flow = "implicit"; docs/numerics.md).
// One sparse solve per mechanics step on the host, for either backend: the fracture network is small
// next to the solid, and the explicit scheme's step 12 mu L^2 / (K a^2) collapses as apertures grow.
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

class ImplicitFractureFlow {
 public:
  ImplicitFractureFlow(const Model& m, const FractureSetup& fs, real bulk_modulus);
  /// Advances the fluid held per node over h with the segments' transmissivity T and the nodes' room V
  /// (eq 1-3, integrated). Nodes whose room exceeds their fluid cavitate at p = 0 (an active set, settled
  /// by repeated solves). Updates `fluid` and `pressure` in place; returns the number of solves.
  /// With pore flow: the segments' exchange h L / 2 per face end and the pore pressures (held over the
  /// step); `ex` gets the exchange fluxes into the pore nodes, 4 per segment as fracture_flow::segment_fluxes.
  /// `junction`: the junctions' conductances per branch node (FractureFlowState::update_junctions), or empty.
  int step(real h, const std::vector<real>& transmissivity, const std::vector<real>& volume,
           std::vector<real>& fluid, std::vector<real>& pressure, const std::vector<real>& exchange = {},
           const std::vector<real>& pore_pressure = {}, std::vector<real>* ex = nullptr,
           const std::vector<real>& junction = {});
  long long solves() const { return solves_; }
  /// Solves that had to redo the ordering (the pattern changed: unknowns or conductive segments).
  long long analyses() const { return analyses_; }

 private:
  std::vector<idx> node_, face_pore_;  // 2 and 4 per segment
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

/// The coupled fracture network advanced by one backward-Euler solve per mechanics step (the checks,
/// fields and exchange of the explicit module; its stable step is reported, not used).
template <class B>
class FractureImplicitModule final : public FractureFlowModule<B> {
 public:
  FractureImplicitModule(B b, const Model& m, const Setups& su, FractureFlowState<B>& fr,
                         const PoreFlowState<B>* pore)
      : FractureFlowModule<B>(b, m, su, fr, pore ? pore->pressure.cspan() : Span<const real>{}, true, false),
        pore_state_(pore), solver_(m, su.fracture, fr.bulk_modulus) {}
  void advance(const StepInfo& s) override {
    auto& fr = this->fr_;
    // transfer: the fracture network's state, once per step (small next to the solid)
    std::vector<real> fluid = fr.fluid.download(), pf = fr.pressure.download(), ex, jg;
    if (this->junctions_) {
      fr.update_junctions(this->b_);
      jg = fr.j_conductance.download();
    }
    if (pore_state_) {
      solver_.step(s.h, fr.transmissivity.download(), fr.volume.download(), fluid, pf, fr.exchange.download(),
                   pore_state_->pressure.download(), &ex, jg);
      fr.ex_step.upload(ex);
    } else {
      solver_.step(s.h, fr.transmissivity.download(), fr.volume.download(), fluid, pf, {}, {}, nullptr, jg);
    }
    fr.fluid.upload(fluid);
    fr.pressure.upload(pf);
    ++this->steps_;
  }
  void summary(std::map<std::string, double>& nums) const override {
    FractureFlowModule<B>::summary(nums);
    nums["fracture_implicit_solves"] = double(solver_.solves());
    nums["fracture_implicit_analyses"] = double(solver_.analyses());
  }
  std::string describe() const override {
    return "fracture_flow: implicit (backward Euler), one solve per mechanics step";
  }

 private:
  const PoreFlowState<B>* pore_state_;
  ImplicitFractureFlow solver_;
};

}  // namespace hfdem
