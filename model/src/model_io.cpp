// Model file: HDF5 in and out (layout: docs/formats.md), written via a temporary file and a rename.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

#include "h5file.hpp"
#include "model.hpp"
#include "schema.hpp"

namespace hfdem {

const char* const kSideNames[kSides] = {"left", "right", "bottom", "top"};

std::int32_t Model::n_junctions() const {
  std::int32_t n = 0;
  for (std::size_t c = 0; c + 1 < fnode_seg_begin.size(); ++c)
    if (fnode_seg_begin[c + 1] - fnode_seg_begin[c] >= 3) ++n;
  return n + n_rule_junctions();
}

std::vector<std::int32_t> Model::fnode_junction() const {
  std::vector<std::int32_t> j(fnode_vertex.size(), -1);
  for (std::int32_t jj = 0; jj < n_rule_junctions(); ++jj)
    for (std::int32_t i = fjunc_begin[jj]; i < fjunc_begin[jj + 1]; ++i) j[fjunc_node[i]] = jj;
  return j;
}

std::int32_t Model::n_mech_bc() const {
  std::int32_t n = 0;
  for (std::int32_t b : bedge_bc) n = b + 1 > n ? b + 1 : n;
  return n;
}

namespace {
using namespace schema;

/// Visits every scalar parameter as (name, value&): one list for writing and reading.
template <class P, class F>
void for_each_param(P& p, F f) {
  f("fluid_density", p.fluid_density);
  f("viscosity", p.viscosity);
  f("fluid_bulk_modulus", p.fluid_bulk_modulus);
  f("permeability", p.permeability);
  f("porosity", p.porosity);
  f("biot_coefficient", p.biot_coefficient);
  f("biot_modulus", p.biot_modulus);
  f("rock_density", p.rock_density);
  f("young_modulus", p.young_modulus);
  f("poisson_ratio", p.poisson_ratio);
  f("tensile_strength", p.tensile_strength);
  f("cohesion", p.cohesion);
  f("friction_angle", p.friction_angle);
  f("fracture_energy_I", p.fracture_energy_I);
  f("fracture_energy_II", p.fracture_energy_II);
  f("initial_pore_pressure", p.initial_pore_pressure);
  f("permeability_beta", p.permeability_beta);
  f("permeability_modulus", p.permeability_modulus);
  f("end", p.t_end);
  f("output_interval", p.output_interval);
  f("max_outputs", p.max_outputs);
  f("steady_tolerance", p.steady_tolerance);
  f("dt_safety", p.dt_safety);
  f("damping", p.damping);
  f("mass_damping", p.mass_damping);
  f("mass_scaling", p.mass_scaling);
  f("joint_penalty", p.joint_penalty);
  f("intact_penalty", p.intact_penalty);
  f("in_situ_x", p.in_situ_x);
  f("in_situ_y", p.in_situ_y);
  f("in_situ_xy", p.in_situ_xy);
}

/// Visits every switch as (name, bool&).
template <class P, class F>
void for_each_switch(P& p, F f) {
  f("pore_flow", p.physics.pore_flow);
  f("fracture_flow", p.physics.fracture_flow);
  f("mechanics", p.physics.mechanics);
  f("fracturing", p.physics.fracturing);
  f("gravity", p.physics.gravity);
  f("contact", p.physics.contact);
  f("steady", p.steady);
  f("fracture_implicit", p.fracture_implicit);
  f("quasi_static", p.quasi_static);
  f("fluid_wall_implicit", p.fluid_wall_implicit);
}

void write_params(hid_t g, const Params& p) {
  for_each_switch(p, [&](const char* k, bool v) { h5::set_attr(g, k, static_cast<long long>(v)); });
  for_each_param(p, [&](const char* k, double v) { h5::set_attr(g, k, v); });
  std::vector<std::int8_t> kind(kSides);
  std::vector<double> val(kSides);
  for (int s = 0; s < kSides; ++s) {
    kind[s] = static_cast<std::int8_t>(p.pore_bc[s]);
    val[s] = p.pore_bc_value[s];
  }
  h5::write(g, "pore_bc_kind", kind);
  h5::write(g, "pore_bc_value", val);
}

/// Parameters added after schema 3's first models: a model without them keeps the default (their
/// mass_damping is always set, so quasi_static does not change them).
bool added_later(const char* k) {
  for (const char* n : {"quasi_static", "max_outputs", "mass_scaling", "intact_penalty", "fluid_wall_implicit"})
    if (std::string(k) == n) return true;
  return false;
}

Params read_params(hid_t g, const std::string& f) {
  Params p;
  for_each_switch(p, [&](const char* k, bool& v) {
    if (!added_later(k) || h5::has_attr(g, k)) v = h5::get_int(g, k, f) != 0;
  });
  for_each_param(p, [&](const char* k, double& v) {
    if (!added_later(k) || h5::has_attr(g, k)) v = h5::get_double(g, k, f);
  });
  if (!h5::has_attr(g, "intact_penalty")) p.intact_penalty = 0;  // models from before: explicit intact joints
  auto kind = h5::read<std::int8_t>(g, "pore_bc_kind", f);
  auto val = h5::read<double>(g, "pore_bc_value", f);
  if (kind.size() != kSides || val.size() != kSides) throw Error(f + ": parameters/pore_bc_* must have 4 entries");
  for (int s = 0; s < kSides; ++s) {
    if (kind[s] < 0 || kind[s] > 2) throw Error(f + ": parameters/pore_bc_kind[" + std::to_string(s) + "] out of range");
    p.pore_bc[s] = static_cast<PoreBc>(kind[s]);
    p.pore_bc_value[s] = val[s];
  }
  return p;
}

/// Visits every dataset of the model as (group, name, vector&): one list for writing and reading.
template <class M, class F>
void for_each_dataset(M& m, F f) {
  f(kVertices, "x", m.vx);
  f(kVertices, "y", m.vy);
  f(kTriangles, "vertex", m.tri_vertex);
  f(kTriangles, "pore_node", m.tri_pore);
  f(kJoints, "triangle", m.joint_tri);
  f(kJoints, "edge", m.joint_edge);
  f(kJoints, "kind", m.joint_kind);
  f(kJoints, "fracture", m.joint_fracture);
  f(kBoundary, "triangle", m.bedge_tri);
  f(kBoundary, "edge", m.bedge_edge);
  f(kBoundary, "side", m.bedge_side);
  f(kBoundary, "bc", m.bedge_bc);
  f(kBoundary, "fix", m.bedge_fix);
  f(kBoundary, "traction", m.bedge_traction);
  f(kBoundary, "velocity", m.bedge_velocity);
  f(kBoundary, "ramp", m.bedge_ramp);
  f(kPore, "vertex", m.pore_vertex);
  f(kPore, "corner_begin", m.pore_corner_begin);
  f(kPore, "corner", m.pore_corner);
  f(kFractures, "flow", m.frac_flow);
  f(kFractures, "aperture", m.frac_aperture);
  f(kFractures, "permeability", m.frac_permeability);
  f(kFractures, "normal_permeability", m.frac_normal_permeability);
  f(kFractures, "exchange_coefficient", m.frac_exchange);
  f(kFractures, "friction_angle", m.frac_friction);
  f(kPaths, "tensile_strength", m.path_tensile);
  f(kPaths, "cohesion", m.path_cohesion);
  f(kPaths, "friction_angle", m.path_friction);
  f(kPaths, "fracture_energy_I", m.path_energy_I);
  f(kPaths, "fracture_energy_II", m.path_energy_II);
  f(kFracNodes, "vertex", m.fnode_vertex);
  f(kFracNodes, "segment_begin", m.fnode_seg_begin);
  f(kFracNodes, "segment", m.fnode_seg);
  f(kFracNodes, "junction_begin", m.fjunc_begin);
  f(kFracNodes, "junction_node", m.fjunc_node);
  f(kFracSegments, "node", m.fseg_node);
  f(kFracSegments, "joint", m.fseg_joint);
  f(kFracSegments, "fracture", m.fseg_fracture);
  f(kFracSegments, "face_pore_node", m.fseg_face_pore);
  f(kInjection, "fracture_node", m.inj_node);
  f(kInjection, "rate", m.inj_rate);
  f(kZones, "young_modulus", m.zone_young);
  f(kZones, "poisson_ratio", m.zone_poisson);
  f(kZones, "density", m.zone_density);
  f(kZones, "tensile_strength", m.zone_tensile);
  f(kZones, "cohesion", m.zone_cohesion);
  f(kZones, "friction_angle", m.zone_friction);
  f(kZones, "fracture_energy_I", m.zone_energy_I);
  f(kZones, "fracture_energy_II", m.zone_energy_II);
  f(kZones, "permeability", m.zone_permeability);
  f(kZones, "porosity", m.zone_porosity);
  f(kTriangles, "zone", m.tri_zone);
}

constexpr const char* kDataGroups[] = {kVertices, kTriangles, kJoints, kBoundary, kPore,  kFractures,
                                       kPaths,    kFracNodes, kFracSegments, kInjection, kZones};

template <class F>
void with_group(hid_t root, const char* name, F f) {
  h5::Handle g = h5::create_group(root, name);
  f(g.id());
}
}  // namespace

void write_model(const std::string& path, const Model& m) {
  const std::string tmp = path + ".tmp";
  try {
    h5::Handle file = h5::create(tmp);
    const hid_t r = file.id();
    h5::set_attr(r, kAttrKind, std::string(kModelKind));
    h5::set_attr(r, kAttrVersion, kModelVersion);
    h5::set_attr(r, kAttrTitle, m.title);
    h5::set_attr(r, kAttrScene, m.scene_toml);
    with_group(r, kParams, [&](hid_t g) { write_params(g, m.params); });
    std::map<std::string, h5::Handle> groups;
    for (const char* g : kDataGroups) groups[g] = h5::create_group(r, g);
    for_each_dataset(m, [&](const char* g, const char* name, const auto& v) { h5::write(groups[g].id(), name, v); });
  } catch (const Error& e) {
    std::remove(tmp.c_str());
    throw Error(path + ": cannot write model (" + e.what() + ")");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw Error(path + ": cannot write (" + ec.message() + ")");
  }
}

Model read_model(long long loc_ll, const std::string& f) {
  const hid_t loc = static_cast<hid_t>(loc_ll);
  Model m;
  m.title = h5::has_attr(loc, kAttrTitle) ? h5::get_string(loc, kAttrTitle, f) : "";
  m.scene_toml = h5::has_attr(loc, kAttrScene) ? h5::get_string(loc, kAttrScene, f) : "";
  {
    h5::Handle g = h5::open_group(loc, kParams, f);
    m.params = read_params(g.id(), f);
  }
  for_each_dataset(m, [&](const char* group, const char* name, auto& v) {
    using T = typename std::decay_t<decltype(v)>::value_type;
    const bool zones = std::string(group) == kZones || static_cast<const void*>(&v) == static_cast<const void*>(&m.tri_zone);
    if (zones && !h5::exists(loc, group)) return;  // models from before rock zones
    h5::Handle g = h5::open_group(loc, group, f);
    const bool later = zones || static_cast<const void*>(&v) == static_cast<const void*>(&m.bedge_ramp) ||
                       static_cast<const void*>(&v) == static_cast<const void*>(&m.fjunc_begin) ||
                       static_cast<const void*>(&v) == static_cast<const void*>(&m.fjunc_node);
    if (later && !h5::exists(g.id(), name)) return;  // models from before
    v = h5::read<T>(g.id(), name, f + ": /" + std::string(group));
  });
  if (m.bedge_ramp.empty()) m.bedge_ramp.assign(m.bedge_tri.size(), 0.0);
  validate_model(m, f);
  return m;
}

void check_kind(long long root_ll, const std::string& path, const char* kind, long long version, const char* what,
                long long oldest) {
  const hid_t r = static_cast<hid_t>(root_ll);
  if (!h5::has_attr(r, kAttrKind) || h5::get_string(r, kAttrKind, path) != kind)
    throw Error(path + ": not an hfdem " + what + " file (attribute kind != " + kind + ")");
  const long long v = h5::get_int(r, kAttrVersion, path);
  if (v > version || v < (oldest < 0 ? version : oldest))
    throw Error(path + ": " + what + " schema_version " + std::to_string(v) + ", this hfdem reads " +
                (oldest >= 0 && oldest < version ? std::to_string(oldest) + " to " : std::string()) +
                std::to_string(version));
}

Model read_results_model(long long root, const std::string& path) {
  h5::Handle mg = h5::open_group(static_cast<hid_t>(root), kResultsModel, path);
  return read_model(mg.id(), path + ": /model");
}

Model read_model_file(const std::string& path) {
  h5::Handle file = h5::open_read(path);
  check_kind(file.id(), path, kModelKind, kModelVersion, "model", kModelOldest);
  return read_model(file.id(), path);
}

namespace {
template <class T>
void check_size(const std::vector<T>& v, std::size_t n, const std::string& f, const char* name) {
  if (v.size() != n)
    throw Error(f + ": dataset " + name + " has " + std::to_string(v.size()) + " entries, expected " +
                std::to_string(n));
}
template <class T>
void check_range(const std::vector<T>& v, long long lo, long long hi, const std::string& f, const char* name) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (v[i] < lo || v[i] >= hi)
      throw Error(f + ": dataset " + name + "[" + std::to_string(i) + "] = " + std::to_string(v[i]) +
                  " out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + ")");
}
template <class T>
void check_csr(const std::vector<T>& begin, std::size_t rows, std::size_t items, const std::string& f,
               const char* name) {
  check_size(begin, rows + 1, f, name);
  if (begin.front() != 0 || static_cast<std::size_t>(begin.back()) != items)
    throw Error(f + ": dataset " + name + " does not span its item list");
  for (std::size_t i = 0; i < rows; ++i)
    if (begin[i + 1] < begin[i]) throw Error(f + ": dataset " + name + "[" + std::to_string(i) + "] decreases");
}
}  // namespace

namespace {
void check_params(const Params& p, const std::string& f) {
  auto need = [&](bool ok, const char* name, double v, const char* rule) {
    if (!ok || !std::isfinite(v))
      throw Error(f + ": parameters/" + name + " = " + std::to_string(v) + " must be " + rule);
  };
  need(p.viscosity > 0, "viscosity", p.viscosity, "> 0");
  need(p.fluid_bulk_modulus > 0, "fluid_bulk_modulus", p.fluid_bulk_modulus, "> 0");
  need(p.fluid_density > 0, "fluid_density", p.fluid_density, "> 0");
  need(p.permeability >= 0, "permeability", p.permeability, ">= 0");
  need(p.porosity > 0 && p.porosity <= 1, "porosity", p.porosity, "in (0, 1]");
  need(p.biot_coefficient > 0 && p.biot_coefficient <= 1, "biot_coefficient", p.biot_coefficient, "in (0, 1]");
  need(p.biot_modulus >= 0, "biot_modulus", p.biot_modulus, ">= 0 (0: from eq 11)");
  need(p.t_end > 0, "end", p.t_end, "> 0");
  need(p.output_interval > 0, "output_interval", p.output_interval, "> 0");
  need(p.max_outputs >= 1, "max_outputs", p.max_outputs, ">= 1");
  need(p.mass_scaling >= 1, "mass_scaling", p.mass_scaling, ">= 1");
  need(p.steady_tolerance > 0, "steady_tolerance", p.steady_tolerance, "> 0");
  need(p.dt_safety > 0 && p.dt_safety <= 1, "dt_safety", p.dt_safety, "in (0, 1]");
  need(p.rock_density > 0, "rock_density", p.rock_density, "> 0");
  need(p.young_modulus > 0, "young_modulus", p.young_modulus, "> 0");
  need(p.poisson_ratio > -1 && p.poisson_ratio < 0.5, "poisson_ratio", p.poisson_ratio, "in (-1, 0.5)");
  need(p.damping >= 0 || p.damping == -1, "damping", p.damping, ">= 0 (-1: default)");
  need(p.mass_damping >= 0 || p.mass_damping == -1, "mass_damping", p.mass_damping, ">= 0 (-1: default)");
  need(p.joint_penalty > 0, "joint_penalty", p.joint_penalty, "> 0");
  need(p.intact_penalty >= 0 && std::isfinite(p.intact_penalty), "intact_penalty", p.intact_penalty, ">= 0, finite");
  need(p.permeability_beta >= 0, "permeability_beta", p.permeability_beta, ">= 0");
  need(p.permeability_beta == 0 || p.permeability_modulus > 0, "permeability_modulus", p.permeability_modulus,
       "> 0 with permeability_beta");
  need(p.tensile_strength >= 0, "tensile_strength", p.tensile_strength, ">= 0");
  need(p.fracture_energy_I > 0, "fracture_energy_I", p.fracture_energy_I, "> 0");
  need(p.fracture_energy_II > 0, "fracture_energy_II", p.fracture_energy_II, "> 0");
  need(std::isfinite(p.in_situ_x) && std::isfinite(p.in_situ_y) && std::isfinite(p.in_situ_xy), "in_situ_x",
       p.in_situ_x, "finite");
}
}  // namespace

void validate_model(const Model& m, const std::string& f) {
  check_params(m.params, f);
  const std::size_t nv = m.vx.size(), ne = m.tri_vertex.size() / 3, nj = m.joint_kind.size();
  const std::size_t np = m.pore_vertex.size(), nb = m.bedge_tri.size(), nfr = m.frac_flow.size();
  const std::size_t nc = m.fnode_vertex.size(), ns = m.fseg_joint.size();
  check_size(m.vy, nv, f, "vertices/y");
  if (m.tri_vertex.size() % 3 != 0) throw Error(f + ": dataset triangles/vertex is not a multiple of 3");
  check_size(m.tri_pore, 3 * ne, f, "triangles/pore_node");
  check_range(m.tri_vertex, 0, static_cast<long long>(nv), f, "triangles/vertex");
  check_range(m.tri_pore, 0, static_cast<long long>(np), f, "triangles/pore_node");
  check_size(m.joint_tri, 2 * nj, f, "joints/triangle");
  check_size(m.joint_edge, 2 * nj, f, "joints/edge");
  check_size(m.joint_fracture, nj, f, "joints/fracture");
  check_range(m.joint_tri, 0, static_cast<long long>(ne), f, "joints/triangle");
  check_range(m.joint_edge, 0, 3, f, "joints/edge");
  check_range(m.joint_kind, 0, 3, f, "joints/kind");
  check_size(m.bedge_edge, nb, f, "boundary_edges/edge");
  check_size(m.bedge_side, nb, f, "boundary_edges/side");
  check_range(m.bedge_tri, 0, static_cast<long long>(ne), f, "boundary_edges/triangle");
  check_range(m.bedge_edge, 0, 3, f, "boundary_edges/edge");
  check_range(m.bedge_side, 0, kSides, f, "boundary_edges/side");
  check_range(m.pore_vertex, 0, static_cast<long long>(nv), f, "pore_nodes/vertex");
  check_csr(m.pore_corner_begin, np, m.pore_corner.size(), f, "pore_nodes/corner_begin");
  check_range(m.pore_corner, 0, static_cast<long long>(3 * ne), f, "pore_nodes/corner");
  check_size(m.frac_aperture, nfr, f, "fractures/aperture");
  check_size(m.frac_permeability, nfr, f, "fractures/permeability");
  check_size(m.frac_normal_permeability, nfr, f, "fractures/normal_permeability");
  check_size(m.frac_exchange, nfr, f, "fractures/exchange_coefficient");
  check_range(m.frac_flow, 0, 2, f, "fractures/flow");
  check_range(m.fnode_vertex, 0, static_cast<long long>(nv), f, "fracture_nodes/vertex");
  check_csr(m.fnode_seg_begin, nc, m.fnode_seg.size(), f, "fracture_nodes/segment_begin");
  check_range(m.fnode_seg, 0, static_cast<long long>(ns), f, "fracture_nodes/segment");
  check_size(m.fseg_node, 2 * ns, f, "fracture_segments/node");
  check_size(m.fseg_fracture, ns, f, "fracture_segments/fracture");
  check_size(m.fseg_face_pore, 4 * ns, f, "fracture_segments/face_pore_node");
  check_range(m.fseg_node, 0, static_cast<long long>(nc), f, "fracture_segments/node");
  check_range(m.fseg_joint, 0, static_cast<long long>(nj), f, "fracture_segments/joint");
  check_range(m.fseg_fracture, 0, static_cast<long long>(nfr), f, "fracture_segments/fracture");
  check_range(m.fseg_face_pore, 0, static_cast<long long>(np), f, "fracture_segments/face_pore_node");
  if (m.fjunc_begin.empty()) throw Error(f + ": dataset fracture_nodes/junction_begin is empty");
  check_csr(m.fjunc_begin, m.fjunc_begin.size() - 1, m.fjunc_node.size(), f, "fracture_nodes/junction_begin");
  check_range(m.fjunc_node, 0, static_cast<long long>(nc), f, "fracture_nodes/junction_node");
  {
    std::vector<char> in(nc, 0);
    for (std::int32_t c : m.fjunc_node) {
      if (in[c]++) throw Error(f + ": fracture node " + std::to_string(c) + " is listed in two junctions");
      if (m.fnode_seg_begin[c + 1] - m.fnode_seg_begin[c] != 1)
        throw Error(f + ": fracture node " + std::to_string(c) + " of a junction must end exactly one segment");
    }
  }
  check_size(m.frac_friction, nfr, f, "fractures/friction_angle");
  const std::size_t npath = m.path_tensile.size();
  check_size(m.path_cohesion, npath, f, "fracture_paths/cohesion");
  check_size(m.path_friction, npath, f, "fracture_paths/friction_angle");
  check_size(m.path_energy_I, npath, f, "fracture_paths/fracture_energy_I");
  check_size(m.path_energy_II, npath, f, "fracture_paths/fracture_energy_II");
  check_size(m.bedge_bc, nb, f, "boundary_edges/bc");
  check_size(m.bedge_fix, nb, f, "boundary_edges/fix");
  check_size(m.bedge_traction, 2 * nb, f, "boundary_edges/traction");
  check_size(m.bedge_velocity, 2 * nb, f, "boundary_edges/velocity");
  check_size(m.bedge_ramp, nb, f, "boundary_edges/ramp");
  for (std::size_t b = 0; b < nb; ++b)
    if (!(m.bedge_ramp[b] >= 0)) throw Error(f + ": boundary_edges/ramp[" + std::to_string(b) + "] must be >= 0");
  check_range(m.bedge_bc, -1, static_cast<long long>(nb) + 1, f, "boundary_edges/bc");
  check_range(m.bedge_fix, 0, 4, f, "boundary_edges/fix");
  const std::size_t nz = m.zone_young.size();
  check_size(m.zone_poisson, nz, f, "rock_zones/poisson_ratio");
  check_size(m.zone_density, nz, f, "rock_zones/density");
  check_size(m.zone_tensile, nz, f, "rock_zones/tensile_strength");
  check_size(m.zone_cohesion, nz, f, "rock_zones/cohesion");
  check_size(m.zone_friction, nz, f, "rock_zones/friction_angle");
  check_size(m.zone_energy_I, nz, f, "rock_zones/fracture_energy_I");
  check_size(m.zone_energy_II, nz, f, "rock_zones/fracture_energy_II");
  check_size(m.zone_permeability, nz, f, "rock_zones/permeability");
  check_size(m.zone_porosity, nz, f, "rock_zones/porosity");
  if (nz > 0 || !m.tri_zone.empty()) check_size(m.tri_zone, ne, f, "triangles/zone");
  check_range(m.tri_zone, 0, static_cast<long long>(nz) + 1, f, "triangles/zone");
  for (std::size_t z = 0; z < nz; ++z) {
    const auto bad = [&](const char* name, double v, const char* rule) {
      throw Error(f + ": rock_zones/" + name + "[" + std::to_string(z) + "] = " + std::to_string(v) + " must be " + rule);
    };
    if (!(m.zone_young[z] > 0)) bad("young_modulus", m.zone_young[z], "> 0");
    if (!(m.zone_poisson[z] > -1 && m.zone_poisson[z] < 0.5)) bad("poisson_ratio", m.zone_poisson[z], "in (-1, 0.5)");
    if (!(m.zone_density[z] > 0)) bad("density", m.zone_density[z], "> 0");
    if (!(m.zone_tensile[z] >= 0)) bad("tensile_strength", m.zone_tensile[z], ">= 0");
    if (!(m.zone_cohesion[z] >= 0)) bad("cohesion", m.zone_cohesion[z], ">= 0");
    if (!(m.zone_friction[z] >= 0 && m.zone_friction[z] < 90)) bad("friction_angle", m.zone_friction[z], "in [0, 90)");
    if (!(m.zone_energy_I[z] > 0)) bad("fracture_energy_I", m.zone_energy_I[z], "> 0");
    if (!(m.zone_energy_II[z] > 0)) bad("fracture_energy_II", m.zone_energy_II[z], "> 0");
    if (!(m.zone_permeability[z] >= 0)) bad("permeability", m.zone_permeability[z], ">= 0");
    if (!(m.zone_porosity[z] > 0 && m.zone_porosity[z] <= 1)) bad("porosity", m.zone_porosity[z], "in (0, 1]");
  }
  if (nz > 126) throw Error(f + ": more than 126 rock zones");
  check_size(m.inj_rate, m.inj_node.size(), f, "injection/rate");
  check_range(m.inj_node, 0, static_cast<long long>(nc), f, "injection/fracture_node");
  for (std::size_t j = 0; j < nj; ++j) {
    const auto k = static_cast<JointKind>(m.joint_kind[j]);
    if (k == JointKind::Fracture && (m.joint_fracture[j] < 0 || static_cast<std::size_t>(m.joint_fracture[j]) >= nfr))
      throw Error(f + ": dataset joints/fracture[" + std::to_string(j) + "] is not a fracture index");
    if (k == JointKind::Path && (m.joint_fracture[j] < 0 || static_cast<std::size_t>(m.joint_fracture[j]) >= npath))
      throw Error(f + ": dataset joints/fracture[" + std::to_string(j) + "] is not a fracture path index");
  }
}

}  // namespace hfdem
