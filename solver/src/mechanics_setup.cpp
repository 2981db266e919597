// Host-side set-up of the mechanics module: corner nodes, masses, element matrices, joints, boundary rows,
// in-situ stress, and the stable step of docs/numerics.md §mechanics.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "cst.hpp"
#include "error.hpp"
#include "state.hpp"

namespace hfdem {

Eigen::Matrix<real, 6, 6> cst_stiffness(const real x[3], const real y[3], real lam, real G) {
  const real a2 = (x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0]);
  Eigen::Matrix<real, 3, 6> Bm = Eigen::Matrix<real, 3, 6>::Zero();
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3, k = (i + 2) % 3;
    const real dx = (y[j] - y[k]) / a2, dy = (x[k] - x[j]) / a2;  // gradient of the shape function of corner i
    Bm(0, 2 * i) = dx;
    Bm(1, 2 * i + 1) = dy;
    Bm(2, 2 * i) = dy;
    Bm(2, 2 * i + 1) = dx;
  }
  Eigen::Matrix3d C;
  C << lam + 2 * G, lam, 0, lam, lam + 2 * G, 0, 0, 0, G;
  return 0.5 * a2 * Bm.transpose() * C * Bm;
}

namespace {
constexpr real kPi = 3.14159265358979323846;
constexpr real kUnbreakable = 1e300;  // strength of joints when fracturing is off
constexpr real kLowModeDampingRatio = 0.5;  // xi_1 of the adaptive quasi-static damping
constexpr real kLowModeCap = 0.1;           // omega_1 estimates above this fraction of omega_max are capped

/// Largest eigenvalue of the lumped-mass stiffness of one plane-strain CST, K_e / m [1/s^2].
real element_omega2(const real x[3], const real y[3], real lam, real G, real m) {
  const Eigen::Matrix<real, 6, 6> K = cst_stiffness(x, y, lam, G) / m;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<real, 6, 6>> es(K, Eigen::EigenvaluesOnly);
  return es.eigenvalues().maxCoeff();
}

/// One rock's constants: the scene's [rock] (zone 0) or a [[rock_zone]].
struct Rock {
  real E, nu, rho;  // rho with mass scaling
  real lam() const { return E * nu / ((1 + nu) * (1 - 2 * nu)); }
  real G() const { return E / (2 * (1 + nu)); }
};

/// Zone 0 the [rock], then each rock zone.
std::vector<Rock> rocks_of(const Model& m) {
  std::vector<Rock> r;
  for (idx z = 0; z <= m.n_zones(); ++z) {
    const RockValues v = m.rock(z);
    r.push_back({v.young, v.poisson, v.density * m.params.mass_scaling});
  }
  return r;
}

/// Corner positions, inverse edge matrices, lumped masses and areas; the largest element frequency^2.
real set_elements(const Model& m, const std::vector<Rock>& rocks, MechanicsSetup& s) {
  const idx ne = m.n_triangles();
  s.x0.resize(3 * ne);
  s.y0.resize(3 * ne);
  real xlo = INFINITY, xhi = -INFINITY, ylo = INFINITY, yhi = -INFINITY;
  for (idx v = 0; v < m.n_vertices(); ++v) {
    xlo = std::fmin(xlo, m.vx[v]);
    xhi = std::fmax(xhi, m.vx[v]);
    ylo = std::fmin(ylo, m.vy[v]);
    yhi = std::fmax(yhi, m.vy[v]);
  }
  s.origin_x = m.n_vertices() > 0 ? 0.5 * (xlo + xhi) : 0.0;
  s.origin_y = m.n_vertices() > 0 ? 0.5 * (ylo + yhi) : 0.0;
  for (idx c = 0; c < 3 * ne; ++c) {
    s.x0[c] = m.vx[m.tri_vertex[c]] - s.origin_x;
    s.y0[c] = m.vy[m.tri_vertex[c]] - s.origin_y;
  }
  s.dm_inv.resize(4 * ne);
  s.mass.resize(ne);
  s.min_height = INFINITY;
  real omega_e2 = 0;
  for (idx e = 0; e < ne; ++e) {
    const real* x = &s.x0[3 * e];
    const real* y = &s.y0[3 * e];
    real dm[4];
    mechanics::edge_matrix(x, y, dm);
    const real a2 = mechanics::det2(dm);
    if (!(a2 > 0)) throw Error("model: triangle " + std::to_string(e) + " has non-positive area");
    mechanics::inv2(dm, &s.dm_inv[4 * e]);
    const Rock& r = rocks[m.zone_of(e)];
    s.mass[e] = r.rho * 0.5 * a2 / 3;
    s.area0.push_back(0.5 * a2);
    real longest = 0;
    for (int k = 0; k < 3; ++k)
      longest = std::fmax(longest, std::hypot(x[(k + 1) % 3] - x[k], y[(k + 1) % 3] - y[k]));
    s.min_height = std::fmin(s.min_height, a2 / longest);
    omega_e2 = std::fmax(omega_e2, element_omega2(x, y, r.lam(), r.G(), s.mass[e]));
  }
  // The domain's size: the larger side of its bounding box (the lowest mode's length, the blow-up bound).
  s.extent = m.n_vertices() > 0 ? std::fmax(xhi - xlo, yhi - ylo) : 0.0;
  return omega_e2;
}

real tan_deg(real deg) { return std::tan(deg * kPi / 180); }

/// The E joint j's penalties take (joints::young_of): its own with rock zones, else the [rock]'s.
real joint_young(const Model& m, const MechanicsSetup& s, idx j) {
  return s.j_young.empty() ? m.params.young_modulus : s.j_young[j];
}

/// mechanics.growth = "anywhere": the rock's joints are the last fracture path and none is left intact;
/// that path's index, else -1.
idx growth_path(const Model& m) {
  if (m.path_tensile.empty()) return -1;
  const bool intact = std::any_of(m.joint_kind.begin(), m.joint_kind.end(),
                                  [](std::int8_t k) { return k == static_cast<std::int8_t>(JointKind::Intact); });
  return intact ? -1 : static_cast<idx>(m.path_tensile.size()) - 1;
}

/// Joint materials (rock, each fracture path, each pre-existing fracture: broken, friction only) and the
/// joints: corner slots, length, material; each triangle edge records its joint side.
void set_joints(const Model& m, MechanicsSetup& s) {
  const Params& p = m.params;
  const idx ne = m.n_triangles(), nj = m.n_joints();
  const bool breakable = p.physics.fracturing;
  auto strength = [&](real v) { return breakable ? v : kUnbreakable; };
  s.materials.push_back({strength(p.tensile_strength), strength(p.cohesion), tan_deg(p.friction_angle),
                         p.fracture_energy_I, p.fracture_energy_II});
  const idx npath = static_cast<idx>(m.path_tensile.size());
  for (idx i = 0; i < npath; ++i)
    s.materials.push_back({strength(m.path_tensile[i]), strength(m.path_cohesion[i]), tan_deg(m.path_friction[i]),
                           m.path_energy_I[i], m.path_energy_II[i]});
  if (s.materials.size() > 127) throw Error("model: more than 126 fracture paths (joint materials are 8-bit)");
  // Pre-existing fractures differ only by their friction: one material per friction angle, so a DFN of
  // many fractures needs few.
  std::vector<std::int8_t> frac_material(m.frac_friction.size());
  const std::size_t first_fracture = s.materials.size();
  for (std::size_t f = 0; f < m.frac_friction.size(); ++f) {
    const real mu = tan_deg(m.frac_friction[f]);
    std::size_t k = first_fracture;
    while (k < s.materials.size() && s.materials[k].tan_phi != mu) ++k;
    if (k == s.materials.size()) s.materials.push_back({0, 0, mu, 1, 1});
    if (s.materials.size() > 127)
      throw Error("model: more than 126 joint materials (fracture paths and distinct fracture friction angles)");
    frac_material[f] = static_cast<std::int8_t>(k);
  }
  // Rock zones: one material each; a rock joint (intact, or of mechanics.growth's path) takes its zone's,
  // between two zones the weaker's (smaller tensile strength, then cohesion), and the softer side's E.
  const idx nz = m.n_zones();
  std::vector<std::int8_t> zone_material{0};
  s.first_zone_material = static_cast<idx>(s.materials.size());
  for (idx z = 1; z <= nz; ++z) {
    if (s.materials.size() >= 127) throw Error("model: more than 126 joint materials (fracture paths, friction angles and rock zones)");
    zone_material.push_back(static_cast<std::int8_t>(s.materials.size()));
    const RockValues r = m.rock(z);
    s.materials.push_back({strength(r.tensile), strength(r.cohesion), tan_deg(r.friction), r.energy_I, r.energy_II});
  }
  const idx growth = growth_path(m);
  if (growth >= 0) zone_material[0] = static_cast<std::int8_t>(1 + growth);
  auto weaker = [&](idx za, idx zb) {
    const auto& a = s.materials[zone_material[za]];
    const auto& b = s.materials[zone_material[zb]];
    return b.tensile < a.tensile || (b.tensile == a.tensile && b.cohesion < a.cohesion) ? zb : za;
  };
  if (nz > 0) s.j_young.resize(nj);

  s.edge_joint.assign(3 * ne, -1);
  s.j_corner.resize(4 * nj);
  s.j_length0.resize(nj);
  s.j_damage.assign(nj, 0.0);
  s.j_break_time.assign(nj, -1.0);
  s.j_material.assign(nj, 0);
  s.j_mode.assign(nj, joints::kIntact);
  for (idx j = 0; j < nj; ++j) {
    for (int side = 0; side < 2; ++side) {
      const idx e = m.joint_tri[2 * j + side], k = m.joint_edge[2 * j + side];
      s.j_corner[4 * j + 2 * side] = 3 * e + k;
      s.j_corner[4 * j + 2 * side + 1] = 3 * e + (k + 1) % 3;
      s.edge_joint[3 * e + k] = 2 * j + side;
    }
    const idx a0 = s.j_corner[4 * j], a1 = s.j_corner[4 * j + 1];
    s.j_length0[j] = std::hypot(s.x0[a1] - s.x0[a0], s.y0[a1] - s.y0[a0]);
    const auto kind = static_cast<JointKind>(m.joint_kind[j]);
    if (kind == JointKind::Path) s.j_material[j] = static_cast<std::int8_t>(1 + m.joint_fracture[j]);
    if (kind == JointKind::Fracture) {
      s.j_material[j] = frac_material[m.joint_fracture[j]];
      s.j_damage[j] = 1;
      s.j_mode[j] = joints::kPreexisting;
      s.j_break_time[j] = 0;
    }
    if (nz == 0) continue;
    const idx za = m.zone_of(m.joint_tri[2 * j]), zb = m.zone_of(m.joint_tri[2 * j + 1]);
    s.j_young[j] = std::fmin(m.rock(za).young, m.rock(zb).young);
    const bool rock = kind == JointKind::Intact || (kind == JointKind::Path && m.joint_fracture[j] == growth);
    if (rock) s.j_material[j] = zone_material[weaker(za, zb)];
  }
}

/// Implicit intact joints: the corners of each mesh vertex with a joint end, and the ends there. A joint
/// whose vertex has more than kMaxFan corners stays explicit (counted in fan_fallback).
void set_vertex_groups(const Model& m, MechanicsSetup& s) {
  const idx nv = m.n_vertices(), nc = 3 * m.n_triangles(), nj = m.n_joints();
  std::vector<idx> count(nv + 1, 0);
  for (idx c = 0; c < nc; ++c) ++count[m.tri_vertex[c] + 1];
  for (idx v = 0; v < nv; ++v) count[v + 1] += count[v];
  s.j_implicit.assign(nj, 0);
  for (idx j = 0; j < nj; ++j) {
    if (static_cast<JointKind>(m.joint_kind[j]) == JointKind::Fracture) continue;
    const idx va = m.tri_vertex[s.j_corner[4 * j]], vb = m.tri_vertex[s.j_corner[4 * j + 1]];
    const bool small = count[va + 1] - count[va] <= joints::kMaxFan && count[vb + 1] - count[vb] <= joints::kMaxFan;
    s.j_implicit[j] = small;
    s.fan_fallback += !small;
  }
  // Vertices with an implicit end, in vertex order; their corners in slot order. With the implicit fluid
  // walls (mechanics.fluid_wall) also the other ends that can hold fluid: fractures, explicit paths.
  const bool wet = m.params.fluid_wall_implicit && m.params.physics.fracture_flow;
  std::vector<std::vector<idx>> ends(nv), fends(nv);
  for (idx j = 0; j < nj; ++j) {
    const bool can_wet = wet && static_cast<JointKind>(m.joint_kind[j]) != JointKind::Intact;
    for (int e = 0; e < 2; ++e) {
      const idx v = m.tri_vertex[s.j_corner[4 * j + e]];
      if (s.j_implicit[j]) ends[v].push_back(2 * j + e);
      else if (can_wet) fends[v].push_back(2 * j + e);
    }
  }
  std::vector<std::vector<idx>> corners(nv);
  for (idx c = 0; c < nc; ++c)
    if (!ends[m.tri_vertex[c]].empty() || !fends[m.tri_vertex[c]].empty()) corners[m.tri_vertex[c]].push_back(c);
  s.v_corner_begin = {0};
  s.v_end_begin = {0};
  s.v_fend_begin = {0};
  for (idx v = 0; v < nv; ++v) {
    if (ends[v].empty() && fends[v].empty()) continue;
    const auto& cs = corners[v];
    auto local = [&](idx c) {
      const auto at = std::find(cs.begin(), cs.end(), c);
      if (at == cs.end())
        throw Error("model: joint corner " + std::to_string(c) + " is not at mesh vertex " + std::to_string(v) +
                    " of its partner (inconsistent joint topology)");
      return static_cast<std::int8_t>(at - cs.begin());
    };
    for (idx code : ends[v]) {
      const idx j = code / 2, e = code % 2;  // end 0: a0 and b1; end 1: a1 and b0
      s.v_end.push_back(code);
      s.v_end_local.push_back(local(s.j_corner[4 * j + e]));
      s.v_end_local.push_back(local(s.j_corner[4 * j + 3 - e]));
    }
    for (idx code : fends[v]) {
      const idx j = code / 2, e = code % 2;
      s.v_fend.push_back(code);
      s.v_fend_local.push_back(local(s.j_corner[4 * j + e]));
      s.v_fend_local.push_back(local(s.j_corner[4 * j + 3 - e]));
    }
    s.v_corner.insert(s.v_corner.end(), cs.begin(), cs.end());
    s.v_corner_begin.push_back(static_cast<idx>(s.v_corner.size()));
    s.v_end_begin.push_back(static_cast<idx>(s.v_end.size()));
    s.v_fend_begin.push_back(static_cast<idx>(s.v_fend.size()));
  }
}

/// Largest joint (and free-surface contact) frequency^2: springs kn L0 / 2 per end (kn = penalty E / L0)
/// join corner pairs; every corner sits on two edges. Gershgorin on M^-1/2 K M^-1/2: row sums
/// k (1/m_i + 1/sqrt(m_i m_j)).
real joint_omega2(const Model& m, const MechanicsSetup& s, real contact_young) {
  const Params& p = m.params;
  std::vector<real> row(3 * static_cast<std::size_t>(m.n_triangles()), 0.0);
  for (idx j = 0; j < m.n_joints(); ++j) {
    // An implicit joint that cannot break is never explicit: it leaves the bound to the vertex solve.
    if (!s.j_implicit.empty() && s.j_implicit[j] && !p.physics.fracturing) continue;
    const real ma = s.mass[m.joint_tri[2 * j]], mb = s.mass[m.joint_tri[2 * j + 1]];
    const real k_end = 0.5 * p.joint_penalty * joint_young(m, s, j);
    for (int end = 0; end < 2; ++end) {
      const idx a = s.j_corner[4 * j + end], b = s.j_corner[4 * j + 3 - end];
      row[a] += k_end * (1 / ma + 1 / std::sqrt(ma * mb));
      row[b] += k_end * (1 / mb + 1 / std::sqrt(ma * mb));
    }
  }
  // Contact (contact.hpp) adds springs of the same stiffness; a free-surface corner has at most one
  // joint, and is given two contact springs here (crack faces keep their joint's spring).
  if (p.physics.contact)
    for (idx b = 0; b < m.n_bedges(); ++b) {
      const idx e = m.bedge_tri[b], k = m.bedge_edge[b];
      for (idx c : {3 * e + k, 3 * e + (k + 1) % 3}) row[c] += 2 * (0.5 * p.joint_penalty * contact_young) * 2 / s.mass[e];
    }
  real omega_j2 = 0;
  for (real r : row) omega_j2 = std::fmax(omega_j2, r);
  return omega_j2;
}

/// A softening branch needs G > f^2 / (2 kn): else the joint would break before it reached its strength.
void check_softening(const Model& m, const MechanicsSetup& s) {
  const Params& p = m.params;
  if (!p.physics.fracturing) return;
  for (std::size_t i = 0; i < s.materials.size(); ++i) {
    const auto& mt = s.materials[i];
    if (mt.tensile == 0) continue;
    real kn = INFINITY;  // the softest joint of this material
    for (idx j = 0; j < m.n_joints(); ++j)
      if (s.j_material[j] == static_cast<std::int8_t>(i))
        kn = std::fmin(kn, p.joint_penalty * joint_young(m, s, j) / s.j_length0[j]);
    const bool any = kn < INFINITY;
    const auto who = [&]() -> std::string {
      if (i == 0) return "rock";
      if (static_cast<idx>(i) >= s.first_zone_material) return "rock_zone[" + std::to_string(i - s.first_zone_material) + "]";
      const bool rock_path = static_cast<idx>(i) == 1 + growth_path(m);
      return rock_path ? "rock (the joints of mechanics.growth = \"anywhere\")" : "fracture_path[" + std::to_string(i - 1) + "]";
    };
    if (any && 2 * mt.g1 * kn <= mt.tensile * mt.tensile)
      throw Error(who() + ": fracture_energy_I " + std::to_string(mt.g1) + " J/m^2 is below tensile_strength^2 / (2 kn) = " +
                  std::to_string(mt.tensile * mt.tensile / (2 * kn)) + ": raise it, refine the mesh or raise mechanics.joint_penalty");
    if (any && 2 * mt.g2 * kn <= mt.cohesion * mt.cohesion)
      throw Error(who() + ": fracture_energy_II " + std::to_string(mt.g2) + " J/m^2 is below cohesion^2 / (2 kn) = " +
                  std::to_string(mt.cohesion * mt.cohesion / (2 * kn)) + ": raise it, refine the mesh or raise mechanics.joint_penalty");
  }
}

/// Boundary rows: one per triangle with a constrained corner or a loaded edge. Constraints act on boundary
/// vertices: every corner at a vertex of a constrained edge takes the union of the constraints of its
/// edges (its own triangle need not have an edge there). Loads act on edges: the scene's traction plus the
/// in-situ stress (tension positive) on the outside of every boundary edge.
void set_boundary(const Model& m, real sxx0, real syy0, real sxy0, MechanicsSetup& s) {
  const idx ne = m.n_triangles(), nb = m.n_bedges(), nv = m.n_vertices();
  std::vector<std::int8_t> vfix(nv, 0);
  std::vector<real> vvel(2 * static_cast<std::size_t>(nv), 0.0);
  std::vector<idx> ventry(nv, -1);
  for (idx b = 0; b < nb; ++b) {
    const std::int8_t fix = m.bedge_fix[b];
    if (!fix) continue;
    const idx e = m.bedge_tri[b], k = m.bedge_edge[b];
    for (idx v : {m.tri_vertex[3 * e + k], m.tri_vertex[3 * e + (k + 1) % 3]}) {
      vfix[v] |= fix;
      if (fix & 1) vvel[2 * v] = m.bedge_velocity[2 * b];
      if (fix & 2) vvel[2 * v + 1] = m.bedge_velocity[2 * b + 1];
      if (ventry[v] < 0) ventry[v] = m.bedge_bc[b];
    }
  }
  const bool in_situ = sxx0 != 0 || syy0 != 0 || sxy0 != 0;
  s.bc.assign(ne, -1);
  auto row_of = [&](idx e) {
    if (s.bc[e] < 0) {
      s.bc[e] = static_cast<idx>(s.b_fix.size() / 3);
      s.b_fix.insert(s.b_fix.end(), 3, 0);
      s.b_entry.insert(s.b_entry.end(), 3, -1);
      s.b_velocity.insert(s.b_velocity.end(), 6, 0.0);
      s.b_load.insert(s.b_load.end(), 6, 0.0);
      s.b_ramped.insert(s.b_ramped.end(), 6, 0.0);
      s.b_ramp.insert(s.b_ramp.end(), 3, 0.0);
    }
    return s.bc[e];
  };
  for (idx c = 0; c < 3 * ne; ++c) {
    const idx v = m.tri_vertex[c];
    if (!vfix[v]) continue;
    const idx slot = 3 * row_of(c / 3) + c % 3;
    s.b_fix[slot] = vfix[v];
    s.b_entry[slot] = ventry[v];
    s.b_velocity[2 * slot] = vvel[2 * v];
    s.b_velocity[2 * slot + 1] = vvel[2 * v + 1];
  }
  for (idx b = 0; b < nb; ++b) {
    const bool traction = m.bedge_traction[2 * b] != 0 || m.bedge_traction[2 * b + 1] != 0;
    if (!traction && !in_situ) continue;
    const idx e = m.bedge_tri[b], k = m.bedge_edge[b];
    const idx r = row_of(e);
    const idx c0 = 3 * e + k, c1 = 3 * e + (k + 1) % 3;
    const real nlx = s.y0[c1] - s.y0[c0], nly = -(s.x0[c1] - s.x0[c0]);  // outward normal times length
    const real len = std::hypot(nlx, nly), ramp = m.bedge_ramp[b];
    const real tx = 0.5 * m.bedge_traction[2 * b] * len, ty = 0.5 * m.bedge_traction[2 * b + 1] * len;
    const real trx = ramp > 0 ? 0.0 : m.bedge_traction[2 * b], try_ = ramp > 0 ? 0.0 : m.bedge_traction[2 * b + 1];
    const real fx = 0.5 * (trx * len + sxx0 * nlx + sxy0 * nly);
    const real fy = 0.5 * (try_ * len + sxy0 * nlx + syy0 * nly);
    for (idx c : {c0, c1}) {
      const idx slot = 3 * r + (c - 3 * e);
      s.b_load[2 * slot] += fx;
      s.b_load[2 * slot + 1] += fy;
      if (!(ramp > 0)) continue;
      if (s.b_ramp[slot] > 0 && s.b_ramp[slot] != ramp)
        throw Error("model: boundary edges with different traction ramps meet at corner " + std::to_string(c) +
                    " (at (" + std::to_string(s.x0[c] + s.origin_x) + ", " + std::to_string(s.y0[c] + s.origin_y) + "))");
      s.b_ramp[slot] = ramp;
      s.b_ramped[2 * slot] += tx;
      s.b_ramped[2 * slot + 1] += ty;
    }
  }
}
}  // namespace

MechanicsSetup make_mechanics_setup(const Model& m) {
  const Params& p = m.params;
  MechanicsSetup s;
  // Mass scaling multiplies the inertia, not the weight: gravity acts through g / mass_scaling below.
  const real E = p.young_modulus, nu = p.poisson_ratio;
  const real G = E / (2 * (1 + nu));
  const std::vector<Rock> rocks = rocks_of(m);
  real contact_young = 0;  // contact springs: the stiffest rock's, so no face sinks into another
  for (const Rock& r : rocks) {
    s.wave_speed = std::fmax(s.wave_speed, std::sqrt(mechanics::p_wave_modulus(r.E, r.nu) / r.rho));
    contact_young = std::fmax(contact_young, r.E);
  }
  const real omega_e2 = set_elements(m, rocks, s);

  // In-situ stress: compressive magnitudes in the scene, tension positive here.
  const real sxx0 = -p.in_situ_x, syy0 = -p.in_situ_y, sxy0 = -p.in_situ_xy;
  s.gravity_y = p.physics.gravity ? -pore_flow::kGravity / p.mass_scaling : 0.0;
  // Quasi-static without a scene mass_damping: adaptive low-mode damping (docs/numerics.md), c starts from
  // the fundamental of a fixed-free bar as long as the domain; dynamic: the scene's c, else none.
  s.adaptive_damping = p.quasi_static && p.mass_damping < 0;
  s.mass_damping = p.mass_damping >= 0 ? p.mass_damping : 0.0;
  set_joints(m, s);
  if (p.intact_penalty > 0) set_vertex_groups(m, s);
  const real omega_j2 = joint_omega2(m, s, contact_young);
  check_softening(m, s);
  set_boundary(m, sxx0, syy0, sxy0, s);

  // Stable step: Weyl's bound on the largest frequency of elements plus joints, then the damped
  // central-difference limit 2/omega (sqrt(1 + xi^2) - xi).
  s.omega_element = std::sqrt(omega_e2);
  s.omega_joint = std::sqrt(omega_j2);
  const real omega = std::sqrt(omega_e2 + omega_j2);
  // Damping: the scene's mu of eq 21, else half of critical at the highest frequency of the mesh. The
  // viscous stress 2 mu D damps a shear mode (stiffness 2G) most: stiffness-proportional with mu / G, so
  // mu = G / omega. Joints take the same proportion of their stiffness.
  const real eta = p.damping >= 0 ? p.damping : (omega > 0 ? G / omega : 0.0);
  // With pore flow the in-situ stress is total: the triangles start with the effective stress that,
  // less alpha p0, equals it (eq 25).
  const real p_eff = p.physics.pore_flow ? p.biot_coefficient * p.initial_pore_pressure : 0.0;
  s.material = {E / (1 + nu), E / ((1 + nu) * (1 - 2 * nu)), eta, sxx0 + p_eff, syy0 + p_eff, sxy0};
  if (m.n_zones() > 0) {  // each zone's constants; the default damping the same fraction of its stiffness
    s.tri_zone = m.tri_zone;
    for (const Rock& r : rocks)
      s.zone_material.push_back({r.E / (1 + r.nu), r.E / ((1 + r.nu) * (1 - 2 * r.nu)),
                                 p.damping >= 0 || r.G() == G ? eta : eta * r.G() / G, sxx0 + p_eff, syy0 + p_eff, sxy0});
  }
  s.loading = {sxx0, syy0, sxy0, p.joint_penalty, E, eta / G, p.intact_penalty};
  if (s.adaptive_damping) {
    s.damping_ratio = kLowModeDampingRatio;
    s.omega_cap = kLowModeCap * omega;
    s.mass_damping = 2 * s.damping_ratio * std::fmin(kPi * s.wave_speed / (2 * s.extent), s.omega_cap);
  }
  // The step allows for the largest mass damping the run may take (adaptive: 2 xi omega_cap).
  const real c_max = s.adaptive_damping ? 2 * s.damping_ratio * s.omega_cap : s.mass_damping;
  real beta = eta / G;  // stiffness-proportional part; a scene's mu over the softest rock's G is the most
  if (p.damping >= 0)
    for (const Rock& r : rocks) beta = std::fmax(beta, p.damping / r.G());
  const real xi = 0.5 * beta * omega + (omega > 0 ? 0.5 * c_max / omega : 0.0);
  s.critical_dt = omega > 0 ? 2 / omega * (std::sqrt(1 + xi * xi) - xi) : INFINITY;
  s.contact = p.physics.contact;
  s.contact_params = {0.5 * p.joint_penalty * contact_young, tan_deg(p.friction_angle)};
  s.skin = 0.5 * s.min_height;
  return s;
}

}  // namespace hfdem
