// Host-side setup of module inputs from the model.
#include "state.hpp"

#include <array>
#include <cmath>

#include "error.hpp"

namespace hfdem {

namespace {
/// A length scale of the domain: the largest distance of a vertex from vertex 0 [m].
real domain_extent(const Model& m) {
  real d = 0;
  for (idx v = 0; v < m.n_vertices(); ++v) d = std::fmax(d, std::hypot(m.vx[v] - m.vx[0], m.vy[v] - m.vy[0]));
  return d;
}
}  // namespace

PoreSetup make_pore_setup(const Model& m) {
  const Params& p = m.params;
  PoreSetup s;
  const idx ne = m.n_triangles(), np = m.n_pore();
  s.tri_x.resize(3 * ne);
  s.tri_y.resize(3 * ne);
  for (idx c = 0; c < 3 * ne; ++c) {
    s.tri_x[c] = m.vx[m.tri_vertex[c]];
    s.tri_y[c] = m.vy[m.tri_vertex[c]];
  }
  // Eq 11 per rock (a given biot_modulus holds for every zone): M of rock z.
  auto modulus = [&](idx z) {
    const RockValues r = m.rock(z);
    return p.biot_modulus > 0 ? p.biot_modulus
                              : pore_flow::biot_modulus(p.fluid_bulk_modulus, r.porosity, p.biot_coefficient,
                                                        r.young / (3 * (1 - 2 * r.poisson)));
  };
  const bool zones = m.n_zones() > 0;
  s.mobility.resize(ne);
  s.volume.assign(np, 0.0);
  std::vector<real> storage(zones ? np : 0, 0.0);  // rock zones: sum (A/3) / M_z per node
  for (idx e = 0; e < ne; ++e) {
    s.mobility[e] = m.permeability_of(e) / p.viscosity;
    const real* x = &s.tri_x[3 * e];
    const real* y = &s.tri_y[3 * e];
    const real area = 0.5 * ((x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0]));
    if (!(area > 0)) throw Error("model: triangle " + std::to_string(e) + " has non-positive area");
    for (int k = 0; k < 3; ++k) s.volume[m.tri_pore[3 * e + k]] += area / 3;
    if (zones)
      for (int k = 0; k < 3; ++k) storage[m.tri_pore[3 * e + k]] += area / 3 / modulus(m.zone_of(e));
  }
  s.biot_modulus.assign(np, modulus(0));
  if (zones)  // a node between rocks stores as their volume-weighted sum: V / M = sum (A/3) / M_z
    for (idx k = 0; k < np; ++k) s.biot_modulus[k] = s.volume[k] / storage[k];
  s.inflow.assign(np, 0.0);
  s.fixed.assign(np, 0);
  s.fixed_value.assign(np, 0.0);
  s.initial.assign(np, p.initial_pore_pressure);
  real scale = std::fabs(p.initial_pore_pressure);
  const real extent = domain_extent(m);
  // Sides in the order left, right, bottom, top: at a corner shared by two pressure sides the later wins.
  const real mobility = p.permeability / p.viscosity;
  for (int side = 0; side < kSides; ++side) {
    const real v = p.pore_bc_value[side];
    for (std::size_t b = 0; b < m.bedge_tri.size(); ++b) {
      if (m.bedge_side[b] != side) continue;
      const idx e = m.bedge_tri[b], k = m.bedge_edge[b];
      const idx c0 = 3 * e + k, c1 = 3 * e + (k + 1) % 3;
      const real len = std::hypot(s.tri_x[c1] - s.tri_x[c0], s.tri_y[c1] - s.tri_y[c0]);
      switch (p.pore_bc[side]) {
        case PoreBc::Pressure:
          for (idx c : {c0, c1}) {
            s.fixed[m.tri_pore[c]] = 1;
            s.fixed_value[m.tri_pore[c]] = v;
            s.initial[m.tri_pore[c]] = v;
          }
          scale = std::fmax(scale, std::fabs(v));
          break;
        case PoreBc::Inflow:
          for (idx c : {c0, c1}) s.inflow[m.tri_pore[c]] += 0.5 * v * len;  // Darcy flux times length
          if (mobility > 0) scale = std::fmax(scale, std::fabs(v) * extent / mobility);
          break;
        case PoreBc::None: break;
      }
    }
  }
  // A node fixed by one side takes no inflow from another.
  for (idx k = 0; k < np; ++k)
    if (s.fixed[k]) s.inflow[k] = 0;
  if (p.physics.gravity) scale = std::fmax(scale, p.fluid_density * pore_flow::kGravity * extent);
  s.pressure_scale = scale > 0 ? scale : 1.0;
  return s;
}

}  // namespace hfdem

namespace hfdem {

namespace {
/// Vertices on each side, from the boundary edges.
std::array<std::vector<char>, kSides> side_vertices(const Model& m) {
  std::array<std::vector<char>, kSides> on;
  for (auto& v : on) v.assign(m.vx.size(), 0);
  for (std::size_t b = 0; b < m.bedge_tri.size(); ++b) {
    const idx e = m.bedge_tri[b], k = m.bedge_edge[b];
    on[m.bedge_side[b]][m.tri_vertex[3 * e + k]] = 1;
    on[m.bedge_side[b]][m.tri_vertex[3 * e + (k + 1) % 3]] = 1;
  }
  return on;
}
/// Mean elevation above its vertex of the mouth of fracture node c where it meets the boundary: the
/// boundary between the two lines a/2 either side of the fracture (a lower-dimensional fracture meets
/// the boundary at a point, a fracture of width a over its mouth, where a boundary potential rho g y
/// differs from the vertex's at a kink of the boundary). 0 on a straight boundary.
real mouth_elevation(const Model& m, idx c, const std::vector<real>& seg_aperture,
                     const std::vector<std::vector<idx>>& bnbr) {
  const idx v = m.fnode_vertex[c];
  if (bnbr[v].size() != 2 || m.fnode_seg_begin[c + 1] == m.fnode_seg_begin[c]) return 0;
  const idx g = m.fnode_seg[m.fnode_seg_begin[c]];  // the fracture's first segment: its direction and width
  const real a = seg_aperture[g];
  const idx o = m.fnode_vertex[m.fseg_node[2 * g] == c ? m.fseg_node[2 * g + 1] : m.fseg_node[2 * g]];
  const real dx = m.vx[o] - m.vx[v], dy = m.vy[o] - m.vy[v], dl = std::hypot(dx, dy);
  const real nx = -dy / dl, ny = dx / dl;  // normal of the fracture
  real len = 0, moment = 0;
  for (idx w : bnbr[v]) {
    const real ex = m.vx[w] - m.vx[v], ey = m.vy[w] - m.vy[v], el = std::hypot(ex, ey);
    const real tn = std::fabs((ex * nx + ey * ny) / el);
    const real sl = tn > 1e-3 ? 0.5 * a / tn : 0.0;  // where the strip's edge crosses the boundary (straight that far)
    len += sl;
    moment += sl * 0.5 * sl * ey / el;
  }
  return len > 0 ? moment / len : 0;
}
}  // namespace

FractureSetup make_fracture_setup(const Model& m, bool with_pore) {
  const Params& p = m.params;
  FractureSetup s;
  const idx ns = m.n_fsegs(), nc = m.n_fnodes();
  const real rho_g = p.physics.gravity ? p.fluid_density * pore_flow::kGravity : 0.0;
  // The matrix's mobility beside segment g: the mean of its joint's two triangles' (rock zones).
  auto face_mobility = [&](idx g) {
    const idx j = m.fseg_joint[g];
    return 0.5 * (m.permeability_of(m.joint_tri[2 * j]) + m.permeability_of(m.joint_tri[2 * j + 1])) / p.viscosity;
  };
  s.length.resize(ns);
  s.transmissivity.assign(ns, 0.0);
  s.aperture0.assign(ns, 0.0);
  s.permeability.assign(ns, -1.0);
  s.conductive.assign(ns, 0);
  s.exchange.assign(ns, 0.0);
  s.head_drop.resize(ns);
  s.volume.assign(nc, 0.0);
  std::vector<real> node_aperture(nc, 0.0);
  real t_sum = 0;
  idx t_count = 0;
  for (idx g = 0; g < ns; ++g) {
    const idx v0 = m.fnode_vertex[m.fseg_node[2 * g]], v1 = m.fnode_vertex[m.fseg_node[2 * g + 1]];
    const real len = std::hypot(m.vx[v1] - m.vx[v0], m.vy[v1] - m.vy[v0]);
    s.length[g] = len;
    s.head_drop[g] = rho_g * (m.vy[v0] - m.vy[v1]);  // eq 1
    const idx f = m.fseg_fracture[g];
    s.aperture0[g] = m.frac_aperture[f];
    s.permeability[g] = m.frac_permeability[f];
    if (m.frac_flow[f] != static_cast<std::int8_t>(FractureFlow::Conductive)) continue;  // impervious: nothing
    s.conductive[g] = 1;
    const real a = m.frac_aperture[f];
    // Tangential: cubic law a^3/(12 mu), or k_f a / mu when a permeability is given.
    s.transmissivity[g] = m.frac_permeability[f] > 0 ? m.frac_permeability[f] * a / p.viscosity
                                                     : a * a * a / (12 * p.viscosity);
    t_sum += s.transmissivity[g];
    ++t_count;
    if (with_pore) {
      // Exchange per face (eq 13): h given, or h = 2 k_n / (mu a), or full contact; stored as h L / 2.
      real h = m.frac_exchange[f] >= 0 ? m.frac_exchange[f]
               : m.frac_normal_permeability[f] > 0 ? 2 * m.frac_normal_permeability[f] / (p.viscosity * a)
                                                   : fracture_flow::kFullContact * face_mobility(g) / len;
      s.exchange[g] = 0.5 * h * len;
    }
    for (int end = 0; end < 2; ++end) {
      s.volume[m.fseg_node[2 * g + end]] += 0.5 * a * len;
      node_aperture[m.fseg_node[2 * g + end]] += a;
    }
  }
  s.inflow.assign(nc, 0.0);
  s.fixed.assign(nc, 0);
  s.fixed_value.assign(nc, 0.0);
  s.initial.assign(nc, p.initial_pore_pressure);
  const auto on = side_vertices(m);
  std::vector<std::vector<idx>> bnbr;  // with gravity: each boundary vertex's neighbours along the boundary
  if (rho_g > 0) {
    bnbr.resize(m.vx.size());
    for (std::size_t b = 0; b < m.bedge_tri.size(); ++b) {
      const idx e = m.bedge_tri[b], k = m.bedge_edge[b];
      const idx v0 = m.tri_vertex[3 * e + k], v1 = m.tri_vertex[3 * e + (k + 1) % 3];
      bnbr[v0].push_back(v1);
      bnbr[v1].push_back(v0);
    }
  }
  real scale = std::fabs(p.initial_pore_pressure);
  const real extent = domain_extent(m);
  for (int side = 0; side < kSides; ++side) {
    const real v = p.pore_bc_value[side];
    for (idx c = 0; c < nc; ++c) {
      if (!on[side][m.fnode_vertex[c]] || !(s.volume[c] > 0)) continue;
      if (p.pore_bc[side] == PoreBc::Pressure) {
        // With gravity the side's potential p_b + rho g y, averaged over the fracture's mouth.
        s.fixed[c] = 1;
        s.fixed_value[c] = s.initial[c] = v + (rho_g > 0 ? rho_g * mouth_elevation(m, c, s.aperture0, bnbr) : 0.0);
        scale = std::fmax(scale, std::fabs(v));
      } else if (p.pore_bc[side] == PoreBc::Inflow) {
        s.inflow[c] += v * node_aperture[c];  // Darcy flux through the fracture's cross-section
      }
    }
  }
  const real t_mean = t_count ? t_sum / t_count : 0;
  for (std::size_t i = 0; i < m.inj_node.size(); ++i) {
    if (s.fixed[m.inj_node[i]]) {
      const idx v = m.fnode_vertex[m.inj_node[i]];
      throw Error("injection[" + std::to_string(i) + "]: its fracture node at (" + std::to_string(m.vx[v]) + ", " +
                  std::to_string(m.vy[v]) + ") lies on a pore_pressure side, which would swallow the rate");
    }
    s.inflow[m.inj_node[i]] += m.inj_rate[i];
    if (t_mean > 0) scale = std::fmax(scale, std::fabs(m.inj_rate[i]) * extent / t_mean);
  }
  for (idx c = 0; c < nc; ++c)
    if (s.fixed[c]) s.inflow[c] = 0;
  if (p.physics.gravity) scale = std::fmax(scale, p.fluid_density * pore_flow::kGravity * extent);
  s.pressure_scale = scale > 0 ? scale : 1.0;
  return s;
}

std::vector<real> junction_conductance(const Model& m, const FractureSetup& fs) {
  const std::vector<idx> seg = junction_segments(m), fr = junction_fractures(m);
  auto view = [](const auto& v) { return Span<const typename std::decay_t<decltype(v)>::value_type>{v.data(), static_cast<idx>(v.size())}; };
  const fracture_flow::JunctionView j{m.n_rule_junctions(), view(m.fjunc_begin), view(m.fjunc_node), view(seg), view(fr)};
  std::vector<real> g(m.fjunc_node.size(), 0.0);
  for (idx jj = 0; jj < j.count; ++jj)
    fracture_flow::junction_conductances(j, jj, view(fs.transmissivity), view(fs.aperture0), view(fs.conductive),
                                         view(fs.volume), m.params.viscosity, Span<real>{g.data(), static_cast<idx>(g.size())});
  return g;
}

void add_exchange_slots(const Model& m, PoreSetup& ps) {
  const idx np = m.n_pore(), ns = m.n_fsegs();
  ps.ex_begin.assign(np + 1, 0);
  for (idx j = 0; j < 4 * ns; ++j) ++ps.ex_begin[m.fseg_face_pore[j] + 1];
  for (idx k = 0; k < np; ++k) ps.ex_begin[k + 1] += ps.ex_begin[k];
  ps.ex_slot.resize(4 * ns);
  std::vector<idx> fill(ps.ex_begin.begin(), ps.ex_begin.end() - 1);
  for (idx j = 0; j < 4 * ns; ++j) ps.ex_slot[fill[m.fseg_face_pore[j]]++] = j;  // ascending slots per node
}

}  // namespace hfdem
