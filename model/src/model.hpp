// The model that hfdem-mesh writes and hfdem-solve reads: parameters and flat topology arrays.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace hfdem {

enum class JointKind : std::int8_t { Intact = 0, Fracture = 1, Path = 2 };
enum class FractureFlow : std::int8_t { Impervious = 0, Conductive = 1 };
enum class PoreBc : std::int8_t { None = 0, Pressure = 1, Inflow = 2 };
/// Domain sides, in this order everywhere: left, right, bottom, top.
constexpr int kSides = 4;
extern const char* const kSideNames[kSides];

/// Which effects the scene asks for (SPEC §4); absent = false.
struct Physics {
  bool pore_flow = false, fracture_flow = false, mechanics = false, fracturing = false, gravity = false;
  bool contact = true;  // [mechanics] contact: separated faces push on each other
};

/// Scene parameters resolved by the mesher (SI units); defaults live in mesher/src/scene.cpp.
struct Params {
  Physics physics;
  double fluid_density = 1000, viscosity = 1e-3, fluid_bulk_modulus = 2.2e9;
  double permeability = 1e-12, porosity = 0.2, biot_coefficient = 1, biot_modulus = 0;  // 0: from eq 11
  double rock_density = 2700, young_modulus = 17e9, poisson_ratio = 0.2;
  double tensile_strength = 1e6, cohesion = 2e6, friction_angle = 30, fracture_energy_I = 10,
         fracture_energy_II = 50;
  double initial_pore_pressure = 0;
  double permeability_beta = 0, permeability_modulus = 0;  // eq 27 (off at beta = 0): beta, H [Pa]
  double t_end = 1, output_interval = 0.1;
  double max_outputs = 10000;  // refuse a run that would write more outputs (time.max_outputs)
  bool quasi_static = true;  // mechanics.regime: quasi-static (adaptive low-mode damping) or dynamic
  bool steady = false;
  double steady_tolerance = 1e-6;  // largest |dp/dt| / pressure scale [1/s]
  double dt_safety = 0.9;          // fraction of each module's critical step
  bool fracture_implicit = false;  // [time] fracture_flow = "implicit": backward Euler (coupled runs)
  bool fluid_wall_implicit = false;  // mechanics.fluid_wall = "implicit": wall pressure at the step's end volume
  // Mechanics (docs/scene.md [mechanics], [in_situ_stress]).
  double damping = -1;             // viscous damping mu of eq 21 [Pa s]; -1: half of critical (docs/numerics.md)
  double mass_scaling = 1;         // inertia of the rock x this (not its weight): a speed knob, reported
  double mass_damping = -1;        // nodal damping force -c m v [1/s]; -1: adaptive (quasi-static) or 0 (dynamic)
  double joint_penalty = 10;       // explicit joint stiffness kn = kt = joint_penalty * E / L0 (released, contact)
  double intact_penalty = 1e4;     // implicit intact joints' kn = intact_penalty * E / L0; 0: intact joints explicit
  double in_situ_x = 0, in_situ_y = 0, in_situ_xy = 0;  // compressive magnitudes [Pa]
  std::array<PoreBc, kSides> pore_bc{};
  std::array<double, kSides> pore_bc_value{};
};

/// One rock's values, resolved: the [rock]'s or a [[rock_zone]]'s (Model::rock).
struct RockValues {
  double young, poisson, density, tensile, cohesion, friction, energy_I, energy_II, permeability, porosity;
};

struct Model {
  std::string title, scene_toml;
  Params params;
  // Mesh vertices (gmsh nodes).
  std::vector<double> vx, vy;
  // Triangles, counter-clockwise: corner m of triangle e is slot 3e+m (its own mechanical node).
  std::vector<std::int32_t> tri_vertex;  // 3 per triangle
  std::vector<std::int32_t> tri_pore;    // 3 per triangle: pore node of each corner
  // Joints: one per internal edge. Local edge m of a triangle joins corners m and m+1.
  std::vector<std::int32_t> joint_tri;   // 2 per joint
  std::vector<std::int8_t> joint_edge;   // 2 per joint
  std::vector<std::int8_t> joint_kind;   // JointKind
  std::vector<std::int32_t> joint_fracture;  // fracture index (Fracture) or path index (Path), else -1
  // Boundary edges.
  std::vector<std::int32_t> bedge_tri;
  std::vector<std::int8_t> bedge_edge, bedge_side;  // side: 0..3 (kSideNames)
  // Mechanical boundary conditions per boundary edge (resolved from [[boundary]] by side or box).
  std::vector<std::int32_t> bedge_bc;      // index of the [[boundary]] entry that constrains or loads it, or -1
  std::vector<std::int8_t> bedge_fix;      // bit 0: x, bit 1: y
  std::vector<double> bedge_traction;      // 2 per edge [Pa]
  std::vector<double> bedge_velocity;      // 2 per edge: prescribed velocity of fixed components [m/s]
  std::vector<double> bedge_ramp;          // per edge: the traction rises linearly over this time [s] (0: at once)
  // Pore nodes and the pore node -> corner slots (3e+m) gather list.
  std::vector<std::int32_t> pore_vertex;
  std::vector<std::int32_t> pore_corner_begin, pore_corner;
  // Fractures (after clipping), per [[fracture]] entry.
  std::vector<std::int8_t> frac_flow;  // FractureFlow
  std::vector<double> frac_aperture, frac_permeability, frac_normal_permeability, frac_exchange;  // -1 = unset
  std::vector<double> frac_friction;  // friction angle of the faces [deg]
  // Fracture paths, per [[fracture_path]] entry (resolved: rock values where the scene gives none).
  std::vector<double> path_tensile, path_cohesion, path_friction, path_energy_I, path_energy_II;
  // Fracture flow nodes (one per mesh vertex on a fracture) and segments (one per fracture edge).
  std::vector<std::int32_t> fnode_vertex;
  std::vector<std::int32_t> fseg_node;       // 2 per segment
  std::vector<std::int32_t> fseg_joint;      // the joint on which the segment lies
  std::vector<std::int32_t> fseg_fracture;   // fracture index
  std::vector<std::int32_t> fseg_face_pore;  // 4 per segment: face 0 (node0, node1), face 1 (node0, node1)
  std::vector<std::int32_t> fnode_seg_begin, fnode_seg;  // fracture node -> segment gather list
  // Junctions under the intersection rule (docs/theory.md): each branch end has its own fracture node,
  // listed here per junction (CSR); an open junction is one shared node instead and is not listed.
  std::vector<std::int32_t> fjunc_begin{0}, fjunc_node;
  // Rock zones, per [[rock_zone]] entry (resolved: the [rock]'s values where the scene gives none), and
  // per triangle its zone: 0 the [rock], 1 + entry. Both empty: one rock.
  std::vector<double> zone_young, zone_poisson, zone_density, zone_tensile, zone_cohesion, zone_friction,
      zone_energy_I, zone_energy_II, zone_permeability, zone_porosity;
  std::vector<std::int8_t> tri_zone;
  // Injections: the fracture node nearest to each [[injection]].at, and its rate [m^2/s].
  std::vector<std::int32_t> inj_node;
  std::vector<double> inj_rate;

  std::int32_t n_vertices() const { return static_cast<std::int32_t>(vx.size()); }
  std::int32_t n_triangles() const { return static_cast<std::int32_t>(tri_vertex.size() / 3); }
  std::int32_t n_joints() const { return static_cast<std::int32_t>(joint_kind.size()); }
  std::int32_t n_pore() const { return static_cast<std::int32_t>(pore_vertex.size()); }
  std::int32_t n_fnodes() const { return static_cast<std::int32_t>(fnode_vertex.size()); }
  std::int32_t n_fsegs() const { return static_cast<std::int32_t>(fseg_joint.size()); }
  std::int32_t n_bedges() const { return static_cast<std::int32_t>(bedge_tri.size()); }
  std::int32_t n_zones() const { return static_cast<std::int32_t>(zone_young.size()); }
  /// Triangle e's rock: 0 the [rock], 1 + its [[rock_zone]].
  std::int32_t zone_of(std::int32_t e) const { return tri_zone.empty() ? 0 : tri_zone[e]; }
  /// Rock z's values: 0 the [rock], 1 + a [[rock_zone]].
  RockValues rock(std::int32_t z) const {
    const Params& p = params;
    if (z == 0)
      return {p.young_modulus, p.poisson_ratio, p.rock_density,      p.tensile_strength, p.cohesion,
              p.friction_angle, p.fracture_energy_I, p.fracture_energy_II, p.permeability, p.porosity};
    const std::size_t i = static_cast<std::size_t>(z - 1);
    return {zone_young[i],    zone_poisson[i],  zone_density[i],   zone_tensile[i],      zone_cohesion[i],
            zone_friction[i], zone_energy_I[i], zone_energy_II[i], zone_permeability[i], zone_porosity[i]};
  }
  /// Permeability [m^2] of triangle e's rock.
  double permeability_of(std::int32_t e) const { return rock(zone_of(e)).permeability; }
  /// Number of [[boundary]] entries with mechanical conditions (1 + largest bedge_bc).
  std::int32_t n_mech_bc() const;
  /// Junctions: listed ones (intersection rule) and open ones (a shared node of three or more segments).
  std::int32_t n_junctions() const;
  /// Per fracture node, the listed junction it is a branch node of, or -1.
  std::vector<std::int32_t> fnode_junction() const;
  /// Listed junctions (intersection rule) only.
  std::int32_t n_rule_junctions() const { return static_cast<std::int32_t>(fjunc_begin.size()) - 1; }
  /// Extra pore nodes created by splitting across fractures.
  std::int32_t n_split() const { return n_pore() - n_vertices(); }
};

/// Writes `m` to `path` (through a temporary file renamed when complete).
void write_model(const std::string& path, const Model& m);
/// Reads and validates a model at `loc` (a file root or the /model group of results).
Model read_model(long long loc, const std::string& file);
/// Opens `path`, checks kind and schema version, and reads it.
Model read_model_file(const std::string& path);
/// Reads the model copy (/model) of an open results file; `path` names it in errors.
Model read_results_model(long long root, const std::string& path);
/// Checks the root attributes `kind` and `schema_version` of an open file; `what` names it in errors.
void check_kind(long long root, const std::string& path, const char* kind, long long version, const char* what,
                long long oldest = -1);
/// Checks every index array against its range; throws naming the dataset and entry.
void validate_model(const Model& m, const std::string& file);

}  // namespace hfdem
