// gmsh meshing of the PSLG: points, lines, one plane surface, embedded DFN lines, a size field.
#include "meshing.hpp"

#include <gmsh.h>

#include <cmath>
#include <limits>
#include <random>
#include <unordered_map>

#include "error.hpp"

namespace hfdem::mesher {

namespace {
/// gmsh is a global library state: initialize once per call, finalize on every exit path.
struct GmshSession {
  GmshSession() {
    gmsh::initialize();
    gmsh::option::setNumber("General.Terminal", 0);
    gmsh::option::setNumber("General.NumThreads", 1);
    gmsh::model::add("hfdem");
  }
  ~GmshSession() { gmsh::finalize(); }
};
}  // namespace

TriMesh mesh_gmsh(const Pslg& g, double size, double fracture_size);

/// mesh.jitter: moves each vertex off the boundary, fractures and paths by a random offset of up to
/// `jitter` times its shortest edge (fixed seed: the same scene gives the same mesh), so that rows of
/// equal-sided triangles do not steer cracks. A move that would shrink an incident triangle below 30 %
/// of its area is retried smaller, then dropped.
void jitter_mesh(TriMesh& m, double jitter) {
  const std::size_t nv = m.x.size(), nt = m.tri.size() / 3;
  std::vector<char> fixed(nv, 0);
  for (const auto& kv : m.labels) fixed[kv.first.first] = fixed[kv.first.second] = 1;
  std::vector<double> hmin(nv, std::numeric_limits<double>::infinity());
  std::vector<std::size_t> start(nv + 1, 0), list(3 * nt);
  auto area = [&](std::size_t t) {
    const std::int32_t* v = &m.tri[3 * t];
    return (m.x[v[1]] - m.x[v[0]]) * (m.y[v[2]] - m.y[v[0]]) - (m.x[v[2]] - m.x[v[0]]) * (m.y[v[1]] - m.y[v[0]]);
  };
  for (std::size_t t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k) {
      const std::int32_t a = m.tri[3 * t + k], b = m.tri[3 * t + (k + 1) % 3];
      const double l = std::hypot(m.x[b] - m.x[a], m.y[b] - m.y[a]);
      hmin[a] = std::fmin(hmin[a], l);
      hmin[b] = std::fmin(hmin[b], l);
      ++start[a + 1];
    }
  for (std::size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  std::vector<std::size_t> fill(start.begin(), start.end() - 1);
  std::vector<double> area0(nt);
  for (std::size_t t = 0; t < nt; ++t) {
    area0[t] = area(t);
    for (int k = 0; k < 3; ++k) list[fill[m.tri[3 * t + k]]++] = t;
  }
  std::mt19937_64 rng(20261217);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (std::size_t v = 0; v < nv; ++v) {
    double dx, dy;
    do {
      dx = u(rng);
      dy = u(rng);
    } while (dx * dx + dy * dy > 1);
    if (fixed[v]) continue;
    const double x0 = m.x[v], y0 = m.y[v];
    for (double r = jitter * hmin[v]; r > 0.1 * jitter * hmin[v]; r *= 0.5) {
      m.x[v] = x0 + r * dx;
      m.y[v] = y0 + r * dy;
      bool ok = true;
      for (std::size_t i = start[v]; i < start[v + 1] && ok; ++i) ok = area(list[i]) > 0.3 * area0[list[i]];
      if (ok) break;
      m.x[v] = x0;
      m.y[v] = y0;
    }
  }
}

double estimate_triangles(const Pslg& g, double size, double fracture_size) {
  double area2 = 0, length = 0;
  for (const auto& e : g.boundary)
    area2 += g.points[e.a].x * g.points[e.b].y - g.points[e.b].x * g.points[e.a].y;  // shoelace
  for (const auto& e : g.edges)
    if (e.owner != Owner::Interface) length += std::hypot(g.points[e.b].x - g.points[e.a].x, g.points[e.b].y - g.points[e.a].y);
  const double per_area = 4 / std::sqrt(3.0);  // triangles per size^2 of area
  double n = per_area * 0.5 * std::fabs(area2) / (size * size);
  if (fracture_size < size) n += per_area * 10 * length / fracture_size;
  for (const RefineBox& b : g.refine) {  // the box, and its band of kRefineGrading * size where the size ramps
    if (b.size >= size) continue;
    const double w = b.x1 - b.x0, h = b.y1 - b.y0, t = kRefineGrading * size;
    n += per_area * (w * h * (1 / (b.size * b.size) - 1 / (size * size)) +
                     (2 * (w + h) * t + M_PI * t * t) * (1 / (b.size * size) - 1 / (size * size)));
  }
  return n;
}

TriMesh mesh_pslg(const Pslg& g, double size, double fracture_size) {
  try {
    return mesh_gmsh(g, size, fracture_size);
  } catch (const Error&) {
    throw;
  } catch (const std::string& s) {  // gmsh's API throws strings
    throw Error("gmsh: " + s);
  } catch (const std::exception& e) {
    throw Error(std::string("gmsh: ") + e.what());
  }
}

TriMesh mesh_gmsh(const Pslg& g, double size, double fracture_size) {
  GmshSession session;
  namespace geo = gmsh::model::geo;
  std::vector<int> pt(g.points.size(), -1);
  std::vector<bool> on_dfn(g.points.size(), false);
  for (const auto& e : g.edges)  // rock zone sides are edges of the mesh but not refined toward
    if (e.owner != Owner::Interface) on_dfn[e.a] = on_dfn[e.b] = true;
  auto point = [&](int i) {
    if (pt[i] < 0) pt[i] = geo::addPoint(g.points[i].x, g.points[i].y, 0, on_dfn[i] ? fracture_size : size);
    return pt[i];
  };
  std::vector<int> loop;
  std::vector<std::pair<int, const Pslg::Edge*>> curves;
  for (const auto& e : g.boundary) {
    const int c = geo::addLine(point(e.a), point(e.b));
    loop.push_back(c);
    curves.push_back({c, &e});
  }
  std::vector<int> dfn, embedded;  // fractures and paths; everything embedded (zone sides too)
  for (const auto& e : g.edges) {
    const int c = geo::addLine(point(e.a), point(e.b));
    if (e.owner != Owner::Interface) dfn.push_back(c);
    embedded.push_back(c);
    curves.push_back({c, &e});
  }
  const int cl = geo::addCurveLoop(loop);
  const int surf = geo::addPlaneSurface({cl});
  geo::synchronize();
  if (!embedded.empty()) gmsh::model::mesh::embed(1, embedded, 2, surf);
  std::vector<int> dfn_points;
  for (std::size_t i = 0; i < g.points.size(); ++i)
    if (on_dfn[i] && pt[i] >= 0) dfn_points.push_back(pt[i]);
  std::vector<double> fields;  // their minimum is the background size
  for (const RefineBox& b : g.refine) {
    const int f = gmsh::model::mesh::field::add("Box");
    gmsh::model::mesh::field::setNumber(f, "VIn", b.size);
    gmsh::model::mesh::field::setNumber(f, "VOut", size);
    gmsh::model::mesh::field::setNumber(f, "XMin", b.x0);
    gmsh::model::mesh::field::setNumber(f, "XMax", b.x1);
    gmsh::model::mesh::field::setNumber(f, "YMin", b.y0);
    gmsh::model::mesh::field::setNumber(f, "YMax", b.y1);
    gmsh::model::mesh::field::setNumber(f, "Thickness", kRefineGrading * size);
    fields.push_back(f);
  }
  if (!dfn.empty() && fracture_size < size) {
    // Grade from fracture_size on the DFN to size at a few element lengths away.
    const int dist = gmsh::model::mesh::field::add("Distance");
    std::vector<double> cd(dfn.begin(), dfn.end());
    gmsh::model::mesh::field::setNumbers(dist, "CurvesList", cd);
    gmsh::model::mesh::field::setNumber(dist, "NumPointsPerCurve", 100);  // "Sampling" from gmsh 4.9
    const int th = gmsh::model::mesh::field::add("Threshold");
    gmsh::model::mesh::field::setNumber(th, "InField", dist);
    gmsh::model::mesh::field::setNumber(th, "SizeMin", fracture_size);
    gmsh::model::mesh::field::setNumber(th, "SizeMax", size);
    gmsh::model::mesh::field::setNumber(th, "DistMin", fracture_size);
    gmsh::model::mesh::field::setNumber(th, "DistMax", 4 * size);
    fields.push_back(th);
  }
  if (!fields.empty()) {
    int bg = static_cast<int>(fields[0]);
    if (fields.size() > 1) {
      bg = gmsh::model::mesh::field::add("Min");
      gmsh::model::mesh::field::setNumbers(bg, "FieldsList", fields);
    }
    gmsh::model::mesh::field::setAsBackgroundMesh(bg);
    gmsh::option::setNumber("Mesh.MeshSizeExtendFromBoundary", 0);
  }
  gmsh::option::setNumber("Mesh.MeshSizeMax", size);
  gmsh::option::setNumber("Mesh.Algorithm", g.algorithm);
  gmsh::model::mesh::generate(2);

  TriMesh m;
  std::vector<std::size_t> tags;
  std::vector<double> coord, param;
  gmsh::model::mesh::getNodes(tags, coord, param, -1, -1, false, false);
  std::unordered_map<std::size_t, std::size_t> at;
  for (std::size_t i = 0; i < tags.size(); ++i) at[tags[i]] = i;
  std::vector<std::size_t> etags, enodes;
  gmsh::model::mesh::getElementsByType(2, etags, enodes, surf);
  if (etags.empty()) throw Error("gmsh produced no triangles (check the domain and mesh.size)");
  // Renumber only the nodes that triangles use, in order of first use.
  std::unordered_map<std::size_t, std::int32_t> id;
  auto vid = [&](std::size_t tag) {
    auto it = id.find(tag);
    if (it != id.end()) return it->second;
    const std::size_t k = at.at(tag);
    const auto v = static_cast<std::int32_t>(m.x.size());
    m.x.push_back(coord[3 * k]);
    m.y.push_back(coord[3 * k + 1]);
    id[tag] = v;
    return v;
  };
  for (std::size_t e = 0; e < etags.size(); ++e) {
    std::int32_t v[3] = {vid(enodes[3 * e]), vid(enodes[3 * e + 1]), vid(enodes[3 * e + 2])};
    const double a = (m.x[v[1]] - m.x[v[0]]) * (m.y[v[2]] - m.y[v[0]]) -
                     (m.x[v[2]] - m.x[v[0]]) * (m.y[v[1]] - m.y[v[0]]);
    if (a < 0) std::swap(v[1], v[2]);
    m.tri.insert(m.tri.end(), v, v + 3);
  }
  for (const auto& [c, e] : curves) {
    std::vector<std::size_t> lt, ln;
    gmsh::model::mesh::getElementsByType(1, lt, ln, c);
    for (std::size_t k = 0; k + 1 < ln.size(); k += 2) {
      auto ia = id.find(ln[k]), ib = id.find(ln[k + 1]);
      if (ia == id.end() || ib == id.end()) continue;
      const auto key = std::make_pair(std::min(ia->second, ib->second), std::max(ia->second, ib->second));
      m.labels[key] = *e;
    }
  }
  if (g.jitter > 0) jitter_mesh(m, g.jitter);
  return m;
}

}  // namespace hfdem::mesher
