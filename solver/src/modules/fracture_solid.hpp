// Coupling of fracture flow and the solid (kernels/coupling.hpp, joints.hpp): the fracture pressure on the
// joints' faces and the drag along them (eq 23-24), the apertures from the joints' opening (eq 2) and the
// nodes' room for fluid with the pressure it gives (eq 3).
#pragma once
#include <vector>

#include "kernels/coupling.hpp"
#include "kernels/fracture_flow.hpp"
#include "make_state.hpp"
#include "modules/mechanics.hpp"
#include "modules/module.hpp"
#include "schema.hpp"

namespace hfdem {

/// The fracture segments' apertures, transmissivities and exchange from the joints' current opening
/// (eq 2), and the nodes' room for fluid from them (eq 3).
template <class B>
void fracture_room(B b, FractureFlowState<B>& fr, MechanicsState<B>& me) {
  coupling::fracture_aperture(b, fr.link(me.j_damage.cspan()), me.x.cspan(), me.y.cspan(), fr.aperture.span(),
                              fr.transmissivity.span(), fr.exchange.span());
  coupling::fracture_volume(b, fr.seg_begin.cspan(), fr.seg.cspan(), fr.length.cspan(), fr.aperture.cspan(),
                            fr.conductive.cspan(), fr.volume.span());
}

template <class B>
class FractureSolidCoupling final : public Module<B> {
 public:
  FractureSolidCoupling(B b, const Model& m, State<B>& st, MechanicsModule<B>& mech)
      : b_(b), m_(m), fr_(*st.fracture), me_(*st.mech) {
    mech.take_fluid_load({me_.j_end_fnode.cspan(), fr_.pressure.cspan(), me_.j_segment.cspan(),
                          fr_.aperture.cspan()});  // eq 23-24
  }
  const char* name() const override { return "fracture_solid"; }

  /// The fluid held by cavitated (partly filled) fracture nodes is not in their pressure: a restart reads it.
  void read(const RestartFields& r) override { fluid_ = r.get(schema::kFractureFluid, m_.n_fnodes()); }
  /// Apertures and room from the solid's positions; the fluid they hold at their pressures (or read).
  void sync() override {
    fracture_room(b_, fr_, me_);
    if (fluid_.empty()) {
      fracture_flow::fluid_from_pressure(b_, fr_.nodes(), fr_.bulk_modulus, fr_.fluid.span());
    } else {
      fr_.fluid.upload(fluid_);
      fluid_.clear();
    }
  }
  /// After the solid has moved: aperture from the joints' opening (eq 2), the nodes' new room and the
  /// pressure of the fluid they hold (eq 3).
  void advance(const StepInfo&) override {
    fracture_room(b_, fr_, me_);
    fracture_flow::pressure_from_fluid(b_, fr_.nodes(), fr_.bulk_modulus, fr_.fluid.cspan());
  }
  void write(Fields& f) override {
    f[schema::kAperture] = fr_.aperture.download();
    f[schema::kFractureFluid] = fr_.fluid.download();
  }

 private:
  B b_;
  const Model& m_;
  FractureFlowState<B>& fr_;
  MechanicsState<B>& me_;
  std::vector<real> fluid_;
};

}  // namespace hfdem
