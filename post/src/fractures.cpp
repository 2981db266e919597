// Hydraulic fracture measures per output (see fractures.hpp; definitions in docs/formats.md).
#include "fractures.hpp"

#include <cmath>
#include <limits>

#include "error.hpp"
#include "schema.hpp"

namespace hfdem::post {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
bool is_fracture_joint(const Model& m, int j) { return m.joint_kind[j] == static_cast<std::int8_t>(JointKind::Fracture); }
}  // namespace

bool segment_open(const Model& m, const std::vector<double>& damage, int s) {
  const int j = m.fseg_joint[s];
  // Fluid enters conductive pre-existing fractures and broken joints, never an impervious fracture.
  if (m.frac_flow[m.fseg_fracture[s]] != static_cast<std::int8_t>(FractureFlow::Conductive)) return false;
  return is_fracture_joint(m, j) || damage[j] >= 1;
}

HydraulicFracture hydraulic_fracture(const Model& m, const std::vector<double>& damage, int inj) {
  HydraulicFracture hf;
  std::vector<char> seen_node(static_cast<std::size_t>(m.n_fnodes()), 0), seen_seg(static_cast<std::size_t>(m.n_fsegs()), 0);
  seen_node[inj] = 1;
  std::vector<int> queue{inj};
  // The branch nodes of a junction (intersection rule) are one place: reaching one reaches all.
  const std::vector<int> junction = m.fnode_junction();
  for (std::size_t q = 0; q < queue.size(); ++q) {
    const int c = queue[q];
    if (junction[c] >= 0)
      for (int i = m.fjunc_begin[junction[c]]; i < m.fjunc_begin[junction[c] + 1]; ++i)
        if (!seen_node[m.fjunc_node[i]]) {
          seen_node[m.fjunc_node[i]] = 1;
          queue.push_back(m.fjunc_node[i]);
        }
    for (int k = m.fnode_seg_begin[c]; k < m.fnode_seg_begin[c + 1]; ++k) {
      const int s = m.fnode_seg[k];
      if (seen_seg[s] || !segment_open(m, damage, s)) continue;
      seen_seg[s] = 1;
      hf.segments.push_back(s);
      const int other = m.fseg_node[2 * s] == c ? m.fseg_node[2 * s + 1] : m.fseg_node[2 * s];
      if (!seen_node[other]) {
        seen_node[other] = 1;
        queue.push_back(other);
      }
    }
  }
  if (hf.segments.empty()) return hf;  // no open segment at the injection node: no hydraulic fracture yet
  hf.nodes = queue;

  // Principal axis: the major eigenvector of the covariance of the node positions (relative to the
  // injection node, for accuracy); where the covariance is isotropic, the direction to the farthest node.
  const int v0 = m.fnode_vertex[inj];
  const double x0 = m.vx[v0], y0 = m.vy[v0];
  // Each vertex once (a junction's branch nodes share theirs).
  std::vector<int> verts;
  {
    std::vector<char> seen_v(static_cast<std::size_t>(m.n_vertices()), 0);
    for (const int c : hf.nodes)
      if (!seen_v[m.fnode_vertex[c]]++) verts.push_back(m.fnode_vertex[c]);
  }
  const double n = static_cast<double>(verts.size());
  double mx = 0, my = 0;
  for (const int v : verts) {
    mx += (m.vx[v] - x0) / n;
    my += (m.vy[v] - y0) / n;
  }
  double cxx = 0, cyy = 0, cxy = 0;
  for (const int v : verts) {
    const double dx = m.vx[v] - x0 - mx, dy = m.vy[v] - y0 - my;
    cxx += dx * dx / n;
    cyy += dy * dy / n;
    cxy += dx * dy / n;
  }
  double ux, uy;
  if (std::hypot(0.5 * (cxx - cyy), cxy) > 1e-9 * (cxx + cyy)) {
    const double theta = 0.5 * std::atan2(2 * cxy, cxx - cyy);
    ux = std::cos(theta);
    uy = std::sin(theta);
  } else {
    double far = -1;
    ux = 1;
    uy = 0;
    for (const int v : verts) {
      const double dx = m.vx[v] - x0, dy = m.vy[v] - y0, d = std::hypot(dx, dy);
      if (d > far * (1 + 1e-12)) {
        far = d;
        ux = dx / d;
        uy = dy / d;
      }
    }
  }
  // Orientation: towards +x; towards +y when (within 1e-9 rad) vertical.
  if (ux < 0) {
    ux = -ux;
    uy = -uy;
  }
  if (ux < 1e-9 && uy < 0) {
    ux = -ux;
    uy = -uy;
  }
  hf.axis_x = ux;
  hf.axis_y = uy;
  for (const int v : verts) {
    const double p = (m.vx[v] - x0) * ux + (m.vy[v] - y0) * uy;
    hf.wing_a = std::fmax(hf.wing_a, p);
    hf.wing_b = std::fmax(hf.wing_b, -p);
  }
  return hf;
}

double broken_length(const Model& m, const std::vector<double>& damage) {
  double len = 0;
  for (int j = 0; j < m.n_joints(); ++j) {
    if (damage[j] < 1 || is_fracture_joint(m, j)) continue;
    const int e = m.joint_tri[2 * j], k = m.joint_edge[2 * j];
    const int a = m.tri_vertex[3 * e + k], b = m.tri_vertex[3 * e + (k + 1) % 3];
    len += std::hypot(m.vx[b] - m.vx[a], m.vy[b] - m.vy[a]);
  }
  return len;
}

std::vector<FractureRow> fracture_rows(const Results& r) {
  const Model& m = r.model;
  if (!r.has(schema::kDamage))
    throw Error(r.path + ": no mechanics in these results (no " + schema::kDamage +
                " field; fractures needs a run with physics.mechanics)");
  if (m.inj_node.empty())
    throw Error(r.path + ": the model has no [[injection]] (fractures follows the hydraulic fracture from the first one)");
  const int inj = m.inj_node[0];
  std::vector<int> at_injection{inj};
  if (const int jj = m.fnode_junction()[inj]; jj >= 0)
    at_injection.assign(m.fjunc_node.begin() + m.fjunc_begin[jj], m.fjunc_node.begin() + m.fjunc_begin[jj + 1]);
  const bool has_aperture = r.has(kApertureField), has_pressure = r.has(schema::kFracturePressure);
  std::vector<FractureRow> rows;
  for (std::size_t i = 0; i < r.times.size(); ++i) {
    const std::vector<double> damage = r.field(i, schema::kDamage);
    const HydraulicFracture hf = hydraulic_fracture(m, damage, inj);
    FractureRow row{r.times[i], hf.half_length(), kNaN, kNaN, broken_length(m, damage), hf.wing_a, hf.wing_b, kNaN};
    if (has_aperture) {
      // The open segments at the injection node; all of its segments while none is open.
      const std::vector<double> a = r.field(i, kApertureField);
      for (const int s : hf.segments) row.max_aperture = std::isnan(row.max_aperture) ? a[s] : std::fmax(row.max_aperture, a[s]);
      double open_sum = 0, all_sum = 0;
      int open_n = 0, all_n = 0;
      for (const int c : at_injection)  // the node, and the branch nodes of its junction
        for (int k = m.fnode_seg_begin[c]; k < m.fnode_seg_begin[c + 1]; ++k) {
          const int s = m.fnode_seg[k];
          all_sum += a[s];
          ++all_n;
          if (segment_open(m, damage, s)) {
            open_sum += a[s];
            ++open_n;
          }
        }
      row.injection_aperture = open_n ? open_sum / open_n : all_n ? all_sum / all_n : kNaN;
    }
    if (has_pressure) row.injection_pressure = r.field(i, schema::kFracturePressure)[inj];
    rows.push_back(row);
  }
  return rows;
}

}  // namespace hfdem::post
