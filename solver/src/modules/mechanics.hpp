// Mechanics module: the FDEM solid of eq 21-22 with its cohesive joints (eq 19) and contact
// (kernels/mechanics.hpp, joints.hpp, contact.hpp), loaded by the fluids through the couplings (eq 23, 25-26).
#pragma once
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "kernels/checks.hpp"
#include "kernels/contact.hpp"
#include "kernels/joints.hpp"
#include "kernels/mechanics.hpp"
#include "make_state.hpp"
#include "modules/contact_search.hpp"
#include "modules/module.hpp"
#include "schema.hpp"

namespace hfdem {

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
  me.c_work = Array<real, B>("mechanics", static_cast<idx>(cl.node.size()));  // reduced before each search
  me.x_search = Array<real, B>("mechanics", x);
  me.y_search = Array<real, B>("mechanics", y);
  me.searched_broken = count_broken(b, me);
  ++me.searches;
}

/// Checks the solid: finite, bounded velocities and positions, no inverted triangle.
template <class B>
void check_mechanics(B b, MechanicsState<B>& me, const MechanicsSetup& su, double t, long long step) {
  auto tri = me.triangles();
  char msg[320];
  // positions about the domain's centre: the largest initial |coordinate| (half the extent) plus 10 extents
  const real vlim = su.wave_speed, xlim = 0.5 * su.extent + 10 * su.extent;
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
                  e, bad % 3, su.x0[bad] + su.origin_x, su.y0[bad] + su.origin_y, names[k],
                  v + (k == 2 ? su.origin_x : k == 3 ? su.origin_y : 0.0),  // positions in scene coordinates
                  is_finite(v) ? (k < 2 ? "exceeds the P-wave speed (blow-up)" : "left the domain (blow-up)")
                               : "is not finite",
                  t, step);
    throw Failure(msg);
  }
  const idx inv = mechanics::first_inverted(b, tri);
  if (inv >= 0) {
    const real cx = (su.x0[3 * inv] + su.x0[3 * inv + 1] + su.x0[3 * inv + 2]) / 3 + su.origin_x;
    const real cy = (su.y0[3 * inv] + su.y0[3 * inv + 1] + su.y0[3 * inv + 2]) / 3 + su.origin_y;
    std::snprintf(msg, sizeof msg, "mechanics: triangle %d at (%.6g, %.6g) is inverted (det F <= 0) at t = %.6g s (step %lld)",
                  inv, cx, cy, t, step);
    throw Failure(msg);
  }
}

/// Mechanics fields of one output (schema.hpp names): displacements and velocities per corner, stress per
/// triangle, joint state, and the reaction of each mechanical [[boundary]] entry.
template <class B>
void write_mechanics(B b, MechanicsState<B>& me, const MechanicsSetup& su, const Model& m, mechanics::PoreLoad pl,
                     Fields& f) {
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
  if (me.j_shift.size() > 0) f[schema::kJointShift] = me.j_shift.download();
  const auto r = me.b_reaction.download();
  std::vector<double> force(2 * static_cast<std::size_t>(m.n_mech_bc()), 0.0);
  for (std::size_t k = 0; k < su.b_entry.size(); ++k)
    if (su.b_entry[k] >= 0) {
      force[2 * su.b_entry[k]] += r[2 * k];
      force[2 * su.b_entry[k] + 1] += r[2 * k + 1];
    }
  f[schema::kBoundaryForce] = std::move(force);
}

/// One step of the solid: joint forces from the current positions, contact, the triangles' explicit step,
/// then the vertex solve of the implicit intact joints.
template <class B>
void step_solid(B b, MechanicsState<B>& me, const MechanicsSetup& su, joints::FluidLoad fluid, mechanics::PoreLoad pore,
                real mass_damping, real t, real h, bool moved = false) {
  joints::forces(b, me.joints(), me.x.cspan(), me.y.cspan(), me.vx.cspan(), me.vy.cspan(), me.materials.cspan(),
                 su.loading, t, h, me.j_force.span(), fluid, me.j_energy.span(), me.wall_rate.span(), moved);
  if (me.c_node.size() > 0)
    contact::forces(b, me.pairs(), me.x.cspan(), me.y.cspan(), me.vx.cspan(), me.vy.cspan(), me.mass.cspan(),
                    su.contact_params, h, me.c_work.span());
  mechanics::step(b, me.triangles(), me.boundary(), me.j_force.cspan(), me.gather(), pore, su.material, su.gravity_y,
                  mass_damping, t, h, {me.t_dissipated.span(), me.t_pore.span(), me.b_work.span()});
  if (me.v_end.size() > 0)
    joints::implicit_solve(b, me.vertices(), me.x.span(), me.y.span(), me.vx.span(), me.vy.span(), me.mass.cspan(),
                           me.bc.cspan(), me.b_fix.cspan(), me.j_spring.cspan(), su.loading.beta, h, me.j_rate.cspan(),
                           me.v_work.span());
}

/// Sum of entry `k` of every `stride`-long record of `v` (fixed-chunk reduce_sum: deterministic).
template <class B>
real sum_entry(B b, Span<const real> v, idx stride, idx k) {
  if (v.size == 0) return 0;
  return reduce_sum(b, v.size / stride, HFDEM_LAMBDA(idx i) { return v[stride * i + k]; });
}

/// sum_entry, then zeroes the entries summed (the balance's per-entity sums).
template <class B>
real take_sum(B b, Array<real, B>& a, idx stride, idx k) {
  if (a.size() == 0) return 0;
  const real s = sum_entry(b, a.cspan(), stride, k);
  const Span<real> v = a.span();
  forall(b, v.size / stride, HFDEM_LAMBDA(idx i) { v[stride * i + k] = 0; });
  return s;
}

/// The solid's energy balance (docs/numerics.md): the works summed since the run's reference state (t = 0,
/// or a restart from results without it) and that state's energies. Order as in the energy_state dataset.
struct EnergySums {
  real external = 0, pore_fluid = 0, dissipated = 0;  // triangles: loads, gravity, constraints; eq 25; eq 21 + mass damping
  real joint_fluid = 0, joint_viscous = 0, contact = 0;  // joints: eq 23-24; explicit viscosity; contact pairs' work
  real stored0 = 0, kinetic0 = 0, joint_work0 = 0, joint_elastic0 = 0;  // at the reference state
  static constexpr std::size_t kCount = 10;
  std::vector<double> pack() const {
    return {external, pore_fluid, dissipated, joint_fluid, joint_viscous, contact, stored0, kinetic0, joint_work0,
            joint_elastic0};
  }
  void unpack(const std::vector<double>& v) {
    external = v[0], pore_fluid = v[1], dissipated = v[2], joint_fluid = v[3], joint_viscous = v[4], contact = v[5];
    stored0 = v[6], kinetic0 = v[7], joint_work0 = v[8], joint_elastic0 = v[9];
  }
};

/// The solid: joint forces from the current positions (with the fracture pressure of step n), contact,
/// then each triangle's stress, gathered forces and loads (with the pore pressure of step n), the
/// integration of its corners and the vertex solve of the intact joints (step_solid).
template <class B>
class MechanicsModule final : public Module<B> {
 public:
  MechanicsModule(B b, const Model& m, const Setups& su, MechanicsState<B>& me)
      : b_(b), m_(m), su_(su.mech), me_(me), p_(m.params), c_(su.mech.mass_damping) {}
  const char* name() const override { return "mechanics"; }

  /// The fluid loads the couplings put on the solid: fracture pressure on the joints' faces (eq 23-24)
  /// and pore pressure on the triangles (eq 25-26).
  void take_fluid_load(joints::FluidLoad f) { fluid_ = f; }
  void take_pore_load(mechanics::PoreLoad pl) {
    pore_ = pl;
    if (pl.pressure.size > 0 && me_.t_pore.size() == 0) me_.t_pore = Array<real, B>("mechanics", 2 * me_.mass.size());
  }
  const mechanics::PoreLoad& pore_load() const { return pore_; }

  void read(const RestartFields& r) override {
    const std::size_t nc = su_.x0.size(), nj = static_cast<std::size_t>(m_.n_joints());
    std::vector<real> x = r.get(schema::kDisplacementX, nc), y = r.get(schema::kDisplacementY, nc);
    for (std::size_t c = 0; c < nc; ++c) {
      x[c] += su_.x0[c];
      y[c] += su_.y0[c];
    }
    me_.x.upload(x);
    me_.y.upload(y);
    me_.vx.upload(r.get(schema::kVelocityX, nc));
    me_.vy.upload(r.get(schema::kVelocityY, nc));
    me_.j_damage.upload(r.get(schema::kDamage, nj));
    me_.j_break_time.upload(r.get(schema::kBreakTime, nj));
    me_.j_slip.upload(r.get(schema::kSlip, 2 * nj));
    me_.j_work.upload(r.get(schema::kJointWork, nj));
    if (me_.j_shift.size() > 0) me_.j_shift.upload(r.get(schema::kJointShift, 4 * nj));
    const auto& mode = r.get(schema::kBreakMode, nj);
    me_.j_mode.upload(std::vector<std::int8_t>(mode.begin(), mode.end()));
    auto it = r.fields.find(schema::kEnergyState);  // absent (older results, --fields): balance from here on
    if (it != r.fields.end() && it->second.size() == EnergySums::kCount) {
      en_.unpack(it->second);
      have_reference_ = true;
      if (r.fields.count(schema::kEnergyTriangles)) {  // per-entity sums (a stop between checks, fluid loads)
        const std::size_t ne = me_.t_dissipated.size(), nb = me_.b_work.size(), np = me_.t_pore.size();
        const auto& v = r.get(schema::kEnergyTriangles, ne + nb + np);
        me_.t_dissipated.upload(std::vector<real>(v.begin(), v.begin() + ne));
        me_.b_work.upload(std::vector<real>(v.begin() + ne, v.begin() + ne + nb));
        if (np > 0) me_.t_pore.upload(std::vector<real>(v.begin() + ne + nb, v.end()));
        const std::size_t nj4 = me_.j_energy.size(), nv = me_.v_work.size(), nw = me_.wall_work.size();
        auto f = r.fields.find(schema::kEnergyJoints);  // the walls' part: absent before 2026-12-18
        const bool walls = nw > 0 && f != r.fields.end() && f->second.size() == nj4 + nv + nw;
        const auto& u = r.get(schema::kEnergyJoints, nj4 + nv + (walls ? nw : 0));
        me_.j_energy.upload(std::vector<real>(u.begin(), u.begin() + nj4));
        if (nv > 0) me_.v_work.upload(std::vector<real>(u.begin() + nj4, u.begin() + nj4 + nv));
        if (walls) me_.wall_work.upload(std::vector<real>(u.begin() + nj4 + nv, u.end()));
        pending_ = r.fields.count(schema::kEnergyTriangles) > 0;
      }
    }
    if (su_.adaptive_damping) {  // the damping of the output's check, and the measurement that follows it
      const auto& q = r.get(schema::kQuasiStatic, 5);
      c_ = q[0];
      omega1_ = q[1];
      ratio_ = q[2];
      restarted_ = q[4] != 0;  // a check at the output's step: the next step measures
    }
  }
  void sync() override {
    if (!have_reference_) {  // the balance's reference: the state the run starts from
      en_.stored0 = stored_energy();
      en_.kinetic0 = mechanics::kinetic_energy(b_, me_.triangles());
      en_.joint_work0 = joint_work();
      en_.joint_elastic0 = joint_elastic();
      if (me_.y_start.size() > 0)  // gravity's work counts from t = 0: start it at the reference state
        en_.external = -mechanics::gravity_work(b_, me_.triangles(), me_.y_start.cspan(), su_.gravity_y, 0);
      have_reference_ = true;
    }
    if (su_.contact) search_contacts(b_, me_, su_, m_);
    if (restarted_) {
      mechanics::copy_velocities(b_, me_.triangles(), me_.vx_before.span(), me_.vy_before.span());
      measure_ = true;
    }
  }
  StepWish stable_step() override { return {p_.dt_safety * su_.critical_dt, false}; }
  void set_step(real dt) override { h_ = dt; }
  real critical_dt() const override { return su_.critical_dt; }
  void advance(const StepInfo& s) override {
    step_solid(b_, me_, su_, fluid_, pore_, c_, s.t, s.h, moved_);
    moved_ = true;
    pending_ = true;
    h_last_ = s.h;
    t_last_ = s.t + s.h;
    if (measure_) {  // the unbalanced force of the step after a check
      const real applied = mechanics::applied_force(b_, me_.triangles(), me_.boundary(), su_.gravity_y, s.t);
      const real left = mechanics::unbalanced_force(b_, me_.triangles(), me_.boundary(), me_.vx_before.cspan(),
                                                    me_.vy_before.cspan(), c_, s.h);
      ratio_ = applied > 0 ? left / applied : -1;
      measure_ = false;
    }
  }
  void check(double t, long long step, real) override {
    take_energy();  // before a contact search replaces the pairs
    check_mechanics(b_, me_, su_, t, step);
    if (fluid_.segment.size > 0) {  // the fluid's wall spring is explicit: how near its stability limit
      const real w2 = joints::fluid_wall_omega2(b_, me_.joints(), fluid_, me_.mass.cspan(), p_.fluid_bulk_modulus);
      fluid_omega_dt_ = std::fmax(fluid_omega_dt_, std::sqrt(w2) * h_);
    }
    if (su_.adaptive_damping && step % 64 == 0) adapt_damping();  // every 64 steps, not at outputs
    if (su_.contact &&
        (mechanics::max_moved(b_, me_.x.cspan(), me_.y.cspan(), me_.x_search.cspan(), me_.y_search.cspan()) >
             0.5 * su_.skin ||
         count_broken(b_, me_) != me_.searched_broken))
      search_contacts(b_, me_, su_, m_);
  }
  void write(Fields& f) override {
    moved_ = false;  // the step after an output counts its joints' work on rates, as one after a restart
    write_mechanics(b_, me_, su_, m_, pore_, f);
    // A stop between checks: the sums not yet reduced go with it, and with fluid loads the last step's
    // pressures always, so that a restart is bitwise.
    if (pending_ || fluid_.end_node.size > 0 || me_.t_pore.size() > 0) {
      en_.contact += take_sum(b_, me_.c_work, 1, 0);
      std::vector<double> v = me_.t_dissipated.download();
      for (const Array<real, B>* a : {&me_.b_work, &me_.t_pore}) {
        const auto w = a->download();
        v.insert(v.end(), w.begin(), w.end());
      }
      f[schema::kEnergyTriangles] = std::move(v);
      std::vector<double> u = me_.j_energy.download();
      for (const Array<real, B>* a : {&me_.v_work, &me_.wall_work}) {
        const auto w = a->download();
        u.insert(u.end(), w.begin(), w.end());
      }
      f[schema::kEnergyJoints] = std::move(u);
    }
    f[schema::kEnergyState] = en_.pack();
    if (!su_.adaptive_damping) return;
    const real ratio = energy_ratio(mechanics::kinetic_energy(b_, me_.triangles()),
                                    mechanics::strain_energy(b_, me_.triangles(), su_.material));
    f[schema::kQuasiStatic] = {c_, omega1_, ratio_, ratio, measure_ ? 1.0 : 0.0};
  }
  void summary(std::map<std::string, double>& nums) const override {
    auto& me = me_;
    nums["kinetic_energy"] = mechanics::kinetic_energy(b_, me.triangles());
    nums["strain_energy"] = mechanics::strain_energy(b_, me.triangles(), su_.material);
    const auto d = me.j_damage.download();
    const auto w = me.j_work.download();
    double broken = 0, work = 0;
    for (std::size_t j = 0; j < d.size(); ++j) {
      broken += d[j] >= 1 && m_.joint_kind[j] != static_cast<std::int8_t>(JointKind::Fracture);
      work += w[j];
    }
    nums["broken_joints"] = broken;
    nums["joint_work"] = work;
    nums["wave_speed"] = su_.wave_speed;
    nums["contact_searches"] = double(me.searches);
    nums["contact_pairs"] = double(me.c_node.size());
    nums["damping"] = su_.material.eta;
    nums["mass_damping"] = c_;
    nums["mass_scaling"] = p_.mass_scaling;
    nums["kinetic_energy_ratio"] = energy_ratio(nums["kinetic_energy"], nums["strain_energy"]);
    if (fluid_.segment.size > 0) nums["fluid_wall_omega_dt"] = fluid_omega_dt_;
    balance(nums);
    if (su_.adaptive_damping) {
      nums["omega1_estimate"] = omega1_;
      nums["unbalanced_force_ratio"] = ratio_;
    }
  }
  /// The energy balance since the reference state: work in (external, fluid) against the change of the
  /// stored (triangles with the in-situ part, joints) and kinetic energy plus the dissipated energy.
  void balance(std::map<std::string, double>& nums) const {
    EnergySums e = en_;
    if (pending_) {  // a summary right after a stop between checks: reduce copies, leave the state as it is
      auto sum = [&](const Array<real, B>& a, idx stride, idx k) { return sum_entry(b_, a.cspan(), stride, k); };
      e.external += sum(me_.b_work, 1, 0), e.pore_fluid += sum(me_.t_pore, 2, 0);
      e.dissipated += sum(me_.t_dissipated, 1, 0), e.joint_fluid += sum(me_.j_energy, 4, 0) + sum(me_.wall_work, 1, 0);
      e.joint_viscous += sum(me_.j_energy, 4, 1) + sum(me_.v_work, 1, 0), e.contact += sum(me_.c_work, 1, 0);
    }
    // The works are summed at each step's start velocities; the step's central differences reach the
    // half step x - h v / 2, where the stored energy is taken, and the loads' last half step is added.
    e.external += 0.5 * h_last_ * mechanics::external_power(b_, me_.triangles(), me_.boundary(), t_last_);
    if (me_.y_start.size() > 0)  // gravity: a potential, from the initial positions to the half step
      e.external += mechanics::gravity_work(b_, me_.triangles(), me_.y_start.cspan(), su_.gravity_y, 0.5 * h_last_);
    const real joint_el = joint_elastic();
    const real stored = stored_energy(0.5 * h_last_) - e.stored0;
    const real kinetic = mechanics::kinetic_energy(b_, me_.triangles()) - e.kinetic0;
    const real dissipated = e.dissipated + e.joint_viscous + e.contact + (joint_work() - e.joint_work0) -
                            (joint_el - e.joint_elastic0);
    const real in = e.external + e.pore_fluid + e.joint_fluid, out = stored + kinetic + dissipated;
    // A floor for a run that does next to nothing: 1e-9 of the in-situ stress's own energy sum A0 s0:s0/(4G)
    // (roundoff of the contact faces under it reads 1e-12 of it on the stability suite's fractured block).
    const auto& mt = su_.material;
    real area = 0;
    for (real a : su_.area0) area += a;
    const real floor = 1e-9 * area * (mt.sxx0 * mt.sxx0 + mt.syy0 * mt.syy0 + 2 * mt.sxy0 * mt.sxy0) / (2 * mt.dev);
    const real scale = std::fmax(floor, std::fmax(std::fabs(in), std::fabs(out)));
    nums["external_work"] = e.external;
    nums["fluid_work"] = e.pore_fluid + e.joint_fluid;
    nums["stored_energy"] = stored;
    nums["dissipated_energy"] = dissipated;
    nums["energy_balance_error"] = scale > 0 ? std::fabs(in - out) / scale : 0.0;
  }
  std::string describe() const override {
    char line[240];
    std::snprintf(line, sizeof line,
                  "mechanics: P-wave speed %.4g m/s, smallest height %.4g m, element / joint frequency %.4g / %.4g "
                  "1/s, damping %.4g Pa s",
                  su_.wave_speed, su_.min_height, su_.omega_element, su_.omega_joint, su_.material.eta);
    std::string text = line;
    if (su_.loading.intact_penalty > 0) {
      std::snprintf(line, sizeof line, "; intact joints implicit (penalty %.3g, per vertex; %d left explicit at fans "
                    "over %d corners)", su_.loading.intact_penalty, su_.fan_fallback, joints::kMaxFan);
      text += line;
    }
    if (p_.mass_scaling != 1) {
      std::snprintf(line, sizeof line,
                    "; mass scaling x%.4g (inertia only): the step is %.3g times the rock density's; watch "
                    "kinetic_energy_ratio",
                    p_.mass_scaling, std::sqrt(p_.mass_scaling));
      text += line;
    }
    if (su_.adaptive_damping) {
      std::snprintf(line, sizeof line,
                    "; quasi-static: mass damping 2 xi omega_1 with xi = %.2g, omega_1 from the Rayleigh quotient "
                    "every 64 steps (start %.4g 1/s, cap %.4g 1/s)",
                    su_.damping_ratio, c_ / (2 * su_.damping_ratio), su_.omega_cap);
      text += line;
    }
    return text;
  }

 private:
  /// The triangles' energy (in-situ part included) plus the joints' elastic energy [J/m].
  real stored_energy(real back = 0) const {
    return mechanics::stored_energy(b_, me_.triangles(), su_.material, back) + joint_elastic();
  }
  real joint_elastic() const {
    return joints::elastic_energy(b_, me_.joints(), me_.x.cspan(), me_.y.cspan(), me_.materials.cspan(), su_.loading);
  }
  real joint_work() const { return sum_entry(b_, me_.j_work.cspan(), 1, 0); }
  /// Adds the per-entity sums of the steps since the last call to the run's (every check; deterministic).
  void take_energy() {
    en_.external += take_sum(b_, me_.b_work, 1, 0);
    en_.pore_fluid += take_sum(b_, me_.t_pore, 2, 0);
    en_.dissipated += take_sum(b_, me_.t_dissipated, 1, 0);
    en_.joint_fluid += take_sum(b_, me_.j_energy, 4, 0);
    en_.joint_fluid += take_sum(b_, me_.wall_work, 1, 0);  // mechanics.fluid_wall = "implicit"
    en_.joint_viscous += take_sum(b_, me_.j_energy, 4, 1);
    en_.joint_viscous += take_sum(b_, me_.v_work, 1, 0);  // the implicit intact springs (vertex solve)
    en_.contact += take_sum(b_, me_.c_work, 1, 0);
    pending_ = false;
  }
  /// Kinetic over strain energy (-1 before any strain): inertia still matters above a few percent.
  static real energy_ratio(real kinetic, real strain) { return strain > 0 ? kinetic / strain : -1; }
  /// Quasi-static: the lowest mode's frequency, the smaller Rayleigh quotient of the displacement shape
  /// (omega^2 = 2 W / sum m |u|^2, W the triangles' strain energy) and of the motion's shape
  /// (v^T K v / v^T M v), sets c = 2 xi omega (capped); the next step measures the unbalanced force.
  void adapt_damping() {
    const real w = mechanics::strain_energy(b_, me_.triangles(), su_.material);
    const real d = mechanics::mass_displacement2(b_, me_.triangles(), me_.x_ref.cspan(), me_.y_ref.cspan());
    real omega = w > 0 && d > 0 ? std::sqrt(2 * w / d) : INFINITY;  // the displacement's shape
    const real wv = mechanics::velocity_strain_energy(b_, me_.triangles(), su_.material);
    const real ke = mechanics::kinetic_energy(b_, me_.triangles());
    if (wv > 0 && ke > 0) omega = std::fmin(omega, std::sqrt(wv / ke));  // the motion's shape
    if (omega < INFINITY) {
      omega1_ = std::fmin(omega, su_.omega_cap);
      c_ = 2 * su_.damping_ratio * omega1_;
    }
    mechanics::copy_velocities(b_, me_.triangles(), me_.vx_before.span(), me_.vy_before.span());
    measure_ = true;
  }

  B b_;
  const Model& m_;
  const MechanicsSetup& su_;
  MechanicsState<B>& me_;
  const Params& p_;
  joints::FluidLoad fluid_{};
  mechanics::PoreLoad pore_{};
  real c_;                         // mass damping of the next steps [1/s]
  bool moved_ = false;  // the joints keep the last step's gaps (joints::forces counts the work on their move)
  real omega1_ = NAN, ratio_ = -1;  // adaptive: last omega_1 estimate; last unbalanced-force ratio
  real h_ = 0, fluid_omega_dt_ = 0;  // the run's step; the largest omega dt of the fluid's wall spring so far
  bool measure_ = false, restarted_ = false;
  EnergySums en_;
  real h_last_ = 0, t_last_ = 0;  // the last step and the time after it (restart: 0, the output's state)
  bool have_reference_ = false, pending_ = false;  // reference set (or read); per-entity sums not yet reduced
};

}  // namespace hfdem
