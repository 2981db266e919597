// Mesher topology: split pore nodes, fracture segments and junctions for known geometries, with the
// expected counts derived independently from the mesh vertices that lie on each fracture line.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "error.hpp"
#include "geometry.hpp"
#include "meshing.hpp"
#include "model.hpp"
#include "scene.hpp"
#include "topology.hpp"

using hfdem::Error;
using hfdem::JointKind;
using hfdem::Model;
using namespace hfdem::mesher;
using ::testing::HasSubstr;

namespace {

constexpr double kOn = 1e-9;  // a vertex within this distance of a line is on it [m]

struct Seg {
  double x0, y0, x1, y1;
};

std::string fracture_toml(const Seg& f, const char* table = "fracture") {
  auto num = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.17g", v);
    std::string s = b;
    if (s.find_first_of(".eE") == std::string::npos) s += ".0";
    return s;
  };
  return std::string("[[") + table + "]]\nfrom = [" + num(f.x0) + ", " + num(f.y0) + "]\nto = [" + num(f.x1) +
         ", " + num(f.y1) + "]\n";
}

/// 2 x 2 m box with pore flow, fixed pressure left and right, mesh size `h`, plus `extra`.
std::string box_scene(const std::string& extra, double h = 0.25) {
  return "[domain]\nrectangle = [0.0, 0.0, 2.0, 2.0]\n[mesh]\nsize = " + std::to_string(h) +
         "\n[physics]\npore_flow = true\nfracture_flow = true\n[[boundary]]\nside = \"left\"\npore_pressure = 1000.0\n"
         "[[boundary]]\nside = \"right\"\npore_pressure = 0.0\n" +
         extra;
}

struct Built {
  Scene scene;
  Pslg pslg;
  TriMesh mesh;
  Model model;
};

Built build(const std::string& toml) {
  Built b;
  b.scene = parse_scene(toml, "topology.toml");
  b.pslg = build_pslg(b.scene);
  b.mesh = mesh_pslg(b.pslg, b.scene.mesh_size, b.scene.fracture_size);
  b.model = build_model(b.scene, b.mesh);
  return b;
}

double distance_to_segment(double px, double py, const Seg& s) {
  const double dx = s.x1 - s.x0, dy = s.y1 - s.y0;
  double t = ((px - s.x0) * dx + (py - s.y0) * dy) / (dx * dx + dy * dy);
  t = std::fmax(0.0, std::fmin(1.0, t));
  return std::hypot(px - (s.x0 + t * dx), py - (s.y0 + t * dy));
}

/// Mesh vertices on segment `s` (computed from coordinates only).
std::set<int> vertices_on(const Model& m, const Seg& s) {
  std::set<int> out;
  for (int v = 0; v < m.n_vertices(); ++v)
    if (distance_to_segment(m.vx[v], m.vy[v], s) < kOn) out.insert(v);
  return out;
}

bool is_vertex_at(const Model& m, int v, double x, double y) {
  return std::hypot(m.vx[v] - x, m.vy[v] - y) < kOn;
}

int count_kind(const Model& m, JointKind k) {
  int n = 0;
  for (auto kind : m.joint_kind) n += static_cast<JointKind>(kind) == k;
  return n;
}

/// Invariants every built model must satisfy, whatever its fractures.
void check_invariants(const Model& m, const std::vector<Seg>& fractures) {
  const int ne = m.n_triangles();
  const int np = m.n_pore();
  // pore_corner CSR: every corner slot exactly once, under the pore node that tri_pore names.
  ASSERT_EQ(m.pore_corner_begin.size(), static_cast<std::size_t>(np + 1));
  EXPECT_EQ(m.pore_corner_begin.front(), 0);
  EXPECT_EQ(m.pore_corner_begin.back(), 3 * ne);
  ASSERT_EQ(m.pore_corner.size(), static_cast<std::size_t>(3 * ne));
  std::vector<int> seen(3 * ne, 0);
  for (int k = 0; k < np; ++k) {
    EXPECT_LT(m.pore_corner_begin[k], m.pore_corner_begin[k + 1]) << "pore node " << k << " has no corner";
    for (int s = m.pore_corner_begin[k]; s < m.pore_corner_begin[k + 1]; ++s) {
      const int c = m.pore_corner[s];
      ASSERT_GE(c, 0);
      ASSERT_LT(c, 3 * ne);
      ++seen[c];
      EXPECT_EQ(m.tri_pore[c], k);
      EXPECT_EQ(m.tri_vertex[c], m.pore_vertex[k]);
    }
  }
  for (int c = 0; c < 3 * ne; ++c) EXPECT_EQ(seen[c], 1) << "corner " << c;

  // One fracture joint per segment; the segment's 4 face pore nodes.
  EXPECT_EQ(count_kind(m, JointKind::Fracture), m.n_fsegs());
  ASSERT_EQ(m.fseg_face_pore.size(), static_cast<std::size_t>(4 * m.n_fsegs()));
  for (int s = 0; s < m.n_fsegs(); ++s) {
    const int va = m.fnode_vertex[m.fseg_node[2 * s]], vb = m.fnode_vertex[m.fseg_node[2 * s + 1]];
    EXPECT_NE(va, vb);
    const int* fp = &m.fseg_face_pore[4 * s];
    EXPECT_EQ(m.pore_vertex[fp[0]], va) << "segment " << s;
    EXPECT_EQ(m.pore_vertex[fp[1]], vb) << "segment " << s;
    EXPECT_EQ(m.pore_vertex[fp[2]], va) << "segment " << s;
    EXPECT_EQ(m.pore_vertex[fp[3]], vb) << "segment " << s;
    EXPECT_FALSE(fp[0] == fp[2] && fp[1] == fp[3]) << "segment " << s << ": both faces share their pore nodes";
    // The segment is a mesh edge on its own fracture line.
    const int f = m.fseg_fracture[s];
    ASSERT_GE(f, 0);
    ASSERT_LT(f, static_cast<int>(fractures.size()));
    EXPECT_LT(distance_to_segment(m.vx[va], m.vy[va], fractures[f]), kOn) << "segment " << s;
    EXPECT_LT(distance_to_segment(m.vx[vb], m.vy[vb], fractures[f]), kOn) << "segment " << s;
    EXPECT_EQ(static_cast<JointKind>(m.joint_kind[m.fseg_joint[s]]), JointKind::Fracture);
    EXPECT_EQ(m.joint_fracture[m.fseg_joint[s]], f);
  }
}

/// Length of fracture `f` covered by its segments.
double covered_length(const Model& m, int f) {
  double len = 0;
  for (int s = 0; s < m.n_fsegs(); ++s) {
    if (m.fseg_fracture[s] != f) continue;
    const int a = m.fnode_vertex[m.fseg_node[2 * s]], b = m.fnode_vertex[m.fseg_node[2 * s + 1]];
    len += std::hypot(m.vx[a] - m.vx[b], m.vy[a] - m.vy[b]);
  }
  return len;
}

}  // namespace

TEST(TopologySplit, NoFractureNoSplit) {
  const Built b = build(box_scene(""));
  const Model& m = b.model;
  EXPECT_GT(m.n_triangles(), 50);
  EXPECT_EQ(m.n_split(), 0);
  EXPECT_EQ(m.n_fsegs(), 0);
  EXPECT_EQ(count_kind(m, JointKind::Intact), m.n_joints());
  check_invariants(m, {});
}

TEST(TopologySplit, ThroughFractureSplitsEveryVertexOnIt) {
  const Seg f{0.0, 1.0, 2.0, 1.0};
  const Built b = build(box_scene(fracture_toml(f)));
  const Model& m = b.model;
  const std::set<int> on = vertices_on(m, f);
  ASSERT_GE(on.size(), 9u);  // 2 m at size 0.25
  EXPECT_EQ(m.n_split(), static_cast<int>(on.size()));
  EXPECT_EQ(m.n_fsegs(), static_cast<int>(on.size()) - 1);
  EXPECT_EQ(m.n_fnodes(), static_cast<int>(on.size()));
  EXPECT_EQ(m.n_junctions(), 0);
  EXPECT_NEAR(covered_length(m, 0), 2.0, 1e-9);
  check_invariants(m, {f});
  // A through cut separates both ends of every segment.
  for (int s = 0; s < m.n_fsegs(); ++s) {
    EXPECT_NE(m.fseg_face_pore[4 * s], m.fseg_face_pore[4 * s + 2]);
    EXPECT_NE(m.fseg_face_pore[4 * s + 1], m.fseg_face_pore[4 * s + 3]);
  }
}

TEST(TopologySplit, InteriorFractureKeepsItsTipsShared) {
  const Seg f{0.5, 1.0, 1.5, 1.0};
  const Built b = build(box_scene(fracture_toml(f)));
  const Model& m = b.model;
  const std::set<int> on = vertices_on(m, f);
  ASSERT_GE(on.size(), 5u);
  EXPECT_EQ(m.n_split(), static_cast<int>(on.size()) - 2);
  EXPECT_EQ(m.n_fsegs(), static_cast<int>(on.size()) - 1);
  EXPECT_NEAR(covered_length(m, 0), 1.0, 1e-9);
  // Each tip has exactly one pore node.
  for (int v : on) {
    int pores = 0;
    for (int k = 0; k < m.n_pore(); ++k) pores += m.pore_vertex[k] == v;
    const bool tip = is_vertex_at(m, v, 0.5, 1.0) || is_vertex_at(m, v, 1.5, 1.0);
    EXPECT_EQ(pores, tip ? 1 : 2) << "vertex " << v << " at " << m.vx[v] << "," << m.vy[v];
  }
  check_invariants(m, {f});
}

TEST(TopologySplit, CrossingMakesFourPoreNodesAndOneJunction) {
  const Seg f0{0.5, 0.5, 1.5, 1.5}, f1{0.5, 1.5, 1.5, 0.5};
  const Built b = build(box_scene(fracture_toml(f0) + fracture_toml(f1)));
  const Model& m = b.model;
  const std::set<int> on0 = vertices_on(m, f0), on1 = vertices_on(m, f1);
  std::set<int> all = on0;
  all.insert(on1.begin(), on1.end());
  std::vector<int> shared;
  for (int v : on0)
    if (on1.count(v)) shared.push_back(v);
  ASSERT_EQ(shared.size(), 1u);
  EXPECT_TRUE(is_vertex_at(m, shared[0], 1.0, 1.0));
  ASSERT_EQ(all.size(), on0.size() + on1.size() - 1);
  // 4 tips: 0 extra; the crossing: 3 extra; every other vertex on a fracture: 1 extra.
  const int expected = static_cast<int>(all.size()) - 4 - 1 + 3;
  EXPECT_EQ(m.n_split(), expected);
  EXPECT_EQ(m.n_junctions(), 1);
  // The junction is the crossing: under the intersection rule (the default) each of its 4 segment ends
  // has its own fracture node, all listed in the one junction.
  int pores_at_crossing = 0;
  for (int k = 0; k < m.n_pore(); ++k) pores_at_crossing += m.pore_vertex[k] == shared[0];
  EXPECT_EQ(pores_at_crossing, 4);
  ASSERT_EQ(m.n_rule_junctions(), 1);
  ASSERT_EQ(m.fjunc_begin[1], 4);
  for (int c = 0; c < m.n_fnodes(); ++c) {
    const int deg = m.fnode_seg_begin[c + 1] - m.fnode_seg_begin[c];
    const bool listed = std::count(m.fjunc_node.begin(), m.fjunc_node.end(), c) == 1;
    EXPECT_EQ(listed, m.fnode_vertex[c] == shared[0]);
    if (m.fnode_vertex[c] == shared[0]) EXPECT_EQ(deg, 1);
    else EXPECT_LE(deg, 2);
  }
  EXPECT_NEAR(covered_length(m, 0), std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(covered_length(m, 1), std::sqrt(2.0), 1e-9);
  check_invariants(m, {f0, f1});
}

TEST(TopologySplit, FractureTouchingTheBoundaryAtOneEnd) {
  const Seg f{0.0, 1.0, 1.0, 1.0};
  const Built b = build(box_scene(fracture_toml(f)));
  const Model& m = b.model;
  const std::set<int> on = vertices_on(m, f);
  ASSERT_GE(on.size(), 5u);
  EXPECT_EQ(m.n_split(), static_cast<int>(on.size()) - 1);
  check_invariants(m, {f});
}

TEST(TopologyGeometry, FracturePartlyOutsideIsClipped) {
  const Seg f{-1.0, 1.0, 1.0, 1.0};
  const Built b = build(box_scene(fracture_toml(f)));
  const Model& m = b.model;
  ASSERT_GT(m.n_fsegs(), 0);
  for (int s = 0; s < m.n_fsegs(); ++s)
    for (int end = 0; end < 2; ++end) {
      const int v = m.fnode_vertex[m.fseg_node[2 * s + end]];
      EXPECT_GE(m.vx[v], -kOn);
      EXPECT_LE(m.vx[v], 2.0 + kOn);
    }
  EXPECT_NEAR(covered_length(m, 0), 1.0, 1e-9);  // only [0, 1] of [-1, 1] is inside
  // After clipping it touches the left side at one end: as in FractureTouchingTheBoundaryAtOneEnd.
  const std::set<int> on = vertices_on(m, {0.0, 1.0, 1.0, 1.0});
  EXPECT_EQ(m.n_split(), static_cast<int>(on.size()) - 1);
  check_invariants(m, {f});
}

TEST(TopologyGeometry, FractureWhollyOutsideThrowsNamingIt) {
  const Scene s = parse_scene(box_scene(fracture_toml({3.0, 0.5, 4.0, 1.5})), "outside.toml");
  try {
    build_pslg(s);
    FAIL() << "a fracture wholly outside the domain was accepted";
  } catch (const Error& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("outside.toml"));
    EXPECT_THAT(std::string(e.what()), HasSubstr("fracture[0]"));
    EXPECT_THAT(std::string(e.what()), HasSubstr("outside"));
  }
}

TEST(TopologyGeometry, FracturePathMakesPathJointsWithoutSplitting) {
  const Seg p{0.0, 1.0, 2.0, 1.0};
  const Built b = build(box_scene(fracture_toml(p, "fracture_path")));
  const Model& m = b.model;
  const std::set<int> on = vertices_on(m, p);
  ASSERT_GE(on.size(), 9u);
  EXPECT_EQ(m.n_split(), 0);
  EXPECT_EQ(m.n_fsegs(), 0);
  // Every mesh edge along the path is a Path joint (its end vertices are both on the line).
  EXPECT_EQ(count_kind(m, JointKind::Path), static_cast<int>(on.size()) - 1);
  for (int j = 0; j < m.n_joints(); ++j) {
    if (static_cast<JointKind>(m.joint_kind[j]) != JointKind::Path) continue;
    EXPECT_EQ(m.joint_fracture[j], 0);
    const int e = m.joint_tri[2 * j], k = m.joint_edge[2 * j];
    const int a = m.tri_vertex[3 * e + k], c = m.tri_vertex[3 * e + (k + 1) % 3];
    EXPECT_TRUE(on.count(a) && on.count(c)) << "joint " << j;
  }
  check_invariants(m, {});
}

TEST(TopologySplit, OpenCrossingSharesOneNodeUnlessAFractureMeetingThereFollowsTheRule) {
  const Seg f0{0.5, 0.5, 1.5, 1.5}, f1{0.5, 1.5, 1.5, 0.5};
  const std::string open = "intersection = \"open\"\n";
  for (int n_open : {1, 2}) {
    const Model m = build(box_scene(fracture_toml(f0) + open + fracture_toml(f1) + (n_open == 2 ? open : ""))).model;
    int nodes_at = 0, ends = 0;
    for (int c = 0; c < m.n_fnodes(); ++c)
      if (is_vertex_at(m, m.fnode_vertex[c], 1.0, 1.0)) {
        ++nodes_at;
        ends += m.fnode_seg_begin[c + 1] - m.fnode_seg_begin[c];
      }
    EXPECT_EQ(ends, 4);
    EXPECT_EQ(m.n_junctions(), 1);
    // Both open: one shared node, no listed junction. One open: the rule applies (4 branch nodes).
    EXPECT_EQ(nodes_at, n_open == 2 ? 1 : 4) << n_open;
    EXPECT_EQ(m.n_rule_junctions(), n_open == 2 ? 0 : 1) << n_open;
  }
  EXPECT_THROW(build(box_scene(fracture_toml(f0) + "intersection = \"sealed\"\n")), Error);
}

TEST(TopologyGeometry, TinyAngleCrossingMeshes) {
  // Two 1.2 m fractures through (1, 1) at +-0.5 degrees: a 1 degree crossing.
  const double h = 0.5 * M_PI / 180, r = 0.6;
  const Seg f0{1 - r * std::cos(h), 1 - r * std::sin(h), 1 + r * std::cos(h), 1 + r * std::sin(h)};
  const Seg f1{1 - r * std::cos(h), 1 + r * std::sin(h), 1 + r * std::cos(h), 1 - r * std::sin(h)};
  Built b;
  ASSERT_NO_THROW(b = build(box_scene(fracture_toml(f0) + fracture_toml(f1))));
  const Model& m = b.model;
  EXPECT_EQ(m.n_junctions(), 1);
  EXPECT_NEAR(covered_length(m, 0), 2 * r, 1e-6);
  EXPECT_NEAR(covered_length(m, 1), 2 * r, 1e-6);
  check_invariants(m, {f0, f1});
}

TEST(TopologyGeometry, ThreeFracturesThroughOnePoint) {
  std::vector<Seg> f;
  for (int i = 0; i < 3; ++i) {
    const double a = i * M_PI / 3 + 0.1;
    f.push_back({1 - 0.6 * std::cos(a), 1 - 0.6 * std::sin(a), 1 + 0.6 * std::cos(a), 1 + 0.6 * std::sin(a)});
  }
  Built b;
  ASSERT_NO_THROW(b = build(box_scene(fracture_toml(f[0]) + fracture_toml(f[1]) + fracture_toml(f[2]))));
  const Model& m = b.model;
  EXPECT_EQ(m.n_junctions(), 1);
  int centre = -1;
  for (int c = 0; c < m.n_fnodes(); ++c)
    if (is_vertex_at(m, m.fnode_vertex[c], 1.0, 1.0)) centre = c;
  ASSERT_GE(centre, 0);
  int ends = 0;  // over the junction's branch nodes
  for (int c = 0; c < m.n_fnodes(); ++c)
    if (m.fnode_vertex[c] == m.fnode_vertex[centre]) ends += m.fnode_seg_begin[c + 1] - m.fnode_seg_begin[c];
  EXPECT_EQ(ends, 6);
  EXPECT_EQ(m.fjunc_begin.back(), 6);
  // Six wedges meet at the centre: 6 pore nodes there.
  int pores = 0;
  for (int k = 0; k < m.n_pore(); ++k) pores += m.pore_vertex[k] == m.fnode_vertex[centre];
  EXPECT_EQ(pores, 6);
  check_invariants(m, f);
}

TEST(TopologyGeometry, RefineBoxMeshesItsAreaAtItsOwnSize) {
  const Built b = build(box_scene("", 0.25) + "[[mesh.refine]]\nbox = [0.5, 0.8, 1.5, 1.2]\nsize = 0.04\n");
  const Model& m = b.model;
  auto mean_edge = [&](bool inside) {
    double sum = 0;
    int n = 0;
    for (int e = 0; e < m.n_triangles(); ++e) {
      double cx = 0, cy = 0;
      for (int c = 0; c < 3; ++c) cx += m.vx[m.tri_vertex[3 * e + c]] / 3, cy += m.vy[m.tri_vertex[3 * e + c]] / 3;
      const bool in = cx > 0.55 && cx < 1.45 && cy > 0.85 && cy < 1.15;
      const bool out = cy < 0.25 || cy > 1.75;  // beyond the grading band of 2 mesh sizes
      if (inside ? !in : !out) continue;
      for (int c = 0; c < 3; ++c) {
        const int a = m.tri_vertex[3 * e + c], d = m.tri_vertex[3 * e + (c + 1) % 3];
        sum += std::hypot(m.vx[d] - m.vx[a], m.vy[d] - m.vy[a]);
        ++n;
      }
    }
    return sum / n;
  };
  EXPECT_NEAR(mean_edge(true), 0.04, 0.015);
  EXPECT_GT(mean_edge(false), 0.2);
  const double est = estimate_triangles(b.pslg, 0.25, 0.25);
  EXPECT_GT(m.n_triangles(), 0.7 * est);  // the estimate counts the box and its band
  EXPECT_LT(m.n_triangles(), 1.4 * est);
}

TEST(TopologyGeometry, JitterMovesOnlyInteriorVerticesAndKeepsTheTopology) {
  const std::string frac = fracture_toml({0.5, 0.7, 1.5, 1.3});
  const Built a = build(box_scene(frac, 0.1));
  std::string jit = box_scene(frac, 0.1);
  jit.insert(jit.find("size = ") , "jitter = 0.25\n");
  const Built j = build(jit), j2 = build(jit);
  ASSERT_EQ(a.mesh.tri, j.mesh.tri);  // same gmsh mesh, same connectivity
  ASSERT_EQ(j.mesh.x, j2.mesh.x);     // fixed seed: the same scene gives the same mesh
  std::set<std::int32_t> fixed;
  for (const auto& kv : a.mesh.labels) fixed.insert(kv.first.first), fixed.insert(kv.first.second);
  std::vector<double> hmin(a.mesh.x.size(), 1e9);
  for (std::size_t t = 0; t < a.mesh.tri.size(); t += 3)
    for (int k = 0; k < 3; ++k) {
      const int p = a.mesh.tri[t + k], q = a.mesh.tri[t + (k + 1) % 3];
      const double l = std::hypot(a.mesh.x[q] - a.mesh.x[p], a.mesh.y[q] - a.mesh.y[p]);
      hmin[p] = std::min(hmin[p], l), hmin[q] = std::min(hmin[q], l);
    }
  int moved = 0, interior = 0;
  for (std::size_t v = 0; v < a.mesh.x.size(); ++v) {
    const double d = std::hypot(j.mesh.x[v] - a.mesh.x[v], j.mesh.y[v] - a.mesh.y[v]);
    if (fixed.count(static_cast<std::int32_t>(v))) {
      EXPECT_EQ(d, 0) << "vertex " << v << " on the boundary or the fracture moved";
      continue;
    }
    ++interior;
    EXPECT_LE(d, 0.25 * hmin[v] * (1 + 1e-12)) << "vertex " << v;
    if (d > 0.02 * hmin[v]) ++moved;
  }
  EXPECT_GT(moved, 0.8 * interior);
  for (std::size_t t = 0; t < j.mesh.tri.size(); t += 3) {
    const auto& x = j.mesh.x;
    const auto& y = j.mesh.y;
    const int p = j.mesh.tri[t], q = j.mesh.tri[t + 1], r = j.mesh.tri[t + 2];
    EXPECT_GT((x[q] - x[p]) * (y[r] - y[p]) - (x[r] - x[p]) * (y[q] - y[p]), 0) << "triangle " << t / 3;
  }
}

TEST(TopologyGeometry, MeshAlgorithmAndJitterAreChecked) {
  auto error_of = [](const std::string& toml) {
    try {
      parse_scene(toml, "topology.toml");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  std::string bad = box_scene("", 0.1);
  bad.insert(bad.find("size = "), "algorithm = \"quad\"\n");
  EXPECT_THAT(error_of(bad), HasSubstr("mesh.algorithm"));
  std::string far = box_scene("", 0.1);
  far.insert(far.find("size = "), "jitter = 0.5\n");
  EXPECT_THAT(error_of(far), HasSubstr("mesh.jitter"));
  std::string del = box_scene("", 0.1);
  del.insert(del.find("size = "), "algorithm = \"delaunay\"\n");
  EXPECT_EQ(build(del).scene.mesh_algorithm, 5);
  EXPECT_EQ(build(box_scene("", 0.1)).scene.mesh_algorithm, 6);  // the default: Frontal-Delaunay
}

TEST(TopologyGeometry, GrowthAnywhereMeshesWithMeshAdaptUnlessTheSceneSaysOtherwise) {
  const std::string grow =
      "[domain]\nrectangle = [0.0, 0.0, 2.0, 2.0]\n[mesh]\nsize = 0.25\n[physics]\nfracture_flow = true\n"
      "mechanics = true\nfracturing = true\n[mechanics]\ngrowth = \"anywhere\"\n" + fracture_toml({0.5, 1.0, 1.5, 1.0}) +
      "[[injection]]\nat = [1.0, 1.5]\nrate = 1e-4\n";
  std::string adapt = grow, frontal = grow;
  adapt.insert(adapt.find("size = "), "algorithm = \"meshadapt\"\n");
  frontal.insert(frontal.find("size = "), "algorithm = \"frontal-delaunay\"\n");
  const Built d = build(grow), a = build(adapt), f = build(frontal);
  EXPECT_EQ(d.scene.mesh_algorithm, 1);
  EXPECT_EQ(f.scene.mesh_algorithm, 6);
  EXPECT_EQ(d.mesh.tri, a.mesh.tri);  // the default is MeshAdapt's very mesh
  EXPECT_EQ(d.mesh.x, a.mesh.x);
  EXPECT_NE(d.mesh.x, f.mesh.x);      // and not Frontal-Delaunay's
}

TEST(TopologyGeometry, GrowthAnywhereMakesEveryRockJointAGrowthSegmentWithTheRocksStrength) {
  const std::string scene =
      "[domain]\nrectangle = [0.0, 0.0, 2.0, 2.0]\n[mesh]\nsize = 0.25\n[physics]\nfracture_flow = true\n"
      "mechanics = true\nfracturing = true\n[rock]\ntensile_strength = 2e6\n[mechanics]\ngrowth = \"anywhere\"\n"
      "growth_aperture = 2e-6\n" + fracture_toml({0.5, 1.0, 1.5, 1.0}) + fracture_toml({0.2, 0.2, 1.8, 0.2}, "fracture_path") +
      "[[injection]]\nat = [1.0, 1.5]\nrate = 1e-4\n";
  const Built b = build(scene);
  const Model& m = b.model;
  const int nfrac = count_kind(m, JointKind::Fracture), npath = count_kind(m, JointKind::Path);
  EXPECT_GT(nfrac, 0);
  EXPECT_EQ(nfrac + npath, m.n_joints());  // no intact joint is left out of the network
  ASSERT_EQ(m.path_tensile.size(), 2u);    // the declared path, then the rock's
  EXPECT_EQ(m.path_tensile[1], 2e6);
  ASSERT_EQ(m.frac_aperture.size(), 3u);   // the fracture, the path's row, the rock's row
  EXPECT_EQ(m.frac_aperture[2], 2e-6);
  EXPECT_EQ(m.n_fsegs(), m.n_joints());
  int declared = 0;
  for (int g = 0; g < m.n_fsegs(); ++g) declared += m.fseg_fracture[g] == 1;
  EXPECT_GE(declared, 6);  // the declared path keeps its own row
  // Where the grown network meets the fracture, the fracture's harmonic rule makes branch nodes.
  EXPECT_GT(m.n_rule_junctions(), 0);
  EXPECT_NO_THROW(hfdem::validate_model(m, "growth"));
}

TEST(TopologyGeometry, GrowthAnywhereInjectsIntoTheStarterFractureNotARockBranch) {
  // An injection on a [[fracture]] vertex where rock branches also meet goes into the fracture's own node.
  const std::string scene =
      "[domain]\nrectangle = [-3.0, -2.0, 3.0, 2.0]\n[mesh]\nsize = 0.25\nfracture_size = 0.05\n[physics]\n"
      "fracture_flow = true\nmechanics = true\nfracturing = true\n[mechanics]\ngrowth = \"anywhere\"\n" +
      fracture_toml({-0.25, 0.0, 0.25, 0.0}) + "[[injection]]\nat = [0.0, 0.0]\nrate = 1e-4\n";
  const Model m = build(scene).model;
  ASSERT_EQ(m.inj_node.size(), 1u);
  const std::int32_t c = m.inj_node[0];
  EXPECT_GT(m.fnode_seg_begin[c + 1] - m.fnode_seg_begin[c], 0);
  for (std::int32_t k = m.fnode_seg_begin[c]; k < m.fnode_seg_begin[c + 1]; ++k)
    EXPECT_EQ(m.joint_kind[m.fseg_joint[m.fnode_seg[k]]], static_cast<std::int8_t>(JointKind::Fracture));
}

namespace {
/// A 2 x 2 m mechanics box with `zones` ([[rock_zone]] entries) and mesh size 0.2.
std::string zone_scene(const std::string& zones, const std::string& physics = "mechanics = true\n") {
  return "[domain]\nrectangle = [0.0, 0.0, 2.0, 2.0]\n[mesh]\nsize = 0.2\n[physics]\n" + physics +
         "[rock]\nyoung_modulus = 1e9\ntensile_strength = 2e6\n" + zones;
}
}  // namespace

TEST(TopologyGeometry, RockZoneSidesAreMeshEdgesAndEachTriangleTakesTheZoneOfItsCentroid) {
  // A layer y in [0.7, 1.3] across the domain (its box reaches past the sides) and a square inside it
  // of a second rock: no triangle straddles a side, later zones win, unset keys are the [rock]'s.
  const Built b = build(zone_scene("[[rock_zone]]\nbox = [-1.0, 0.7, 3.0, 1.3]\nyoung_modulus = 1e11\n"
                                   "[[rock_zone]]\nbox = [0.8, 0.8, 1.2, 1.2]\ndensity = 2000.0\ntensile_strength = 1e6\n"));
  const Model& m = b.model;
  ASSERT_EQ(m.n_zones(), 2);
  EXPECT_EQ(m.zone_young[0], 1e11);
  EXPECT_EQ(m.zone_young[1], 1e9);   // the [rock]'s
  EXPECT_EQ(m.zone_density[1], 2000.0);
  EXPECT_EQ(m.zone_tensile[0], 2e6);
  EXPECT_EQ(m.zone_tensile[1], 1e6);
  ASSERT_EQ(static_cast<int>(m.tri_zone.size()), m.n_triangles());
  int count[3] = {0, 0, 0};
  for (int e = 0; e < m.n_triangles(); ++e) {
    double lo = 1e9, hi = -1e9, cx = 0, cy = 0, xl = 1e9, xh = -1e9;
    for (int k = 0; k < 3; ++k) {
      const double x = m.vx[m.tri_vertex[3 * e + k]], y = m.vy[m.tri_vertex[3 * e + k]];
      lo = std::fmin(lo, y), hi = std::fmax(hi, y), xl = std::fmin(xl, x), xh = std::fmax(xh, x);
      cx += x / 3, cy += y / 3;
    }
    for (double side : {0.7, 1.3}) EXPECT_FALSE(lo < side - kOn && hi > side + kOn) << "triangle " << e << " straddles y = " << side;
    const bool in_square = cx > 0.8 && cx < 1.2 && cy > 0.8 && cy < 1.2;
    if (in_square) {  // the square's sides too are edges of the mesh
      EXPECT_GE(xl, 0.8 - kOn);
      EXPECT_LE(xh, 1.2 + kOn);
    }
    const int want = in_square ? 2 : (cy > 0.7 && cy < 1.3 ? 1 : 0);
    EXPECT_EQ(m.tri_zone[e], want) << "triangle " << e;
    ++count[m.tri_zone[e]];
  }
  EXPECT_GT(count[0], 0);
  EXPECT_GT(count[1], 0);
  EXPECT_GT(count[2], 0);
  // the sides are rock joints, not fractures: no fracture segments, no split pore nodes
  EXPECT_EQ(m.n_fsegs(), 0);
  EXPECT_EQ(count_kind(m, JointKind::Intact), m.n_joints());
  EXPECT_NO_THROW(hfdem::validate_model(m, "zones"));
}

TEST(TopologyGeometry, RockZoneErrorsNameTheEntryAndKey) {
  auto message = [](const std::string& toml) {
    try {
      build(toml);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(message(zone_scene("[[rock_zone]]\nbox = [1.0, 0.0, 0.5, 2.0]\n")),
              HasSubstr("rock_zone[0].box: must be [x0, y0, x1, y1]"));
  EXPECT_THAT(message(zone_scene("[[rock_zone]]\nyoung_modulus = 1e9\n")), HasSubstr("rock_zone[0].box: is required"));
  EXPECT_THAT(message(zone_scene("[[rock_zone]]\nbox = [0.0, 0.0, 2.0, 1.0]\nyoung = 1e9\n")),
              HasSubstr("rock_zone[0].young: unknown key"));
  EXPECT_THAT(message(zone_scene("[[rock_zone]]\nbox = [5.0, 5.0, 6.0, 6.0]\n")),
              HasSubstr("rock_zone[0].box: holds no triangle"));
  EXPECT_THAT(message(zone_scene("[[rock_zone]]\nbox = [0.0, 0.0, 2.0, 1.0]\n", "fracture_flow = true\n")),
              HasSubstr("rock_zone[0].box: a rock zone sets the solid's or the pores' rock"));
  EXPECT_THAT(message(zone_scene("[[rock_zone]]\nbox = [0.0, 0.0, 2.0, 1.0]\nporosity = 1.5\n", "pore_flow = true\n")),
              HasSubstr("rock_zone[0].porosity: must be in (0, 1]"));
  EXPECT_EQ(message(zone_scene("[[rock_zone]]\nbox = [0.0, 0.0, 2.0, 1.0]\npermeability = 1e-15\n",
                               "mechanics = true\npore_flow = true\n")), "no error");
}
