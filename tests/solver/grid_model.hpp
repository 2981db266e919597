// Structured test models without gmsh: an nx x ny grid of split squares, with marked edges on fractures
// or fracture paths (a vertical fracture in the short form), through the real topology builder.
#pragma once
#include <cmath>
#include <string>
#include <vector>

#include "meshing.hpp"
#include "scene.hpp"
#include "topology.hpp"

namespace hfdem::test {

/// A mesh edge between grid vertices (i0, j0) and (i1, j1) on a fracture or a fracture path.
struct GridMark {
  int i0, j0, i1, j1;
  mesher::Owner owner;
  int index;
};

/// An nx x ny grid of split squares over the scene's rectangle, with `marks` on fractures or paths.
inline Model grid_model(const std::string& scene_toml, int nx, int ny, const std::vector<GridMark>& marks) {
  const mesher::Scene s = mesher::parse_scene(scene_toml, "grid.toml");
  const double x0 = s.domain[0].x, y0 = s.domain[0].y, x1 = s.domain[2].x, y1 = s.domain[2].y;
  const double dx = (x1 - x0) / nx, dy = (y1 - y0) / ny;
  mesher::TriMesh m;
  auto vid = [&](int i, int j) { return static_cast<std::int32_t>(j * (nx + 1) + i); };
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      m.x.push_back(x0 + i * dx);
      m.y.push_back(y0 + j * dy);
    }
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const std::int32_t a = vid(i, j), b = vid(i + 1, j), c = vid(i + 1, j + 1), d = vid(i, j + 1);
      if ((i + j) % 2 == 0) m.tri.insert(m.tri.end(), {a, b, c, a, c, d});
      else m.tri.insert(m.tri.end(), {a, b, d, b, c, d});
    }
  auto label = [&](std::int32_t a, std::int32_t b, mesher::Owner o, int idx) {
    m.labels[{std::min(a, b), std::max(a, b)}] = mesher::Pslg::Edge{a, b, o, idx};
  };
  for (int i = 0; i < nx; ++i) {
    label(vid(i, 0), vid(i + 1, 0), mesher::Owner::Boundary, 2);
    label(vid(i, ny), vid(i + 1, ny), mesher::Owner::Boundary, 3);
  }
  for (int j = 0; j < ny; ++j) {
    label(vid(0, j), vid(0, j + 1), mesher::Owner::Boundary, 0);
    label(vid(nx, j), vid(nx, j + 1), mesher::Owner::Boundary, 1);
  }
  for (const GridMark& k : marks) label(vid(k.i0, k.j0), vid(k.i1, k.j1), k.owner, k.index);
  return mesher::build_model(s, m);
}

/// The same grid, optionally cut by fracture 0 on x = x0 + i_frac * dx between rows j0 and j1.
inline Model grid_model(const std::string& scene_toml, int nx, int ny, int i_frac = -1, int j0 = 0, int j1 = 0) {
  std::vector<GridMark> marks;
  if (i_frac > 0)
    for (int j = j0; j < j1; ++j) marks.push_back({i_frac, j, i_frac, j + 1, mesher::Owner::Fracture, 0});
  return grid_model(scene_toml, nx, ny, marks);
}

/// Joint between the vertices at (xa, ya) and (xb, yb); -1 if none.
inline int joint_at(const Model& m, double xa, double ya, double xb, double yb) {
  for (int j = 0; j < m.n_joints(); ++j) {
    const int e = m.joint_tri[2 * j], k = m.joint_edge[2 * j];
    const int a = m.tri_vertex[3 * e + k], b = m.tri_vertex[3 * e + (k + 1) % 3];
    auto at = [&](int v, double x, double y) { return std::hypot(m.vx[v] - x, m.vy[v] - y) < 1e-9; };
    if ((at(a, xa, ya) && at(b, xb, yb)) || (at(a, xb, yb) && at(b, xa, ya))) return j;
  }
  return -1;
}

}  // namespace hfdem::test
