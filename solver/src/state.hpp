// Structure-of-arrays state of a run, one struct per module; a module that is off holds nothing.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "backend/array.hpp"
#include "model.hpp"
#include "kernels/contact.hpp"
#include "kernels/coupling.hpp"
#include "kernels/fracture_flow.hpp"
#include "kernels/joints.hpp"
#include "kernels/mechanics.hpp"
#include "kernels/pore_flow.hpp"

namespace hfdem {

/// Host-side inputs of the pore-flow module, derived from the model (volumes, Biot modulus, BCs).
struct PoreSetup {
  std::vector<real> tri_x, tri_y, mobility;
  std::vector<real> volume, biot_modulus, inflow, fixed_value, initial;
  std::vector<std::int8_t> fixed;
  real pressure_scale = 1;  // for the relative steady criterion and the blow-up check [Pa]
  std::vector<idx> ex_begin, ex_slot;  // pore node -> exchange slots 4g+j (fracture_flow with pore_flow)
};
PoreSetup make_pore_setup(const Model& m);

/// Host-side inputs of the fracture-flow module: per-segment transmissivity and exchange (docs/theory.md).
struct FractureSetup {
  std::vector<real> length, transmissivity, exchange, head_drop;
  std::vector<real> aperture0, permeability;  // per segment: initial aperture, k_f (-1: cubic law)
  std::vector<std::int8_t> conductive;
  std::vector<real> volume, inflow, fixed_value, initial;
  std::vector<std::int8_t> fixed;
  real pressure_scale = 1;
};
/// `with_pore`: exchange with the pore nodes is on (pore_flow and fracture_flow both on).
FractureSetup make_fracture_setup(const Model& m, bool with_pore);
/// The junctions' conductances (kernels/fracture_flow.hpp) from the set-up apertures, per branch node.
std::vector<real> junction_conductance(const Model& m, const FractureSetup& fs);
/// Adds the pore node -> exchange slot lists to `ps`.
void add_exchange_slots(const Model& m, PoreSetup& ps);

/// Per junction branch node (`/fracture_nodes/junction_node`): the one segment it ends, and its fracture.
inline std::vector<idx> junction_segments(const Model& m) {
  std::vector<idx> g(m.fjunc_node.size());
  for (std::size_t i = 0; i < g.size(); ++i) g[i] = m.fnode_seg[m.fnode_seg_begin[m.fjunc_node[i]]];
  return g;
}
inline std::vector<idx> junction_fractures(const Model& m) {
  std::vector<idx> f = junction_segments(m);
  for (idx& v : f) v = m.fseg_fracture[v];
  return f;
}

template <class B>
struct PoreFlowState {
  Array<real, B> tri_x, tri_y, mobility, mobility0;  // mobility0: k0/mu, kept when eq 27 updates mobility
  Array<idx, B> tri_pore;
  Array<real, B> pressure, volume, biot_modulus, inflow, fixed_value, q_corner, check, dt_node;
  Array<std::int8_t, B> fixed;
  Array<idx, B> corner_begin, corner, ex_begin, ex_slot;
  // Eq 20: pore nodes split along fracture paths act as one while the path's joints are intact;
  // groups of two or more nodes, CSR (empty when none), rebuilt when joints break.
  Array<idx, B> group_begin, group_node;
  idx grouped_broken = -1;  // broken joints when the groups were built

  PoreFlowState(const Model& m, const PoreSetup& s)
      : tri_x("pore_flow", s.tri_x),
        tri_y("pore_flow", s.tri_y),
        mobility("pore_flow", s.mobility),
        tri_pore("pore_flow", m.tri_pore),
        pressure("pore_flow", s.initial),
        volume("pore_flow", s.volume),
        biot_modulus("pore_flow", s.biot_modulus),
        inflow("pore_flow", s.inflow),
        fixed_value("pore_flow", s.fixed_value),
        q_corner("pore_flow", static_cast<idx>(m.tri_pore.size())),
        check("pore_flow", s.initial),
        dt_node("pore_flow", static_cast<idx>(s.initial.size())),
        fixed("pore_flow", s.fixed),
        corner_begin("pore_flow", m.pore_corner_begin),
        corner("pore_flow", m.pore_corner),
        ex_begin("pore_flow", s.ex_begin),
        ex_slot("pore_flow", s.ex_slot) {}

  pore_flow::TriangleView triangles() const {
    return {tri_pore.size() / 3, tri_x.cspan(), tri_y.cspan(), tri_pore.cspan(), mobility.cspan()};
  }
  pore_flow::PoreView nodes() {
    return {pressure.size(),    pressure.span(),     volume.cspan(),       biot_modulus.cspan(),
            inflow.cspan(),     fixed.cspan(),       fixed_value.cspan(),  corner_begin.cspan(),
            corner.cspan(),     ex_begin.cspan(),    ex_slot.cspan()};
  }
};

template <class B>
struct FractureFlowState {
  Array<idx, B> node, face_pore, seg_begin, seg;
  Array<real, B> length, transmissivity, exchange, head_drop;
  Array<real, B> pressure, volume, inflow, fixed_value, q, ex, check, dt_node;
  Array<std::int8_t, B> fixed;
  real bulk_modulus;
  // Coupled to mechanics (coupling.hpp): the joint corners of each segment, apertures, volume changes.
  Array<idx, B> link_corner, link_joint;
  Array<real, B> aperture0, permeability, aperture, fluid;  // fluid: volume held per node [m^2]
  Array<real, B> exchange0, ex_step;  // with pore flow: set-up exchange; the step's mean exchange fluxes
  Array<std::int8_t, B> conductive, dormant;
  Array<std::int8_t, B> end0;  // mechanics.fluid_wall: joint end at each segment's node 0
  Array<real, B> open_end;     // mechanics.fluid_wall: 2 per segment, the opening at each node
  // Junctions under the intersection rule: branch nodes, their segments and fractures, and conductances.
  Array<idx, B> j_begin, j_node, j_seg, j_fracture;
  Array<real, B> j_conductance;

  coupling::FractureLink link(Span<const real> damage) const {
    return {link_corner.cspan(), aperture0.cspan(), permeability.cspan(), conductive.cspan(),
            link_joint.cspan(),  dormant.cspan(),   damage,              viscosity,
            exchange0.cspan(),   end0.cspan()};
  }
  real viscosity = 1e-3;

  FractureFlowState(const Model& m, const FractureSetup& s, bool with_pore)
      : node("fracture_flow", m.fseg_node),
        face_pore("fracture_flow", m.fseg_face_pore),
        seg_begin("fracture_flow", m.fnode_seg_begin),
        seg("fracture_flow", m.fnode_seg),
        length("fracture_flow", s.length),
        transmissivity("fracture_flow", s.transmissivity),
        exchange("fracture_flow", s.exchange),
        head_drop("fracture_flow", s.head_drop),
        pressure("fracture_flow", s.initial),
        volume("fracture_flow", s.volume),
        inflow("fracture_flow", s.inflow),
        fixed_value("fracture_flow", s.fixed_value),
        q("fracture_flow", m.n_fsegs()),
        ex("fracture_flow", with_pore ? 4 * m.n_fsegs() : 0),
        check("fracture_flow", s.initial),
        dt_node("fracture_flow", static_cast<idx>(s.initial.size())),
        fixed("fracture_flow", s.fixed),
        bulk_modulus(m.params.fluid_bulk_modulus),
        aperture0("fracture_flow", s.aperture0),
        aperture("fracture_flow", s.aperture0),
        conductive("fracture_flow", s.conductive),
        j_begin("fracture_flow", m.fjunc_begin),
        j_node("fracture_flow", m.fjunc_node),
        j_seg("fracture_flow", junction_segments(m)),
        j_fracture("fracture_flow", junction_fractures(m)),
        j_conductance("fracture_flow", static_cast<idx>(m.fjunc_node.size())),
        viscosity(m.params.viscosity) {}

  fracture_flow::JunctionView junctions() const {
    return {static_cast<idx>(j_begin.size()) - 1, j_begin.cspan(), j_node.cspan(), j_seg.cspan(), j_fracture.cspan()};
  }
  /// The junctions' conductances from the segments' current transmissivity, aperture and the nodes' room.
  void update_junctions(B b) {
    fracture_flow::junction_conductance(b, junctions(), transmissivity.cspan(), aperture.cspan(), conductive.cspan(),
                                        volume.cspan(), viscosity, j_conductance.span());
  }

  fracture_flow::SegmentView segments() const {
    return {length.size(),     node.cspan(),      length.cspan(), transmissivity.cspan(),
            exchange.cspan(),  head_drop.cspan(), face_pore.cspan()};
  }
  fracture_flow::NodeView nodes() {
    return {pressure.size(), pressure.span(), volume.cspan(),    inflow.cspan(),
            fixed.cspan(),   fixed_value.cspan(), seg_begin.cspan(), seg.cspan()};
  }
};

/// Host-side inputs of the mechanics module: corner nodes, element matrices, boundary rows, joints and
/// their materials, and the stable step (docs/numerics.md §mechanics).
struct MechanicsSetup {
  std::vector<real> x0, y0;        // 3 per triangle: initial corner positions
  std::vector<real> dm_inv, mass;  // 4 and 1 per triangle
  std::vector<real> area0;         // 1 per triangle
  std::vector<idx> edge_joint, bc; // 3 and 1 per triangle
  std::vector<std::int8_t> b_fix;  // 3 per boundary row
  std::vector<real> b_velocity, b_load;  // 6 per boundary row
  std::vector<real> b_ramped;      // 6 per boundary row: the ramped part of the load (tractions with a ramp)
  std::vector<real> b_ramp;        // 3 per boundary row: its ramp time [s]
  std::vector<idx> b_entry;        // 3 per boundary row: [[boundary]] entry whose reaction the corner adds to, or -1
  std::vector<idx> j_corner;       // 4 per joint
  std::vector<real> j_length0, j_damage, j_break_time;
  std::vector<std::int8_t> j_material, j_mode;
  std::vector<joints::JointMaterial> materials;  // 0 rock, 1 + path, 1 + paths + fracture
  // Implicit intact joints (joints::implicit_solve): which joints, and the vertex groups of their corners.
  std::vector<std::int8_t> j_implicit;
  std::vector<idx> v_corner_begin, v_corner, v_end_begin, v_end;
  std::vector<std::int8_t> v_end_local;
  std::vector<idx> v_fend_begin, v_fend;  // mechanics.fluid_wall: per vertex the ends not in v_end that hold fluid
  std::vector<std::int8_t> v_fend_local;
  idx fan_fallback = 0;            // joints left explicit: a vertex of theirs has more than kMaxFan corners
  mechanics::Material material;
  // Rock zones ([[rock_zone]]): per zone (0 the [rock]) its constants, per triangle its zone, per joint the
  // E its stiffness takes, the first zone's joint material. Empty without zones.
  std::vector<mechanics::Material> zone_material;
  std::vector<std::int8_t> tri_zone;
  std::vector<real> j_young;
  idx first_zone_material = 1 << 30;
  joints::Loading loading;
  real gravity_y = 0;              // body acceleration [m/s^2]
  real mass_damping = 0;           // c of -c m v [1/s]: the scene's, or the adaptive one's start value
  bool adaptive_damping = false;   // quasi-static without mass_damping: c = 2 xi omega_1, re-estimated
  real damping_ratio = 0;          // xi of the lowest mode (adaptive)
  real omega_cap = 0;              // largest omega_1 estimate the adaptive damping takes [1/s]
  real wave_speed = 0;             // plane-strain P-wave speed [m/s]
  real omega_element = 0, omega_joint = 0;  // largest angular frequencies of elements and joints [1/s]
  real critical_dt = 0;            // 2/omega, reduced for damping
  bool contact = false;            // search separated faces (contact.hpp)
  contact::Params contact_params;
  real skin = 0;                   // contact search distance [m]
  real min_height = 0;             // smallest triangle height [m]
  real extent = 0;                 // domain size: the larger side of its bounding box [m]
  // The solid works about the centre of the model's bounding box (x0, y0 and every position are relative
  // to it): a domain far from the scene's origin keeps the bits of small moves (docs/numerics.md).
  real origin_x = 0, origin_y = 0;
};
MechanicsSetup make_mechanics_setup(const Model& m);

template <class B>
struct MechanicsState {
  Array<real, B> x, y, vx, vy, dm_inv, mass;
  Array<idx, B> edge_joint, bc;
  Array<std::int8_t, B> b_fix;
  Array<real, B> b_velocity, b_load, b_reaction, b_ramped, b_ramp;
  Array<idx, B> j_corner;
  Array<real, B> j_length0, j_damage, j_slip, j_break_time, j_work, j_force, stress;
  Array<std::int8_t, B> j_material, j_mode;
  Array<joints::JointMaterial, B> materials;
  Array<mechanics::Material, B> zone_material;  // rock zones: per zone; empty without
  Array<std::int8_t, B> tri_zone;
  Array<real, B> j_young;
  // Contact: candidate pairs, their forces, the gather lists, the positions at the last search.
  Array<idx, B> c_node, c_e0, c_e1, c_tri_row, c_row_begin, c_slot;
  Array<real, B> c_force, x_search, y_search;
  Array<real, B> area_prev;  // per triangle, at the end of the last step (coupling.hpp)
  Array<real, B> volume_rate;  // per triangle: the step's volume-change outflow per corner (pore substeps)
  Array<idx, B> j_end_fnode;  // 2 per joint: fracture node at each end when fracture flow is coupled, else -1
  Array<idx, B> j_segment;    // 1 per joint: the fracture segment on it when coupled, else -1
  // Adaptive (quasi-static) damping: initial positions, and the velocities before a measured step.
  Array<real, B> x_ref, y_ref, vx_before, vy_before;
  // Implicit intact joints: joint flags, release offsets, the springs of the step, the vertex groups.
  Array<std::int8_t, B> j_implicit, v_end_local;
  Array<real, B> j_shift, j_spring;
  Array<idx, B> v_corner_begin, v_corner, v_end_begin, v_end;
  Array<idx, B> v_fend_begin, v_fend;  // mechanics.fluid_wall = "implicit" (kernels/fluid_wall.hpp)
  Array<real, B> wall_work;            // mechanics.fluid_wall: per vertex, the work of the wall solve's dp
  Array<real, B> wall_rate;            // mechanics.fluid_wall: per joint end, the opening rate at the step's start
  Array<std::int8_t, B> v_fend_local;
  // Energy balance: the step's works summed per triangle (dissipated; pore work and last pressure when
  // coupled), boundary row, joint (4: fluid work, viscous dissipation, last wall force per end) and contact
  // pair until reduced; initial y for gravity's work.
  Array<real, B> t_dissipated, t_pore, b_work, j_energy, c_work, y_start;
  Array<real, B> j_rate, v_work;  // undamped: gap rates per joint end, the vertex solve's work per vertex
  idx searched_broken = -1;  // broken joints at the last search
  long long searches = 0;

  MechanicsState(const MechanicsSetup& s)
      : x("mechanics", s.x0),
        y("mechanics", s.y0),
        vx("mechanics", static_cast<idx>(s.x0.size())),
        vy("mechanics", static_cast<idx>(s.x0.size())),
        dm_inv("mechanics", s.dm_inv),
        mass("mechanics", s.mass),
        edge_joint("mechanics", s.edge_joint),
        bc("mechanics", s.bc),
        b_fix("mechanics", s.b_fix),
        b_velocity("mechanics", s.b_velocity),
        b_load("mechanics", s.b_load),
        b_reaction("mechanics", static_cast<idx>(s.b_load.size())),
        b_ramped("mechanics", s.b_ramped),
        b_ramp("mechanics", s.b_ramp),
        j_corner("mechanics", s.j_corner),
        j_length0("mechanics", s.j_length0),
        j_damage("mechanics", s.j_damage),
        j_slip("mechanics", static_cast<idx>(2 * s.j_length0.size())),
        j_break_time("mechanics", s.j_break_time),
        j_work("mechanics", static_cast<idx>(s.j_length0.size())),
        j_force("mechanics", static_cast<idx>(8 * s.j_length0.size())),
        stress("mechanics", static_cast<idx>(3 * s.mass.size())),
        j_material("mechanics", s.j_material),
        j_mode("mechanics", s.j_mode),
        materials("mechanics", s.materials),
        area_prev("mechanics", s.area0),
        volume_rate("mechanics", static_cast<idx>(s.area0.size())),
        t_dissipated("mechanics", static_cast<idx>(s.mass.size())),
        b_work("mechanics", static_cast<idx>(s.b_fix.size() / 3)),
        j_energy("mechanics", static_cast<idx>(4 * s.j_length0.size())) {
    if (s.gravity_y != 0) y_start = Array<real, B>("mechanics", s.y0);
    if (!s.zone_material.empty()) {
      zone_material = Array<mechanics::Material, B>("mechanics", s.zone_material);
      tri_zone = Array<std::int8_t, B>("mechanics", s.tri_zone);
      j_young = Array<real, B>("mechanics", s.j_young);
    }
    if (!s.j_implicit.empty()) {
      const idx nj = static_cast<idx>(s.j_length0.size());
      j_implicit = Array<std::int8_t, B>("mechanics", s.j_implicit);
      j_shift = Array<real, B>("mechanics", 4 * nj);
      j_spring = Array<real, B>("mechanics", 6 * nj);
      if (s.material.eta == 0) {  // undamped: the vertex solve's share of the energy balance (docs/numerics.md)
        j_rate = Array<real, B>("mechanics", 4 * nj);
        v_work = Array<real, B>("mechanics", static_cast<idx>(s.v_corner_begin.size() - 1));
      }
      v_corner_begin = Array<idx, B>("mechanics", s.v_corner_begin);
      v_corner = Array<idx, B>("mechanics", s.v_corner);
      v_end_begin = Array<idx, B>("mechanics", s.v_end_begin);
      v_end = Array<idx, B>("mechanics", s.v_end);
      v_end_local = Array<std::int8_t, B>("mechanics", s.v_end_local);
      if (!s.v_fend_begin.empty()) {
        v_fend_begin = Array<idx, B>("mechanics", s.v_fend_begin);
        v_fend = Array<idx, B>("mechanics", s.v_fend);
        v_fend_local = Array<std::int8_t, B>("mechanics", s.v_fend_local);
      }
    }
    if (!s.adaptive_damping) return;
    x_ref = Array<real, B>("mechanics", s.x0);
    y_ref = Array<real, B>("mechanics", s.y0);
    vx_before = Array<real, B>("mechanics", static_cast<idx>(s.x0.size()));
    vy_before = Array<real, B>("mechanics", static_cast<idx>(s.x0.size()));
  }

  mechanics::TriangleView triangles() {
    return {mass.size(), x.span(), y.span(), vx.span(), vy.span(), dm_inv.cspan(), mass.cspan(), edge_joint.cspan(),
            bc.cspan(), zone_material.cspan(), tri_zone.cspan()};
  }
  mechanics::BoundaryView boundary() {
    return {b_fix.cspan(), b_velocity.cspan(), b_load.cspan(), b_reaction.span(), b_ramped.cspan(), b_ramp.cspan()};
  }
  contact::PairView pairs() { return {c_node.size(), c_node.cspan(), c_e0.cspan(), c_e1.cspan(), c_force.span()}; }
  mechanics::ContactGather gather() const {
    return {c_tri_row.cspan(), c_row_begin.cspan(), c_slot.cspan(), c_force.cspan()};
  }
  joints::JointView joints() {
    return {j_length0.size(), j_corner.cspan(),   j_length0.cspan(), j_material.cspan(), j_damage.span(),
            j_slip.span(),     j_break_time.span(), j_work.span(),     j_mode.span(),      j_implicit.cspan(),
            j_shift.span(),    j_spring.span(),     j_rate.span(),     j_young.cspan()};
  }
  joints::VertexView vertices() const {
    return {v_corner_begin.size() > 0 ? v_corner_begin.size() - 1 : 0, v_corner_begin.cspan(), v_corner.cspan(),
            v_end_begin.cspan(), v_end.cspan(), v_end_local.cspan()};
  }
};

template <class B>
struct State {
  std::optional<PoreFlowState<B>> pore;           // physics.pore_flow
  std::optional<FractureFlowState<B>> fracture;  // physics.fracture_flow
  std::optional<MechanicsState<B>> mech;          // physics.mechanics
};

}  // namespace hfdem
