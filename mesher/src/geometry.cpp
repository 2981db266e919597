// DFN insertion with CGAL's exact kernel: intersections, clipping, snapping, tiny-piece cleanup.
#include "geometry.hpp"

#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/intersections.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <sstream>

#include "error.hpp"

namespace hfdem::mesher {

namespace {
using K = CGAL::Exact_predicates_exact_constructions_kernel;
using P2 = K::Point_2;
using S2 = K::Segment_2;

struct Input {
  Point a, b;
  Owner owner;
  int index;
};

std::string name_of(const Input& in) {
  if (in.owner == Owner::Fracture) return "fracture[" + std::to_string(in.index) + "]";
  if (in.owner == Owner::Path) return "fracture_path[" + std::to_string(in.index) + "]";
  if (in.owner == Owner::Interface) return "rock_zone[" + std::to_string(in.index) + "]";
  return std::string("boundary ") + kSideNames[in.index];
}

double seg_distance(Point p, Point a, Point b, Point* foot) {
  const double dx = b.x - a.x, dy = b.y - a.y, l2 = dx * dx + dy * dy;
  double t = l2 > 0 ? ((p.x - a.x) * dx + (p.y - a.y) * dy) / l2 : 0;
  t = std::fmax(0.0, std::fmin(1.0, t));
  const Point f{a.x + t * dx, a.y + t * dy};
  if (foot) *foot = f;
  return std::hypot(p.x - f.x, p.y - f.y);
}

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(3);
  s << v;
  return s.str();
}
}  // namespace

int side_of_edge(Point a, Point b) {
  // Outward normal of a counter-clockwise boundary: (dy, -dx).
  const double nx = b.y - a.y, ny = -(b.x - a.x);
  if (std::fabs(nx) >= std::fabs(ny)) return nx < 0 ? 0 : 1;
  return ny < 0 ? 2 : 3;
}

Pslg build_pslg(const Scene& s) {
  Pslg g;
  const double tol = kSnapRelative * s.extent();
  g.tolerance = tol;
  g.refine = s.refine;
  g.algorithm = s.mesh_algorithm;
  g.jitter = s.mesh_jitter;
  std::vector<Input> in;
  const std::size_t nd = s.domain.size();
  for (std::size_t i = 0; i < nd; ++i) {
    const Point a = s.domain[i], b = s.domain[(i + 1) % nd];
    in.push_back({a, b, Owner::Boundary, side_of_edge(a, b)});
  }
  const std::size_t first_dfn = in.size();
  for (std::size_t i = 0; i < s.fractures.size(); ++i)
    in.push_back({s.fractures[i].from, s.fractures[i].to, Owner::Fracture, static_cast<int>(i)});
  for (std::size_t i = 0; i < s.paths.size(); ++i)
    in.push_back({s.paths[i].from, s.paths[i].to, Owner::Path, static_cast<int>(i)});
  const std::size_t first_zone = in.size();
  for (std::size_t i = 0; i < s.zones.size(); ++i) {
    const auto& b = s.zones[i].box;
    const Point c[4] = {{b[0], b[1]}, {b[2], b[1]}, {b[2], b[3]}, {b[0], b[3]}};
    for (int k = 0; k < 4; ++k) in.push_back({c[k], c[(k + 1) % 4], Owner::Interface, static_cast<int>(i)});
  }

  // An endpoint within `tol` of another segment (but not on it) is moved onto it, with a warning.
  for (std::size_t i = first_dfn; i < in.size(); ++i)
    for (Point* p : {&in[i].a, &in[i].b})
      for (std::size_t j = 0; j < in.size(); ++j) {
        if (j == i) continue;
        Point foot;
        const double d = seg_distance(*p, in[j].a, in[j].b, &foot);
        if (d > 0 && d <= tol) {
          g.warnings.push_back(name_of(in[i]) + ": end (" + fmt(p->x) + ", " + fmt(p->y) + ") snapped onto " +
                               name_of(in[j]) + " by " + fmt(d) + " m");
          *p = foot;
        }
      }

  // Exact intersections: every crossing or overlap end splits both segments.
  std::vector<S2> seg;
  for (const Input& e : in) seg.emplace_back(P2(e.a.x, e.a.y), P2(e.b.x, e.b.y));
  std::vector<std::vector<P2>> cuts(in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    cuts[i].push_back(seg[i].source());
    cuts[i].push_back(seg[i].target());
  }
  for (std::size_t i = 0; i < seg.size(); ++i)
    for (std::size_t j = i + 1; j < seg.size(); ++j) {
      if (!CGAL::do_overlap(seg[i].bbox(), seg[j].bbox())) continue;
      const auto x = CGAL::intersection(seg[i], seg[j]);
      if (!x) continue;
      if (const P2* p = boost::get<P2>(&*x)) {
        cuts[i].push_back(*p);
        cuts[j].push_back(*p);
      } else if (const S2* o = boost::get<S2>(&*x)) {
        for (const P2& q : {o->source(), o->target()}) {
          cuts[i].push_back(q);
          cuts[j].push_back(q);
        }
      }
    }

  // Points, merged within `tol` (first come keeps its place).
  auto point_id = [&](const P2& p) {
    const Point q{CGAL::to_double(p.x()), CGAL::to_double(p.y())};
    for (std::size_t k = 0; k < g.points.size(); ++k)
      if (std::hypot(g.points[k].x - q.x, g.points[k].y - q.y) <= tol) return static_cast<int>(k);
    g.points.push_back(q);
    return static_cast<int>(g.points.size() - 1);
  };
  for (std::size_t i = 0; i < nd; ++i) point_id(seg[i].source());  // domain corners first

  auto inside = [&](Point m) {
    // Strictly inside the polygon and farther than tol from its boundary.
    bool in_poly = false;
    for (std::size_t i = 0, k = nd - 1; i < nd; k = i++) {
      const Point a = s.domain[i], b = s.domain[k];
      if (seg_distance(m, a, b, nullptr) <= tol) return 0;  // on the boundary
      if (((a.y > m.y) != (b.y > m.y)) && (m.x < (b.x - a.x) * (m.y - a.y) / (b.y - a.y) + a.x)) in_poly = !in_poly;
    }
    return in_poly ? 1 : -1;
  };

  std::map<std::pair<int, int>, std::size_t> seen;  // fracture/path piece -> index in edges
  std::vector<int> kept(in.size(), 0), tiny(in.size(), 0);
  for (std::size_t i = 0; i < in.size(); ++i) {
    auto& c = cuts[i];
    const P2 src = seg[i].source();
    std::sort(c.begin(), c.end(), [&](const P2& u, const P2& v) {
      return CGAL::compare_distance_to_point(src, u, v) == CGAL::SMALLER;
    });
    c.erase(std::unique(c.begin(), c.end()), c.end());
    for (std::size_t k = 0; k + 1 < c.size(); ++k) {
      const int a = point_id(c[k]), b = point_id(c[k + 1]);
      const Pslg::Edge e{a, b, in[i].owner, in[i].index};
      if (a == b) {
        ++tiny[i];
        if (in[i].owner != Owner::Boundary)
          g.warnings.push_back(name_of(in[i]) + ": piece shorter than the tolerance " + fmt(tol) + " m dropped");
        continue;
      }
      if (in[i].owner == Owner::Boundary) {
        g.boundary.push_back(e);
        continue;
      }
      const Point m{0.5 * (g.points[a].x + g.points[b].x), 0.5 * (g.points[a].y + g.points[b].y)};
      const int where = inside(m);
      if (where < 0) continue;  // clipped: outside the domain
      const bool side = in[i].owner == Owner::Interface;  // a zone's side: only where it parts two rocks
      if (side && where == 0) continue;
      if (where == 0) {
        g.warnings.push_back(name_of(in[i]) + ": piece on the domain boundary dropped (the boundary bounds it)");
        ++kept[i];
        continue;
      }
      const auto key = std::make_pair(std::min(a, b), std::max(a, b));
      auto it = seen.find(key);
      if (it != seen.end()) {
        if (side) continue;  // a fracture or path (or another zone) already makes this piece an edge
        const Pslg::Edge& o = g.edges[it->second];
        g.warnings.push_back(name_of(in[i]) + ": overlaps " +
                             name_of(Input{{}, {}, o.owner, o.index}) + "; merged into it");
        ++kept[i];
        continue;
      }
      seen[key] = g.edges.size();
      g.edges.push_back(e);
      ++kept[i];
    }
  }
  for (std::size_t i = first_dfn; i < first_zone; ++i)
    if (!kept[i])
      throw Error(s.file + ": " + name_of(in[i]) +
                  (tiny[i] && cuts[i].size() <= 2 ? ": shorter than the geometric tolerance " + fmt(tol) + " m"
                                                  : ": lies wholly outside the domain"));
  return g;
}

}  // namespace hfdem::mesher
