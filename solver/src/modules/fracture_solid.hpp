// Coupling of fracture flow and the solid (kernels/coupling.hpp, joints.hpp): the fracture pressure on the
// joints' faces and the drag along them (eq 23-24), the apertures from the joints' opening (eq 2) and the
// nodes' room for fluid with the pressure it gives (eq 3).
#pragma once
#include <vector>

#include "kernels/coupling.hpp"
#include "kernels/fluid_wall.hpp"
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
                              fr.transmissivity.span(), fr.exchange.span(), fr.open_end.span());
  if (fr.open_end.size() > 0)  // mechanics.fluid_wall = "implicit": each node's room from its own vertex
    coupling::fracture_volume_nodal(b, fr.seg_begin.cspan(), fr.seg.cspan(), fr.node.cspan(), fr.length.cspan(),
                                    fr.aperture.cspan(), fr.aperture0.cspan(), fr.conductive.cspan(),
                                    fr.open_end.cspan(), fr.volume.span());
  else
    coupling::fracture_volume(b, fr.seg_begin.cspan(), fr.seg.cspan(), fr.length.cspan(), fr.aperture.cspan(),
                              fr.conductive.cspan(), fr.volume.span());
}

template <class B>
void copy_values(B b, Span<const real> from, Span<real> to) {
  forall(b, from.size, HFDEM_LAMBDA(idx i) { to[i] = from[i]; });
}

template <class B>
class FractureSolidCoupling final : public Module<B> {
 public:
  FractureSolidCoupling(B b, const Model& m, State<B>& st, MechanicsModule<B>& mech)
      : b_(b), m_(m), fr_(*st.fracture), me_(*st.mech) {
    mech.take_fluid_load({me_.j_end_fnode.cspan(), fr_.pressure.cspan(), me_.j_segment.cspan(),
                          fr_.aperture.cspan()});  // eq 23-24
    if (m.params.fluid_wall_implicit) {
      dp_ = Array<real, B>("fracture_solid", static_cast<idx>(m.n_fnodes()));
      fan_mass_ = Array<real, B>("fracture_solid", me_.x.size());
      fan_root_ = Array<idx, B>("fracture_solid", me_.x.size());
      normal_ = Array<real, B>("fracture_solid", 3 * static_cast<idx>(m.n_joints()));
      fluid_wall::single_fans(b_, me_.mass.cspan(), fan_mass_.span(), fan_root_.span());
      me_.wall_work = Array<real, B>("mechanics", me_.vertices().count);
      me_.wall_rate = Array<real, B>("mechanics", 2 * static_cast<idx>(m.n_joints()));
      p_applied_ = Array<real, B>("fracture_solid", static_cast<idx>(m.n_fnodes()));
    }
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
    if (walls()) copy_values(b_, fr_.pressure.cspan(), p_applied_.span());  // the pressure the step applied
    room_and_pressure();
  }
  /// mechanics.fluid_wall = "implicit": FluidWallModule relaxes the walls after the fracture flow.
  bool walls() const { return p_applied_.size() > 0; }
  /// The walls relaxed to the fluid the step's fracture flow left: the fans' move, then room and pressure.
  void relax_walls(real h) {
    correct_walls(h);
    room_and_pressure();
  }
  void write(Fields& f) override {
    f[schema::kAperture] = fr_.aperture.download();
    f[schema::kFractureFluid] = fr_.fluid.download();
  }

 private:
  void room_and_pressure() {
    fracture_room(b_, fr_, me_);
    fracture_flow::pressure_from_fluid(b_, fr_.nodes(), fr_.bulk_modulus, fr_.fluid.cspan());
  }
  /// mechanics.fluid_wall = "implicit" (kernels/fluid_wall.hpp): fans, each node's consistent pressure,
  /// the fans' move.
  void correct_walls(real h) {
    const fluid_wall::WallVertexView wv{me_.vertices(), me_.v_fend_begin.cspan(), me_.v_fend.cspan(),
                                        me_.v_fend_local.cspan()};
    fluid_wall::fans(b_, wv, me_.j_spring.cspan(), me_.mass.cspan(), fan_mass_.span(), fan_root_.span());
    const fluid_wall::NodeInput in{fr_.link(me_.j_damage.cspan()), fr_.length.cspan(), fr_.seg_begin.cspan(),
                                   fr_.seg.cspan(),    me_.j_end_fnode.cspan(), fr_.fixed.cspan(),
                                   fr_.fluid.cspan(),  p_applied_.cspan(),      fan_mass_.cspan(),
                                   fan_root_.cspan(),  me_.bc.cspan(),          me_.b_fix.cspan()};
    fluid_wall::pressure_change(b_, in, me_.x.cspan(), me_.y.cspan(), fr_.bulk_modulus, h, dp_.span());
    fluid_wall::wall_normals(b_, me_.j_corner.cspan(), me_.j_damage.cspan(), me_.x.cspan(), me_.y.cspan(),
                             normal_.span());
    fluid_wall::apply(b_, wv, normal_.cspan(), me_.j_damage.cspan(), me_.j_end_fnode.cspan(), dp_.cspan(),
                      fan_root_.cspan(), fan_mass_.cspan(), me_.x.span(), me_.y.span(), me_.vx.span(), me_.vy.span(),
                      me_.bc.cspan(), me_.b_fix.cspan(), h, me_.wall_work.span(), me_.wall_rate.cspan());
  }

  B b_;
  const Model& m_;
  FractureFlowState<B>& fr_;
  MechanicsState<B>& me_;
  std::vector<real> fluid_;
  Array<real, B> dp_, fan_mass_, normal_;  // mechanics.fluid_wall = "implicit": per node; corner; joint
  Array<idx, B> fan_root_;
  Array<real, B> p_applied_;  // per node: the pressure the step's joint forces applied
};

/// mechanics.fluid_wall = "implicit", after the fracture flow in the step: each node's pressure the root
/// of p V(p) = K_w (F - V(p)) with the fluid F the flow left and the room V(p) of its walls once the fans
/// take the change from the pressure the step applied (kernels/fluid_wall.hpp), so the next step's joint
/// forces push with a pressure consistent with its walls (docs/numerics.md, One step).
template <class B>
class FluidWallModule final : public Module<B> {
 public:
  explicit FluidWallModule(FractureSolidCoupling<B>& c) : c_(c) {}
  const char* name() const override { return "fluid_wall"; }
  void advance(const StepInfo& s) override { c_.relax_walls(s.h); }

 private:
  FractureSolidCoupling<B>& c_;
};

}  // namespace hfdem
