// Hard DFN geometry that must mesh, not fail: overlaps, near misses, pencils of fractures, the boundary.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "error.hpp"
#include "geometry.hpp"
#include "meshing.hpp"
#include "scene.hpp"
#include "topology.hpp"

using namespace hfdem;
using namespace hfdem::mesher;

namespace {
struct Built {
  Pslg g;
  Model m;
};
Built build(const std::string& fractures, double size = 0.2) {
  const std::string text = "[domain]\nrectangle = [0.0, 0.0, 2.0, 2.0]\n[mesh]\nsize = " + std::to_string(size) +
                           "\n[physics]\npore_flow = true\nfracture_flow = true\n" + fractures;
  const Scene s = parse_scene(text, "hard.toml");
  Built b;
  b.g = build_pslg(s);
  b.m = build_model(s, mesh_pslg(b.g, s.mesh_size, s.fracture_size));
  return b;
}
double total_length(const Model& m, int fracture) {
  double L = 0;
  for (int g = 0; g < m.n_fsegs(); ++g) {
    if (fracture >= 0 && m.fseg_fracture[g] != fracture) continue;
    const int a = m.fnode_vertex[m.fseg_node[2 * g]], b = m.fnode_vertex[m.fseg_node[2 * g + 1]];
    L += std::hypot(m.vx[b] - m.vx[a], m.vy[b] - m.vy[a]);
  }
  return L;
}
bool warned(const Pslg& g, const std::string& what) {
  for (const auto& w : g.warnings)
    if (w.find(what) != std::string::npos) return true;
  return false;
}
/// Most segment ends at one vertex (a junction's branch nodes share their vertex).
int max_degree(const Model& m) {
  std::vector<int> ends(static_cast<std::size_t>(m.n_vertices()), 0);
  for (int c = 0; c < m.n_fnodes(); ++c) ends[m.fnode_vertex[c]] += m.fnode_seg_begin[c + 1] - m.fnode_seg_begin[c];
  return *std::max_element(ends.begin(), ends.end());
}
}  // namespace

TEST(HardGeometry, CollinearOverlappingFracturesAreMerged) {
  const Built b = build("[[fracture]]\nfrom = [0.2, 1.0]\nto = [1.2, 1.0]\n[[fracture]]\nfrom = [0.8, 1.0]\nto = [1.8, 1.0]\n");
  EXPECT_TRUE(warned(b.g, "overlaps fracture[0]; merged"));
  EXPECT_NEAR(total_length(b.m, -1), 1.6, 1e-9);  // the union, each piece once
  EXPECT_EQ(b.m.n_junctions(), 0);
  EXPECT_LE(max_degree(b.m), 2);
}

TEST(HardGeometry, EndWithinAHairOfAnotherFractureIsSnappedIntoAJunction) {
  const Built b = build("[[fracture]]\nfrom = [0.2, 1.0]\nto = [1.8, 1.0]\n[[fracture]]\nfrom = [1.0, 0.3]\nto = [1.0, 0.9999999]\n");
  EXPECT_TRUE(warned(b.g, "snapped onto fracture[0] by"));
  EXPECT_EQ(b.m.n_junctions(), 1);
  EXPECT_EQ(max_degree(b.m), 3);
  EXPECT_NEAR(total_length(b.m, 1), 0.7, 1e-6);
}

TEST(HardGeometry, EndWithinAHairOfTheBoundaryIsSnappedOntoIt) {
  const Built b = build("[[fracture]]\nfrom = [0.0000001, 1.0]\nto = [1.0, 1.0]\n");
  EXPECT_TRUE(warned(b.g, "snapped onto boundary left"));
  // The fracture reaches the boundary: its end vertex splits too (every vertex on it splits but the tip).
  int on = 0;
  for (int v = 0; v < b.m.n_vertices(); ++v)
    if (std::fabs(b.m.vy[v] - 1.0) < 1e-9 && b.m.vx[v] <= 1.0 + 1e-9) ++on;
  EXPECT_EQ(b.m.n_split(), on - 1);
}

TEST(HardGeometry, FractureOnTheBoundaryIsDroppedWithAWarning) {
  const Built b = build("[[fracture]]\nfrom = [0.0, 0.0]\nto = [2.0, 0.0]\n[[fracture]]\nfrom = [0.5, 1.0]\nto = [1.5, 1.0]\n");
  EXPECT_TRUE(warned(b.g, "fracture[0]: piece on the domain boundary dropped"));
  EXPECT_EQ(total_length(b.m, 0), 0.0);
  EXPECT_NEAR(total_length(b.m, 1), 1.0, 1e-9);
}

TEST(HardGeometry, EightFracturesThroughOnePointMakeOneJunction) {
  std::string f;
  for (int i = 0; i < 8; ++i) {
    const double a = M_PI * i / 8;
    f += "[[fracture]]\nfrom = [" + std::to_string(1 - 0.8 * std::cos(a)) + ", " + std::to_string(1 - 0.8 * std::sin(a)) +
         "]\nto = [" + std::to_string(1 + 0.8 * std::cos(a)) + ", " + std::to_string(1 + 0.8 * std::sin(a)) + "]\n";
  }
  const Built b = build(f, 0.15);
  EXPECT_EQ(b.m.n_junctions(), 1);
  EXPECT_EQ(max_degree(b.m), 16);
  // Each sector between two fractures has its own pore node at the centre: 16 of them.
  int centre = 0;
  for (int k = 0; k < b.m.n_pore(); ++k) {
    const int v = b.m.pore_vertex[k];
    if (std::hypot(b.m.vx[v] - 1, b.m.vy[v] - 1) < 1e-6) ++centre;
  }
  EXPECT_EQ(centre, 16);
}

// Random networks: near misses, tiny angles and ends on other fractures come by chance. Every seed meshes
// into a valid model whose fracture length is the sampled length clipped to the domain.
TEST(HardGeometry, RandomNetworksMeshForEverySeed) {
  for (int seed = 1; seed <= 6; ++seed) {
    const std::string set = "[[fracture_set]]\nrandom = { seed = " + std::to_string(seed) +
                            ", count = 80, length_distribution = \"power-law\", length_min = 0.2, length_max = 1.5,"
                            " length_exponent = 2.0, orientation = 20, orientation_kappa = 1 }\n";
    Built b;
    ASSERT_NO_THROW(b = build(set, 0.1)) << "seed " << seed;
    EXPECT_NO_THROW(validate_model(b.m, "random")) << "seed " << seed;
    EXPECT_GT(b.m.n_junctions(), 0) << "seed " << seed;
    const Scene s = parse_scene("[domain]\nrectangle = [0.0, 0.0, 2.0, 2.0]\n[mesh]\nsize = 0.1\n"
                                "[physics]\npore_flow = true\nfracture_flow = true\n" + set, "hard.toml");
    double clipped = 0;  // sampled length inside the 2 x 2 box (Liang–Barsky)
    for (const auto& f : s.fractures) {
      double t0 = 0, t1 = 1;
      const double dx = f.to.x - f.from.x, dy = f.to.y - f.from.y;
      const double p[4] = {-dx, dx, -dy, dy}, q[4] = {f.from.x, 2 - f.from.x, f.from.y, 2 - f.from.y};
      for (int k = 0; k < 4; ++k) {
        if (p[k] == 0) continue;
        const double r = q[k] / p[k];
        if (p[k] < 0) t0 = std::fmax(t0, r);
        else t1 = std::fmin(t1, r);
      }
      if (t1 > t0) clipped += (t1 - t0) * std::hypot(dx, dy);
    }
    // Overlaps merge and pieces on the boundary drop: never more, and here within 5 % of the sampled.
    const double meshed = total_length(b.m, -1);
    EXPECT_LE(meshed, clipped * (1 + 1e-9)) << "seed " << seed;
    EXPECT_GE(meshed, 0.95 * clipped) << "seed " << seed;
  }
}
