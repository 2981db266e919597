// Candidate contact pairs by a uniform grid over the separated faces, and their gather lists.
#include "modules/contact_search.hpp"

#include <algorithm>
#include <cmath>

namespace hfdem {

namespace {
real segment_distance(real px, real py, real ax, real ay, real bx, real by) {
  const real dx = bx - ax, dy = by - ay, len2 = dx * dx + dy * dy;
  real s = len2 > 0 ? ((px - ax) * dx + (py - ay) * dy) / len2 : 0;
  s = std::fmin(1.0, std::fmax(0.0, s));
  return std::hypot(px - ax - s * dx, py - ay - s * dy);
}
}  // namespace

ContactList find_contacts(const Model& m, const MechanicsSetup& su, const std::vector<real>& x,
                          const std::vector<real>& y, const std::vector<real>& damage, real skin) {
  // Separated faces: free boundary edges and both faces of every broken joint (counter-clockwise corners).
  std::vector<idx> ea, eb;
  for (idx b = 0; b < m.n_bedges(); ++b) {
    const idx e = m.bedge_tri[b], k = m.bedge_edge[b];
    ea.push_back(3 * e + k);
    eb.push_back(3 * e + (k + 1) % 3);
  }
  for (idx j = 0; j < m.n_joints(); ++j) {
    if (damage[j] < 1) continue;
    for (int side = 0; side < 2; ++side) {
      ea.push_back(su.j_corner[4 * j + 2 * side]);
      eb.push_back(su.j_corner[4 * j + 2 * side + 1]);
    }
  }
  ContactList out;
  const idx ne = static_cast<idx>(ea.size());
  const idx ntri = static_cast<idx>(su.mass.size());
  out.tri_row.assign(ntri, -1);
  out.row_begin.assign(1, 0);
  if (ne == 0) return out;
  std::vector<idx> nodes(ea);
  nodes.insert(nodes.end(), eb.begin(), eb.end());
  std::sort(nodes.begin(), nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());

  // Grid over the faces' bounding box; each edge is listed in every cell its box (grown by skin) meets.
  real x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY, lmax = 0;
  for (idx i = 0; i < ne; ++i) {
    x0 = std::fmin(x0, std::fmin(x[ea[i]], x[eb[i]]));
    y0 = std::fmin(y0, std::fmin(y[ea[i]], y[eb[i]]));
    x1 = std::fmax(x1, std::fmax(x[ea[i]], x[eb[i]]));
    y1 = std::fmax(y1, std::fmax(y[ea[i]], y[eb[i]]));
    lmax = std::fmax(lmax, std::hypot(x[eb[i]] - x[ea[i]], y[eb[i]] - y[ea[i]]));
  }
  const real cell = lmax + 2 * skin;
  const idx nx = std::max<idx>(1, static_cast<idx>((x1 - x0) / cell) + 1);
  const idx ny = std::max<idx>(1, static_cast<idx>((y1 - y0) / cell) + 1);
  auto cx = [&](real v) { return std::min(nx - 1, std::max<idx>(0, static_cast<idx>((v - x0) / cell))); };
  auto cy = [&](real v) { return std::min(ny - 1, std::max<idx>(0, static_cast<idx>((v - y0) / cell))); };
  std::vector<std::vector<idx>> grid(static_cast<std::size_t>(nx) * ny);
  for (idx i = 0; i < ne; ++i) {
    const idx i0 = cx(std::fmin(x[ea[i]], x[eb[i]]) - skin), i1 = cx(std::fmax(x[ea[i]], x[eb[i]]) + skin);
    const idx j0 = cy(std::fmin(y[ea[i]], y[eb[i]]) - skin), j1 = cy(std::fmax(y[ea[i]], y[eb[i]]) + skin);
    for (idx jj = j0; jj <= j1; ++jj)
      for (idx ii = i0; ii <= i1; ++ii) grid[static_cast<std::size_t>(jj) * nx + ii].push_back(i);
  }
  // Pairs: node within skin of an edge of another triangle, not touching it at the start.
  for (idx n : nodes) {
    const std::vector<idx>& items = grid[static_cast<std::size_t>(cy(y[n])) * nx + cx(x[n])];
    for (idx i : items) {
      const idx a = ea[i], b = eb[i];
      if (a / 3 == n / 3) continue;
      const real len0 = std::hypot(su.x0[b] - su.x0[a], su.y0[b] - su.y0[a]);
      if (segment_distance(su.x0[n], su.y0[n], su.x0[a], su.y0[a], su.x0[b], su.y0[b]) < 1e-6 * len0) continue;
      if (segment_distance(x[n], y[n], x[a], y[a], x[b], y[b]) > skin) continue;
      out.node.push_back(n);
      out.e0.push_back(a);
      out.e1.push_back(b);
    }
  }
  // Gather lists: per triangle that holds a pair corner, 3 corner ranges of force slots (2 * (3 pair + role)).
  const idx np = static_cast<idx>(out.node.size());
  std::vector<std::vector<idx>> per_corner;
  std::vector<idx> corner_row(3 * static_cast<std::size_t>(ntri), -1);
  auto add = [&](idx c, idx slot) {
    const idx e = c / 3;
    if (out.tri_row[e] < 0) {
      out.tri_row[e] = static_cast<idx>(per_corner.size() / 3);
      per_corner.resize(per_corner.size() + 3);
    }
    per_corner[3 * static_cast<std::size_t>(out.tri_row[e]) + c % 3].push_back(slot);
  };
  for (idx k = 0; k < np; ++k) {
    add(out.node[k], 2 * (3 * k));
    add(out.e0[k], 2 * (3 * k + 1));
    add(out.e1[k], 2 * (3 * k + 2));
  }
  for (const auto& list : per_corner) {
    out.slot.insert(out.slot.end(), list.begin(), list.end());
    out.row_begin.push_back(static_cast<idx>(out.slot.size()));
  }
  return out;
}

}  // namespace hfdem
