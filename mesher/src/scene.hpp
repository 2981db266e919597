// Scene file (TOML, SPEC §3): parsed and validated into plain structs; unknown keys are errors.
#pragma once
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "model.hpp"

namespace hfdem::mesher {

struct Point {
  double x = 0, y = 0;
};

/// [[mesh.refine]]: a box meshed at its own size (grading to mesh.size outside).
struct RefineBox {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0, size = 0;
};

struct FractureSpec {
  Point from, to;
  FractureFlow flow = FractureFlow::Conductive;
  double aperture = 1e-4;
  double permeability = -1, normal_permeability = -1, exchange_coefficient = -1;  // -1 = unset
  double friction_angle = -1;  // -1 = rock's
  bool open_crossing = false;  // intersection = "open": joins the branches of other open fractures at one node
};

/// A [[fracture_set]]: its fractures are s.fractures[first, first + count).
struct FractureSet {
  std::string source;  // the DFN file read (resolved path); empty for a random set
  bool random = false;
  std::size_t first = 0, count = 0;
  std::vector<std::pair<Point, Point>> segments;  // random: the realisation, as sampled
};

struct PathSpec {
  Point from, to;
  double tensile_strength = -1, fracture_energy_I = -1, fracture_energy_II = -1, cohesion = -1,
         friction_angle = -1;  // -1 = rock's
  double aperture = 1e-6;      // residual hydraulic aperture once broken [m] (fracture_flow with fracturing)
};

/// [[rock_zone]]: the triangles whose centroids lie in `box` (a later entry wins) take this rock; its box
/// sides inside the domain are meshed as element edges. -1: the [rock]'s value.
struct RockZoneSpec {
  std::array<double, 4> box{};  // x0, y0, x1, y1
  double young_modulus = -1, poisson_ratio = -2, density = -1, tensile_strength = -1, cohesion = -1,
         friction_angle = -1, fracture_energy_I = -1, fracture_energy_II = -1, permeability = -1, porosity = -1;
};

struct BoundarySpec {
  int side = 0;                 // -1: selected by box
  std::array<double, 4> box{};  // x0, y0, x1, y1: the boundary edges whose midpoints lie inside
  PoreBc pore = PoreBc::None;
  double value = 0;
  bool fix_x = false, fix_y = false, has_velocity = false;
  Point traction, velocity;
  double ramp = 0;  // the traction rises linearly over this time [s]
  bool mechanical() const { return fix_x || fix_y || has_velocity || traction.x != 0 || traction.y != 0; }
};

struct InjectionSpec {
  Point at;
  double rate = 0;
};

struct Scene {
  std::string file, text, title;
  std::vector<Point> domain;  // counter-clockwise polygon
  bool is_rectangle = false;
  double mesh_size = 0, fracture_size = 0;
  std::vector<RefineBox> refine;
  int mesh_algorithm = 6;    // mesh.algorithm: gmsh Mesh.Algorithm (6 Frontal-Delaunay, 5 Delaunay, 1 MeshAdapt)
  double mesh_jitter = 0;    // mesh.jitter: interior vertices moved by up to this times their shortest edge
  double max_triangles = 1e7;  // mesh.max_triangles: larger meshes are refused before meshing
  Params params;
  std::vector<FractureSpec> fractures;  // [[fracture]] entries, then each [[fracture_set]]'s in order
  std::vector<FractureSet> fracture_sets;
  std::vector<PathSpec> paths;
  /// mechanics.growth = "anywhere": every rock joint may break into the fracture network; the model holds
  /// them as one more fracture path with the rock's strengths (after the declared ones).
  bool growth_anywhere = false;
  double growth_aperture = 1e-6;  // mechanics.growth_aperture: residual aperture of a broken rock joint [m]
  std::vector<RockZoneSpec> zones;
  std::vector<BoundarySpec> boundaries;
  std::vector<InjectionSpec> injections;
  /// Diagonal of the domain's bounding box [m]; geometric tolerances are relative to it.
  double extent() const;
};

/// `--set KEY=VALUE` overrides, applied to the parsed scene before validation, in order.
using Overrides = std::vector<std::pair<std::string, std::string>>;

/// Parses and validates `path`; throws hfdem::Error with "FILE: key: message".
Scene read_scene(const std::string& path, const Overrides& set = {});
/// Same, from text (`name` for messages).
Scene parse_scene(const std::string& text, const std::string& name, const Overrides& set = {});

}  // namespace hfdem::mesher
