// FDEM topology from a conforming mesh (union-find over triangle corners across intact edges).
#include "topology.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

#include "error.hpp"

namespace hfdem::mesher {

namespace {
struct UnionFind {
  std::vector<std::int32_t> parent;
  explicit UnionFind(std::int32_t n) : parent(static_cast<std::size_t>(n)) {
    std::iota(parent.begin(), parent.end(), 0);
  }
  std::int32_t find(std::int32_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  }
  void unite(std::int32_t a, std::int32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};
}  // namespace

Model build_model(const Scene& s, const TriMesh& mesh) {
  Model m;
  m.title = s.title;
  m.scene_toml = s.text;
  m.params = s.params;
  m.vx = mesh.x;
  m.vy = mesh.y;
  m.tri_vertex = mesh.tri;
  const std::int32_t ne = m.n_triangles();
  // Rock zones: each triangle by its centroid, a later entry over an earlier one.
  if (!s.zones.empty()) {
    const Params& r = s.params;
    auto own = [](double v, double def) { return v >= 0 ? v : def; };
    for (const RockZoneSpec& z : s.zones) {
      m.zone_young.push_back(own(z.young_modulus, r.young_modulus));
      m.zone_poisson.push_back(z.poisson_ratio > -2 ? z.poisson_ratio : r.poisson_ratio);
      m.zone_density.push_back(own(z.density, r.rock_density));
      m.zone_tensile.push_back(own(z.tensile_strength, r.tensile_strength));
      m.zone_cohesion.push_back(own(z.cohesion, r.cohesion));
      m.zone_friction.push_back(own(z.friction_angle, r.friction_angle));
      m.zone_energy_I.push_back(own(z.fracture_energy_I, r.fracture_energy_I));
      m.zone_energy_II.push_back(own(z.fracture_energy_II, r.fracture_energy_II));
      m.zone_permeability.push_back(own(z.permeability, r.permeability));
      m.zone_porosity.push_back(own(z.porosity, r.porosity));
    }
    m.tri_zone.assign(static_cast<std::size_t>(ne), 0);
    std::vector<int> hits(s.zones.size(), 0);
    for (std::int32_t e = 0; e < ne; ++e) {
      double cx = 0, cy = 0;
      for (int k = 0; k < 3; ++k) cx += m.vx[m.tri_vertex[3 * e + k]] / 3, cy += m.vy[m.tri_vertex[3 * e + k]] / 3;
      for (std::size_t z = 0; z < s.zones.size(); ++z) {
        const auto& b = s.zones[z].box;
        if (cx >= b[0] && cx <= b[2] && cy >= b[1] && cy <= b[3]) m.tri_zone[e] = static_cast<std::int8_t>(z + 1);
      }
      if (m.tri_zone[e] > 0) ++hits[m.tri_zone[e] - 1];
    }
    for (std::size_t z = 0; z < s.zones.size(); ++z)
      if (!hits[z])
        throw Error(s.file + ": rock_zone[" + std::to_string(z) + "].box: holds no triangle of the mesh (outside the "
                    "domain, or covered by later zones)");
  }

  // Edges -> (triangle, local edge); local edge k joins corners k and k+1.
  struct Side {
    std::int32_t e;
    std::int8_t k;
  };
  std::map<std::pair<std::int32_t, std::int32_t>, std::vector<Side>> edges;
  for (std::int32_t e = 0; e < ne; ++e)
    for (std::int8_t k = 0; k < 3; ++k) {
      const std::int32_t a = m.tri_vertex[3 * e + k], b = m.tri_vertex[3 * e + (k + 1) % 3];
      edges[{std::min(a, b), std::max(a, b)}].push_back({e, k});
    }

  UnionFind uf(3 * ne);
  // Pore flow with fracturing and mechanics: fracture paths split the pore nodes as fractures do; the
  // solver joins the two sides again while the path's joints are intact (eq 20, docs/theory.md).
  const bool split_paths = s.params.physics.pore_flow && s.params.physics.mechanics && s.params.physics.fracturing;
  auto corner_of = [&](std::int32_t e, std::int32_t v) {
    for (int c = 0; c < 3; ++c)
      if (m.tri_vertex[3 * e + c] == v) return 3 * e + c;
    return -1;
  };
  for (const auto& [key, sides] : edges) {
    const auto lab = mesh.labels.find(key);
    if (sides.size() == 1) {
      if (lab == mesh.labels.end() || lab->second.owner != Owner::Boundary)
        throw Error(s.file + ": mesh edge (" + std::to_string(key.first) + ", " + std::to_string(key.second) +
                    ") has one triangle but is not on the domain boundary");
      m.bedge_tri.push_back(sides[0].e);
      m.bedge_edge.push_back(sides[0].k);
      m.bedge_side.push_back(static_cast<std::int8_t>(lab->second.index));
      continue;
    }
    if (sides.size() != 2) throw Error(s.file + ": non-manifold mesh edge");
    JointKind kind = JointKind::Intact;
    std::int32_t owner = -1;
    if (lab != mesh.labels.end() && lab->second.owner == Owner::Fracture) {
      kind = JointKind::Fracture;
      owner = lab->second.index;
    } else if (lab != mesh.labels.end() && lab->second.owner == Owner::Path) {
      kind = JointKind::Path;
      owner = lab->second.index;
    } else if (s.growth_anywhere) {  // a rock joint: the last path, the rock's (mechanics.growth)
      kind = JointKind::Path;
      owner = static_cast<std::int32_t>(s.paths.size());
    }
    m.joint_tri.push_back(sides[0].e);
    m.joint_tri.push_back(sides[1].e);
    m.joint_edge.push_back(sides[0].k);
    m.joint_edge.push_back(sides[1].k);
    m.joint_kind.push_back(static_cast<std::int8_t>(kind));
    m.joint_fracture.push_back(owner);
    if (kind == JointKind::Fracture) continue;  // pre-existing fracture: the two faces keep their own nodes
    if (kind == JointKind::Path && split_paths) continue;
    for (std::int32_t v : {key.first, key.second}) uf.unite(corner_of(sides[0].e, v), corner_of(sides[1].e, v));
  }

  // Pore nodes: one per union-find class, numbered by first corner.
  std::vector<std::int32_t> pid(static_cast<std::size_t>(3 * ne), -1);
  m.tri_pore.resize(static_cast<std::size_t>(3 * ne));
  for (std::int32_t c = 0; c < 3 * ne; ++c) {
    const std::int32_t r = uf.find(c);
    if (pid[r] < 0) {
      pid[r] = m.n_pore();
      m.pore_vertex.push_back(m.tri_vertex[c]);
    }
    m.tri_pore[c] = pid[r];
  }
  const std::int32_t np = m.n_pore();
  m.pore_corner_begin.assign(static_cast<std::size_t>(np + 1), 0);
  for (std::int32_t c = 0; c < 3 * ne; ++c) ++m.pore_corner_begin[m.tri_pore[c] + 1];
  for (std::int32_t k = 0; k < np; ++k) m.pore_corner_begin[k + 1] += m.pore_corner_begin[k];
  m.pore_corner.resize(static_cast<std::size_t>(3 * ne));
  {
    std::vector<std::int32_t> fill(m.pore_corner_begin.begin(), m.pore_corner_begin.end() - 1);
    for (std::int32_t c = 0; c < 3 * ne; ++c) m.pore_corner[fill[m.tri_pore[c]]++] = c;
  }

  // Fractures, and their flow nodes and segments (one segment per fracture joint).
  for (const FractureSpec& f : s.fractures) {
    m.frac_flow.push_back(static_cast<std::int8_t>(f.flow));
    m.frac_aperture.push_back(f.aperture);
    m.frac_permeability.push_back(f.permeability);
    m.frac_normal_permeability.push_back(f.normal_permeability);
    m.frac_exchange.push_back(f.exchange_coefficient);
    m.frac_friction.push_back(f.friction_angle);
  }
  const Params& rock = s.params;
  for (const PathSpec& f : s.paths) {
    auto own = [](double v, double def) { return v >= 0 ? v : def; };
    m.path_tensile.push_back(own(f.tensile_strength, rock.tensile_strength));
    m.path_cohesion.push_back(own(f.cohesion, rock.cohesion));
    m.path_friction.push_back(own(f.friction_angle, rock.friction_angle));
    m.path_energy_I.push_back(own(f.fracture_energy_I, rock.fracture_energy_I));
    m.path_energy_II.push_back(own(f.fracture_energy_II, rock.fracture_energy_II));
  }
  if (s.growth_anywhere) {
    m.path_tensile.push_back(rock.tensile_strength);
    m.path_cohesion.push_back(rock.cohesion);
    m.path_friction.push_back(rock.friction_angle);
    m.path_energy_I.push_back(rock.fracture_energy_I);
    m.path_energy_II.push_back(rock.fracture_energy_II);
  }

  // Mechanical boundary conditions of each boundary edge: every [[boundary]] entry that selects it (by
  // side, or by a box around its midpoint) adds its constraints and tractions; the first one owns it.
  const std::int32_t nb = static_cast<std::int32_t>(m.bedge_tri.size());
  m.bedge_bc.assign(static_cast<std::size_t>(nb), -1);
  m.bedge_fix.assign(static_cast<std::size_t>(nb), 0);
  m.bedge_traction.assign(static_cast<std::size_t>(2 * nb), 0.0);
  m.bedge_velocity.assign(static_cast<std::size_t>(2 * nb), 0.0);
  m.bedge_ramp.assign(static_cast<std::size_t>(nb), 0.0);
  std::vector<int> selected(s.boundaries.size(), 0);
  for (std::int32_t b = 0; b < nb; ++b) {
    const std::int32_t e = m.bedge_tri[b], k = m.bedge_edge[b];
    const std::int32_t v0 = m.tri_vertex[3 * e + k], v1 = m.tri_vertex[3 * e + (k + 1) % 3];
    const double mx = 0.5 * (m.vx[v0] + m.vx[v1]), my = 0.5 * (m.vy[v0] + m.vy[v1]);
    for (std::size_t i = 0; i < s.boundaries.size(); ++i) {
      const BoundarySpec& bs = s.boundaries[i];
      if (!bs.mechanical()) continue;
      const bool hit = bs.side >= 0 ? bs.side == m.bedge_side[b]
                                    : (mx >= bs.box[0] && mx <= bs.box[2] && my >= bs.box[1] && my <= bs.box[3]);
      if (!hit) continue;
      ++selected[i];
      const std::int8_t fix = static_cast<std::int8_t>((bs.fix_x || bs.has_velocity ? 1 : 0) |
                                                       (bs.fix_y || bs.has_velocity ? 2 : 0));
      // The owner (whose reaction the edge reports) is the first entry that constrains it, else the first.
      if (m.bedge_bc[b] < 0 || (fix && !m.bedge_fix[b])) m.bedge_bc[b] = static_cast<std::int32_t>(i);
      m.bedge_fix[b] |= fix;
      if (bs.has_velocity) {
        m.bedge_velocity[2 * b] = bs.velocity.x;
        m.bedge_velocity[2 * b + 1] = bs.velocity.y;
      }
      if (bs.traction.x != 0 || bs.traction.y != 0) {
        if (m.bedge_ramp[b] != bs.ramp && (m.bedge_traction[2 * b] != 0 || m.bedge_traction[2 * b + 1] != 0))
          throw Error(s.file + ": boundary[" + std::to_string(i) + "]: its traction ramp differs from another entry's on the same edge");
        m.bedge_ramp[b] = bs.ramp;
      }
      m.bedge_traction[2 * b] += bs.traction.x;
      m.bedge_traction[2 * b + 1] += bs.traction.y;
    }
  }
  for (std::size_t i = 0; i < s.boundaries.size(); ++i)
    if (s.boundaries[i].mechanical() && selected[i] == 0)
      throw Error(s.file + ": boundary[" + std::to_string(i) + "]: " +
                  (s.boundaries[i].side >= 0 ? "side has no boundary edge" : "box contains no boundary edge midpoint"));
  std::map<std::int32_t, std::int32_t> fnode;  // vertex -> fracture node
  auto node_of = [&](std::int32_t v) {
    auto it = fnode.find(v);
    if (it != fnode.end()) return it->second;
    const std::int32_t c = m.n_fnodes();
    m.fnode_vertex.push_back(v);
    fnode[v] = c;
    return c;
  };
  // Fluid-driven growth (fracture_flow with fracturing): each fracture path also gets flow nodes and
  // segments, listed as one more conductive fracture per path after the [[fracture]] entries; the solver
  // lets a path segment carry flow once its joint has broken.
  const bool grow = s.params.physics.fracture_flow && s.params.physics.fracturing;
  const std::int32_t nfr = static_cast<std::int32_t>(s.fractures.size());
  if (grow)
    for (const PathSpec& f : s.paths) {
      m.frac_flow.push_back(static_cast<std::int8_t>(FractureFlow::Conductive));
      m.frac_aperture.push_back(f.aperture);
      m.frac_permeability.push_back(-1);
      m.frac_normal_permeability.push_back(-1);
      m.frac_exchange.push_back(-1);
      m.frac_friction.push_back(f.friction_angle >= 0 ? f.friction_angle : s.params.friction_angle);
    }
  if (grow && s.growth_anywhere) {
    m.frac_flow.push_back(static_cast<std::int8_t>(FractureFlow::Conductive));
    m.frac_aperture.push_back(s.growth_aperture);
    m.frac_permeability.push_back(-1);
    m.frac_normal_permeability.push_back(-1);
    m.frac_exchange.push_back(-1);
    m.frac_friction.push_back(s.params.friction_angle);
  }
  // Segments: one per fracture joint (and path joint with growth), end vertices a -> b.
  struct Seg {
    std::int32_t j, a, b, fracture;
  };
  std::vector<Seg> segs;
  for (std::int32_t j = 0; j < m.n_joints(); ++j) {
    const auto kind = static_cast<JointKind>(m.joint_kind[j]);
    if (kind != JointKind::Fracture && !(grow && kind == JointKind::Path)) continue;
    const std::int32_t e0 = m.joint_tri[2 * j], k0 = m.joint_edge[2 * j];
    segs.push_back({j, m.tri_vertex[3 * e0 + k0], m.tri_vertex[3 * e0 + (k0 + 1) % 3],
                    kind == JointKind::Path ? nfr + m.joint_fracture[j] : m.joint_fracture[j]});
  }
  // A junction (three or more segment ends) follows the intersection rule unless every fracture meeting
  // there is open: each segment end gets its own node, and the junction lists them (docs/theory.md).
  // Paths count as open. Elsewhere a vertex has one node.
  struct End {
    int ends = 0;
    bool all_open = true;
  };
  std::map<std::int32_t, End> at;
  for (const Seg& g : segs)
    for (std::int32_t v : {g.a, g.b}) {
      End& e = at[v];
      ++e.ends;
      e.all_open &= g.fracture >= nfr || s.fractures[g.fracture].open_crossing;
    }
  auto rule_junction = [&](std::int32_t v) {
    const End& e = at[v];
    return e.ends > 2 && !e.all_open;
  };
  std::vector<std::int32_t> junction_vertex;
  std::map<std::int32_t, std::vector<std::int32_t>> branches;  // vertex -> its branch nodes
  auto end_node = [&](std::int32_t v) {
    if (!rule_junction(v)) return node_of(v);
    auto& list = branches[v];
    if (list.empty()) junction_vertex.push_back(v);
    const std::int32_t c = m.n_fnodes();
    m.fnode_vertex.push_back(v);
    list.push_back(c);
    return c;
  };
  for (const Seg& g : segs) {
    const std::int32_t j = g.j, e0 = m.joint_tri[2 * j], e1 = m.joint_tri[2 * j + 1];
    m.fseg_node.push_back(end_node(g.a));
    m.fseg_node.push_back(end_node(g.b));
    m.fseg_joint.push_back(j);
    m.fseg_fracture.push_back(g.fracture);
    for (std::int32_t e : {e0, e1})
      for (std::int32_t v : {g.a, g.b}) m.fseg_face_pore.push_back(m.tri_pore[corner_of(e, v)]);
  }
  m.fjunc_begin.assign(1, 0);
  m.fjunc_node.clear();
  for (std::int32_t v : junction_vertex) {
    for (std::int32_t c : branches[v]) m.fjunc_node.push_back(c);
    m.fjunc_begin.push_back(static_cast<std::int32_t>(m.fjunc_node.size()));
  }
  const std::int32_t nc = m.n_fnodes();
  m.fnode_seg_begin.assign(static_cast<std::size_t>(nc + 1), 0);
  for (std::int32_t c : m.fseg_node) ++m.fnode_seg_begin[c + 1];
  for (std::int32_t c = 0; c < nc; ++c) m.fnode_seg_begin[c + 1] += m.fnode_seg_begin[c];
  m.fnode_seg.resize(m.fseg_node.size());
  {
    std::vector<std::int32_t> fill(m.fnode_seg_begin.begin(), m.fnode_seg_begin.end() - 1);
    for (std::int32_t s2 = 0; s2 < m.n_fsegs(); ++s2)
      for (int end = 0; end < 2; ++end) m.fnode_seg[fill[m.fseg_node[2 * s2 + end]]++] = s2;
  }
  // Injections go into the nearest node of a conductive fracture, which must lie within mesh.size. At a
  // vertex with several branch nodes, a [[fracture]]'s node goes before a path's (a starter notch).
  for (std::size_t i = 0; i < s.injections.size(); ++i) {
    const Point at = s.injections[i].at;
    std::int32_t best = -1;
    double bd = 1e300;
    bool best_natural = false;
    for (std::int32_t sg = 0; sg < m.n_fsegs(); ++sg) {
      if (m.frac_flow[m.fseg_fracture[sg]] != static_cast<std::int8_t>(FractureFlow::Conductive)) continue;
      const bool natural = m.joint_kind[m.fseg_joint[sg]] == static_cast<std::int8_t>(JointKind::Fracture);
      for (int end = 0; end < 2; ++end) {
        const std::int32_t c = m.fseg_node[2 * sg + end], v = m.fnode_vertex[c];
        const double d = std::hypot(m.vx[v] - at.x, m.vy[v] - at.y);
        if (d < bd || (d == bd && natural && !best_natural)) {
          bd = d;
          best = c;
          best_natural = natural;
        }
      }
    }
    const std::string key = s.file + ": injection[" + std::to_string(i) + "].at";
    if (best < 0) throw Error(key + ": the scene has no conductive fracture to inject into");
    if (bd > s.mesh_size)
      throw Error(key + ": (" + std::to_string(at.x) + ", " + std::to_string(at.y) +
                  ") is off the fracture network: the nearest conductive fracture node is " + std::to_string(bd) +
                  " m away (more than mesh.size)");
    m.inj_node.push_back(best);
    m.inj_rate.push_back(s.injections[i].rate);
  }
  validate_model(m, s.file);
  return m;
}

}  // namespace hfdem::mesher
