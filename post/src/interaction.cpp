// Hydraulic/natural fracture interaction (see interaction.hpp; definitions in docs/formats.md).
#include "interaction.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <utility>

#include "error.hpp"
#include "schema.hpp"

namespace hfdem::post {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kMinCrossing = 0.01;  // [m]: crossing tolerance max(3h, 1 cm)

/// A natural fracture's straight line: centroid and unit direction, + towards +x (+y when vertical).
struct Line {
  double cx = 0, cy = 0, ux = 1, uy = 0;
  double t(double x, double y) const { return (x - cx) * ux + (y - cy) * uy; }  // along
  double d(double x, double y) const { return ux * (y - cy) - uy * (x - cx); }  // signed, + on the left
};

Line fit_line(const InteractionInput& in, const std::vector<int>& verts) {
  Line l;
  const double n = static_cast<double>(verts.size());
  for (const int v : verts) {
    l.cx += in.x[v] / n;
    l.cy += in.y[v] / n;
  }
  double cxx = 0, cyy = 0, cxy = 0;
  for (const int v : verts) {
    const double dx = in.x[v] - l.cx, dy = in.y[v] - l.cy;
    cxx += dx * dx;
    cyy += dy * dy;
    cxy += dx * dy;
  }
  const double theta = 0.5 * std::atan2(2 * cxy, cxx - cyy);  // major axis of the vertices
  l.ux = std::cos(theta);
  l.uy = std::sin(theta);
  if (l.ux < 0 || (std::fabs(l.ux) < 1e-9 && l.uy < 0)) {
    l.ux = -l.ux;
    l.uy = -l.uy;
  }
  return l;
}

/// Earlier break first; the lower joint index on a tie.
bool earlier(const InteractionInput& in, int j, int k) {
  const double tj = in.joints[j].break_time, tk = in.joints[k].break_time;
  return tj < tk || (tj == tk && j < k);
}

int find(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}
}  // namespace

const char* mode_name(InteractionMode m) {
  switch (m) {
    case InteractionMode::Crossed: return "crossed";
    case InteractionMode::Arrested: return "arrested";
    case InteractionMode::Dilated: return "dilated";
    case InteractionMode::None: return "none";
  }
  return "none";
}

double resolved_normal_stress(double sx, double sy, double sxy, double ux, double uy) {
  const double nx = -uy, ny = ux;
  return sx * nx * nx + sy * ny * ny + 2 * sxy * nx * ny;
}

std::vector<InteractionRow> classify_interactions(const InteractionInput& in) {
  const int nv = static_cast<int>(in.x.size()), nj = static_cast<int>(in.joints.size());
  auto rock_broken = [&](int j) { return in.joints[j].fracture < 0 && in.joints[j].broken; };
  auto length = [&](const InteractionJoint& q) { return std::hypot(in.x[q.b] - in.x[q.a], in.y[q.b] - in.y[q.a]); };

  // Reached from the injections through broken rock joints and natural-fracture joints.
  std::vector<int> begin(static_cast<std::size_t>(nv) + 1, 0), adj;
  for (int j = 0; j < nj; ++j)
    if (in.joints[j].fracture >= 0 || rock_broken(j)) {
      ++begin[in.joints[j].a + 1];
      ++begin[in.joints[j].b + 1];
    }
  std::partial_sum(begin.begin(), begin.end(), begin.begin());
  adj.resize(static_cast<std::size_t>(begin[nv]));
  {
    std::vector<int> fill(begin.begin(), begin.end() - 1);
    for (int j = 0; j < nj; ++j)
      if (in.joints[j].fracture >= 0 || rock_broken(j)) {
        adj[fill[in.joints[j].a]++] = j;
        adj[fill[in.joints[j].b]++] = j;
      }
  }
  // Vertices reached from the injections, not passing along natural fracture `skip` (-1: none).
  auto reach = [&](int skip) {
    std::vector<char> reached(static_cast<std::size_t>(nv), 0);
    std::vector<int> queue;
    for (const int v : in.injection_vertices)
      if (!reached[v]++) queue.push_back(v);
    for (std::size_t q = 0; q < queue.size(); ++q)
      for (int s = begin[queue[q]]; s < begin[queue[q] + 1]; ++s) {
        const InteractionJoint& jt = in.joints[adj[s]];
        if (skip >= 0 && jt.fracture == skip) continue;
        for (const int w : {jt.a, jt.b})
          if (!reached[w]++) queue.push_back(w);
      }
    return reached;
  };
  const std::vector<char> reached = reach(-1);
  std::vector<int> hf;  // broken rock joints of the hydraulic fracture
  for (int j = 0; j < nj; ++j)
    if (rock_broken(j) && reached[in.joints[j].a]) hf.push_back(j);

  std::vector<std::vector<int>> nf_joints(static_cast<std::size_t>(std::max(in.n_fractures, 0)));
  for (int j = 0; j < nj; ++j)
    if (in.joints[j].fracture >= 0 && in.joints[j].fracture < in.n_fractures)
      nf_joints[in.joints[j].fracture].push_back(j);

  std::vector<char> on_nf(static_cast<std::size_t>(nv), 0);
  std::vector<InteractionRow> rows;
  for (int f = 0; f < in.n_fractures; ++f) {
    InteractionRow row{f, InteractionMode::None, kNaN, kNaN, kNaN, kNaN};
    const std::vector<int>& own = nf_joints[f];
    if (own.empty()) {  // clipped or merged away: nothing to meet
      rows.push_back(row);
      continue;
    }
    std::vector<int> verts;
    for (const int j : own)
      for (const int v : {in.joints[j].a, in.joints[j].b})
        if (!on_nf[v]++) verts.push_back(v);
    // A fracture an injection sits on is the hydraulic fracture's starter, not one it meets: no row.
    if (std::any_of(in.injection_vertices.begin(), in.injection_vertices.end(), [&](int v) { return on_nf[v] != 0; })) {
      for (const int v : verts) on_nf[v] = 0;
      continue;
    }
    const Line line = fit_line(in, verts);
    auto touches = [&](int j) { return on_nf[in.joints[j].a] || on_nf[in.joints[j].b]; };

    // Contact: the earliest-broken joint of the hydraulic fracture that touches the fracture, reached
    // without passing along it (a crack that joins only through the fracture did not bring the fluid).
    int contact = -1;
    std::vector<char> arrived;
    for (const int j : hf)
      if (touches(j)) {
        if (arrived.empty()) arrived = reach(f);
        if (arrived[in.joints[j].a] && (contact < 0 || earlier(in, j, contact))) contact = j;
      }
    if (contact < 0) {
      for (const int v : verts) on_nf[v] = 0;
      rows.push_back(row);
      continue;
    }
    const InteractionJoint& cj = in.joints[contact];
    auto dist = [&](int v, int w) { return std::hypot(in.x[w] - in.x[v], in.y[w] - in.y[v]); };
    auto nearest_injection = [&](int v) {
      int best = in.injection_vertices.front();
      for (const int w : in.injection_vertices)
        if (dist(v, w) < dist(v, best)) best = w;
      return best;
    };
    // X: the contact joint's end on the fracture (the one nearer an injection if both are).
    int xv = on_nf[cj.a] ? cj.a : cj.b;
    if (on_nf[cj.a] && on_nf[cj.b] && dist(cj.b, nearest_injection(cj.b)) < dist(cj.a, nearest_injection(cj.a)))
      xv = cj.b;
    row.contact_time = cj.break_time;
    row.contact_x = in.x[xv];
    row.contact_y = in.y[xv];
    const double tx = line.t(in.x[xv], in.y[xv]);

    // Near side: the side of the injection nearest X; on the line, that of the contact joint's other end.
    const int inj = nearest_injection(xv);
    auto side = [&](int v) {  // 0 on the line (the fracture's own vertices included), else +-1
      const double d = line.d(in.x[v], in.y[v]);
      return on_nf[v] || std::fabs(d) <= in.tolerance ? 0 : d > 0 ? 1 : -1;
    };
    int near = side(inj);
    if (near == 0) near = side(xv == cj.a ? cj.b : cj.a);

    // Far-side chains: components (through shared vertices) of the hydraulic fracture's joints with
    // every end on the line or beyond it and at least one beyond.
    std::vector<int> far;
    if (near != 0)
      for (const int j : hf) {
        const int sa = side(in.joints[j].a), sb = side(in.joints[j].b);
        if ((sa == 0 || sa == -near) && (sb == 0 || sb == -near) && (sa != 0 || sb != 0)) far.push_back(j);
      }
    std::vector<int> parent(far.size());
    std::iota(parent.begin(), parent.end(), 0);
    {
      std::map<int, int> first;  // vertex -> first far joint there
      for (std::size_t i = 0; i < far.size(); ++i)
        for (const int v : {in.joints[far[i]].a, in.joints[far[i]].b}) {
          auto [it, fresh] = first.emplace(v, static_cast<int>(i));
          if (!fresh) parent[find(parent, static_cast<int>(i))] = find(parent, it->second);
        }
    }
    std::vector<int> size(far.size(), 0), start(far.size(), -1);  // per root: joints, earliest touching
    for (std::size_t i = 0; i < far.size(); ++i) {
      const int r = find(parent, static_cast<int>(i));
      ++size[r];
      if (touches(far[i]) && (start[r] < 0 || earlier(in, far[i], start[r]))) start[r] = far[i];
    }
    int reinit = -1;
    for (std::size_t r = 0; r < far.size(); ++r)
      if (size[r] >= 3 && start[r] >= 0 && (reinit < 0 || earlier(in, start[r], reinit))) reinit = start[r];

    // h: mean length of the fracture's joints at X.
    double len = 0;
    int count = 0;
    for (const int j : own)
      if (in.joints[j].a == xv || in.joints[j].b == xv) {
        len += length(in.joints[j]);
        ++count;
      }
    row.h = len / count;

    // Pressurised: fracture pressure above the in-situ normal stress, per branch (either side of X).
    const double sn = resolved_normal_stress(in.in_situ_x, in.in_situ_y, in.in_situ_xy, line.ux, line.uy);
    double total[2] = {0, 0}, wet[2] = {0, 0};
    for (const int j : own) {
      const InteractionJoint& q = in.joints[j];
      const double l = length(q);
      const int b = line.t(0.5 * (in.x[q.a] + in.x[q.b]), 0.5 * (in.y[q.a] + in.y[q.b])) > tx ? 0 : 1;
      total[b] += l;
      if (q.pressure > sn) wet[b] += l;  // false for nan
    }
    for (int b = 0; b < 2; ++b)
      if (total[b] > 0) row.pressurised_fraction = std::fmax(row.pressurised_fraction, wet[b] / total[b]);
    const bool pressurised = row.pressurised_fraction > 0.5;

    if (reinit >= 0) {
      const InteractionJoint& rj = in.joints[reinit];
      const int rv = on_nf[rj.a] ? rj.a : rj.b;
      const double dt = line.t(in.x[rv], in.y[rv]) - tx;
      row.offset = std::fabs(dt);
      row.branch = row.offset > in.tolerance ? (dt > 0 ? 1 : -1) : 0;
    }
    if (reinit >= 0 && row.offset <= std::fmax(3 * row.h, kMinCrossing)) row.mode = InteractionMode::Crossed;
    else row.mode = pressurised ? InteractionMode::Dilated : InteractionMode::Arrested;
    for (const int v : verts) on_nf[v] = 0;
    rows.push_back(row);
  }
  return rows;
}

InteractionInput interaction_input(const Results& r) {
  const Model& m = r.model;
  if (!r.has(schema::kDamage))
    throw Error(r.path + ": no mechanics in these results (no " + std::string(schema::kDamage) +
                " field; interaction needs a run with physics.mechanics and fracturing)");
  if (!m.params.physics.fracturing)
    throw Error(r.path + ": no fracturing in this run (interaction needs physics.fracturing)");
  // Rows of /fractures: the [[fracture]] entries, then one per path with fluid-driven growth.
  const bool grow = m.params.physics.fracture_flow && m.params.physics.fracturing;
  const long long nf = static_cast<long long>(m.frac_flow.size()) -
                       (grow ? static_cast<long long>(m.path_tensile.size()) : 0);
  if (nf <= 0) throw Error(r.path + ": the model has no natural fracture ([[fracture]]) to interact with");
  if (m.inj_node.empty())
    throw Error(r.path + ": the model has no [[injection]] (interaction follows the hydraulic fracture from it)");

  InteractionInput in;
  in.n_fractures = static_cast<int>(nf);
  in.in_situ_x = m.params.in_situ_x;
  in.in_situ_y = m.params.in_situ_y;
  in.in_situ_xy = m.params.in_situ_xy;
  // One id per vertex position.
  std::vector<int> id(static_cast<std::size_t>(m.n_vertices()));
  {
    std::map<std::pair<double, double>, int> at;
    for (int v = 0; v < m.n_vertices(); ++v) {
      auto [it, fresh] = at.emplace(std::make_pair(m.vx[v], m.vy[v]), static_cast<int>(in.x.size()));
      if (fresh) {
        in.x.push_back(m.vx[v]);
        in.y.push_back(m.vy[v]);
      }
      id[v] = it->second;
    }
  }
  if (!in.x.empty()) {
    const auto [x0, x1] = std::minmax_element(in.x.begin(), in.x.end());
    const auto [y0, y1] = std::minmax_element(in.y.begin(), in.y.end());
    in.tolerance = 1e-6 * std::hypot(*x1 - *x0, *y1 - *y0);
  }
  for (const int c : m.inj_node) in.injection_vertices.push_back(id[m.fnode_vertex[c]]);

  const std::size_t last = r.times.size() - 1;
  const std::vector<double> damage = r.field(last, schema::kDamage);
  std::vector<double> when;
  if (r.has(schema::kBreakTime)) {
    when = r.field(last, schema::kBreakTime);
  } else {  // without break_time: the first output at which the joint is broken
    when.assign(damage.size(), kNaN);
    for (std::size_t i = 0; i <= last; ++i) {
      const std::vector<double> d = i == last ? damage : r.field(i, schema::kDamage);
      for (std::size_t j = 0; j < d.size(); ++j)
        if (d[j] >= 1 && std::isnan(when[j])) when[j] = r.times[i];
    }
  }
  std::vector<double> p_joint(static_cast<std::size_t>(m.n_joints()), kNaN);
  if (r.has(schema::kFracturePressure)) {
    const std::vector<double> p = r.field(last, schema::kFracturePressure);
    for (int s = 0; s < m.n_fsegs(); ++s)
      p_joint[m.fseg_joint[s]] = 0.5 * (p[m.fseg_node[2 * s]] + p[m.fseg_node[2 * s + 1]]);
  }
  for (int j = 0; j < m.n_joints(); ++j) {
    const int e = m.joint_tri[2 * j], k = m.joint_edge[2 * j];
    const bool nf_joint = m.joint_kind[j] == static_cast<std::int8_t>(JointKind::Fracture);
    const int a = id[m.tri_vertex[3 * e + k]], b = id[m.tri_vertex[3 * e + (k + 1) % 3]];
    in.joints.push_back({a, b, nf_joint ? m.joint_fracture[j] : -1, !nf_joint && damage[j] >= 1, when[j], p_joint[j]});
  }
  return in;
}

}  // namespace hfdem::post
