// hfdem-post fractures: the hydraulic fracture (breadth-first from the injection node over broken or
// pre-existing segments), its wings along the principal axis, half-length, aperture and pressure at the
// injection node and the broken joint length, on results written by the solver's ResultsWriter for
// structured models (real topology builder) with a straight line of fracture segments and hand-set
// damage, aperture and fracture_pressure; then the CLI's CSV and error lines.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkNew.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "error.hpp"
#include "fractures.hpp"
#include "grid_model.hpp"
#include "meshing.hpp"
#include "results.hpp"
#include "results_io.hpp"
#include "scene.hpp"
#include "schema.hpp"
#include "temp_dir.hpp"
#include "topology.hpp"
#include "vtk_series.hpp"

using namespace hfdem;
using namespace hfdem::post;

namespace {

constexpr double kH = 0.25;  // grid spacing [m]

using Mark = test::GridMark;

/// The structured grid (tests/solver/grid_model.hpp) with `marks`, the injection at the fracture node at
/// (xi, yi). The scenes switch on fracture_flow and fracturing, so path joints carry segments.
Model grid(const std::string& toml, int nx, int ny, const std::vector<Mark>& marks, double xi, double yi) {
  Model m = test::grid_model(toml, nx, ny, marks);
  for (int c = 0; c < m.n_fnodes(); ++c)
    if (std::hypot(m.vx[m.fnode_vertex[c]] - xi, m.vy[m.fnode_vertex[c]] - yi) < 1e-9) m.inj_node = {c};
  m.inj_rate = {1e-3};
  EXPECT_EQ(m.inj_node.size(), 1u);
  return m;
}

int segment_on(const Model& m, int j) {
  for (int s = 0; s < m.n_fsegs(); ++s)
    if (m.fseg_joint[s] == j) return s;
  return -1;
}

/// One output's hand-set fields: damage per joint, aperture per segment, fracture_pressure per node.
struct Output {
  double time;
  std::vector<double> damage, aperture, pressure;
};

/// Writes the model and its results (mechanics-shaped: zero displacements) through the solver's writer;
/// `drop` names fields left out.
struct ResultsFile {
  std::string dir, path;
  ResultsFile(const Model& m, const std::vector<Output>& outs, const std::vector<std::string>& drop = {})
      : dir(test::temp_dir()), path(dir + "/results.h5") {
    write_model(dir + "/model.h5", m);
    ResultsWriter w(path, dir + "/model.h5");
    for (std::size_t i = 0; i < outs.size(); ++i) {
      std::map<std::string, std::vector<double>> f;
      f[schema::kDisplacementX].assign(3 * static_cast<std::size_t>(m.n_triangles()), 0.0);
      f[schema::kDisplacementY].assign(3 * static_cast<std::size_t>(m.n_triangles()), 0.0);
      f[schema::kDamage] = outs[i].damage;
      f[kApertureField] = outs[i].aperture;
      f[schema::kFracturePressure] = outs[i].pressure;
      for (const std::string& d : drop) f.erase(d);
      w.write_output(outs[i].time, static_cast<long long>(i), outs[i].time + 1, f);
    }
    w.finish({}, {{"status", "completed"}});
  }
  ~ResultsFile() {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
};

// ---- A horizontal line y = 0.5 across a 2 x 1 m box --------------------------------------------
// Edges k = 0..7 from x = 0.25k to 0.25(k+1): 0..5 a fracture path, 6..7 a pre-existing conductive
// fracture (joint kind 1, reaching the right side). The injection is at x = 0.75 (between edges 2, 3).
const char* kLineScene = R"([domain]
rectangle = [0.0, 0.0, 2.0, 1.0]
[mesh]
size = 0.25
[physics]
fracture_flow = true
mechanics = true
fracturing = true
[[fracture]]
from = [1.5, 0.5]
to = [2.0, 0.5]
flow = "conductive"
aperture = 1.0e-4
[[fracture_path]]
from = [0.0, 0.5]
to = [1.5, 0.5]
)";

struct Line {
  Model m;
  int edge_joint[8], edge_seg[8];
  int diagonal;  // an intact rock joint off the line: (0.5, 0) - (0.25, 0.25)
  Line() {
    std::vector<Mark> marks;
    for (int k = 0; k < 8; ++k)
      marks.push_back({k, 2, k + 1, 2, k < 6 ? mesher::Owner::Path : mesher::Owner::Fracture, 0});
    m = grid(kLineScene, 8, 4, marks, 0.75, 0.5);
    for (int k = 0; k < 8; ++k) {
      edge_joint[k] = test::joint_at(m, kH * k, 0.5, kH * (k + 1), 0.5);
      edge_seg[k] = segment_on(m, edge_joint[k]);
    }
    diagonal = test::joint_at(m, 0.5, 0.0, 0.25, 0.25);
    for (int k = 0; k < 8; ++k)
      if (edge_joint[k] < 0 || edge_seg[k] < 0) throw std::runtime_error("line model: edge " + std::to_string(k) + " missing");
    if (diagonal < 0) throw std::runtime_error("line model: no diagonal joint");
  }
  /// Output i: the listed line edges broken (others on the path intact, pre-existing ones damage 1),
  /// partial damage on `partial`; aperture of edge k = 1e-5 (k+1)(i+1); pressure of node c = 1e6 + 100c + 1e5 i.
  Output output(int i, const std::vector<int>& broken, const std::vector<int>& partial = {},
                const std::vector<int>& rock = {}) const {
    Output o{static_cast<double>(i), std::vector<double>(m.n_joints(), 0.0), std::vector<double>(m.n_fsegs(), 0.0),
             {}};
    for (int j = 0; j < m.n_joints(); ++j)
      if (m.joint_kind[j] == static_cast<std::int8_t>(JointKind::Fracture)) o.damage[j] = 1;
    for (const int k : broken) o.damage[edge_joint[k]] = 1;
    for (const int k : partial) o.damage[edge_joint[k]] = 0.99;
    for (const int j : rock) o.damage[j] = 1.5;  // >= 1 is broken
    for (int k = 0; k < 8; ++k) o.aperture[edge_seg[k]] = 1e-5 * (k + 1) * (i + 1);
    for (int c = 0; c < m.n_fnodes(); ++c) o.pressure.push_back(1e6 + 100.0 * c + 1e5 * i);
    return o;
  }
  double aperture(int i, int k) const { return 1e-5 * (k + 1) * (i + 1); }
  double pressure(int i) const { return 1e6 + 100.0 * m.inj_node[0] + 1e5 * i; }
  /// The four outputs the tests read (see LineOutputs).
  std::vector<Output> outputs() const {
    return {output(0, {}, {2}),                    // nothing broken at the injection (edge 2 at 0.99)
            output(1, {1, 2, 3, 4}),               // symmetric: x 0.25 .. 1.25
            output(2, {0, 2, 3, 4}, {1}, {diagonal}),  // asymmetric; edge 0 and the diagonal apart
            output(3, {3, 4, 5})};                 // right only, on into the pre-existing fracture
  }
};

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(PostFractures, LineModelHasPathAndFractureSegmentsOnTheLine) {
  const Line l;
  for (int k = 0; k < 8; ++k) {
    ASSERT_GE(l.edge_joint[k], 0) << k;
    ASSERT_GE(l.edge_seg[k], 0) << k;
    EXPECT_EQ(l.m.joint_kind[l.edge_joint[k]], k < 6 ? 2 : 1) << k;
  }
  ASSERT_GE(l.diagonal, 0);
  EXPECT_EQ(l.m.joint_kind[l.diagonal], 0);
  EXPECT_EQ(l.m.n_fsegs(), 8);
  EXPECT_EQ(l.m.n_fnodes(), 9);
  const int v = l.m.fnode_vertex[l.m.inj_node[0]];
  EXPECT_DOUBLE_EQ(l.m.vx[v], 0.75);
  EXPECT_DOUBLE_EQ(l.m.vy[v], 0.5);
}

TEST(PostFractures, LineOutputs) {
  const Line l;
  const ResultsFile f(l.m, l.outputs());
  const std::vector<FractureRow> rows = fracture_rows(open_results(f.path));
  ASSERT_EQ(rows.size(), 4u);
  const double d = std::sqrt(2.0) * kH;  // the diagonal joint's length

  // 0: the injection node's segments are intact (one at damage 0.99): no hydraulic fracture. The
  // pre-existing fracture is damage 1 but not broken length; the aperture is of both (closed) segments.
  EXPECT_EQ(rows[0].time, 0.0);
  EXPECT_EQ(rows[0].wing_a, 0.0);
  EXPECT_EQ(rows[0].wing_b, 0.0);
  EXPECT_EQ(rows[0].hf_half_length, 0.0);
  EXPECT_EQ(rows[0].broken_length, 0.0);
  EXPECT_NEAR(rows[0].injection_aperture, 0.5 * (l.aperture(0, 2) + l.aperture(0, 3)), 1e-18);
  EXPECT_EQ(rows[0].injection_pressure, l.pressure(0));
  EXPECT_TRUE(std::isnan(rows[0].max_aperture));  // no hydraulic fracture

  // 1: edges 1-4 broken: x = 0.25 .. 1.25 around 0.75.
  EXPECT_NEAR(rows[1].wing_a, 0.5, 1e-12);
  EXPECT_NEAR(rows[1].wing_b, 0.5, 1e-12);
  EXPECT_NEAR(rows[1].hf_half_length, 0.5, 1e-12);
  EXPECT_NEAR(rows[1].broken_length, 4 * kH, 1e-12);
  EXPECT_NEAR(rows[1].injection_aperture, 0.5 * (l.aperture(1, 2) + l.aperture(1, 3)), 1e-18);
  EXPECT_EQ(rows[1].injection_pressure, l.pressure(1));

  // 2: edges 2-4 broken (x = 0.5 .. 1.25): wing_a (+x) 0.5, wing_b 0.25. Edge 0 and the diagonal rock
  // joint are broken but not connected (edge 1 at 0.99): in broken_length, not in the wings.
  EXPECT_NEAR(rows[2].wing_a, 0.5, 1e-12);
  EXPECT_NEAR(rows[2].wing_b, 0.25, 1e-12);
  EXPECT_NEAR(rows[2].hf_half_length, 0.375, 1e-12);
  EXPECT_NEAR(rows[2].broken_length, 4 * kH + d, 1e-12);
  EXPECT_NEAR(rows[2].injection_aperture, 0.5 * (l.aperture(2, 2) + l.aperture(2, 3)), 1e-18);

  // 3: edges 3-5 broken, reaching the pre-existing fracture (edges 6, 7) up to x = 2: one wing of 1.25.
  // Only the open segment at the injection (edge 3) gives the aperture; the fracture is not broken length.
  EXPECT_NEAR(rows[3].wing_a, 1.25, 1e-12);
  EXPECT_EQ(rows[3].wing_b, 0.0);
  EXPECT_NEAR(rows[3].hf_half_length, 0.625, 1e-12);
  EXPECT_NEAR(rows[3].broken_length, 3 * kH, 1e-12);
  EXPECT_NEAR(rows[3].injection_aperture, l.aperture(3, 3), 1e-18);
  double widest = 0;
  for (int k = 3; k < 8; ++k) widest = std::fmax(widest, l.aperture(3, k));
  EXPECT_EQ(rows[3].max_aperture, widest);  // over edges 3-7 only: the hydraulic fracture
  EXPECT_EQ(rows[3].injection_pressure, l.pressure(3));
}

TEST(PostFractures, HydraulicFractureSegmentsAndAxis) {
  const Line l;
  const std::vector<Output> outs = l.outputs();
  const HydraulicFracture none = hydraulic_fracture(l.m, outs[0].damage, l.m.inj_node[0]);
  EXPECT_TRUE(none.segments.empty());
  EXPECT_TRUE(none.nodes.empty());
  const HydraulicFracture hf = hydraulic_fracture(l.m, outs[3].damage, l.m.inj_node[0]);
  std::vector<int> want = {l.edge_seg[3], l.edge_seg[4], l.edge_seg[5], l.edge_seg[6], l.edge_seg[7]};
  EXPECT_EQ(hf.segments, want);  // breadth-first from the injection
  EXPECT_EQ(hf.nodes.size(), 6u);
  EXPECT_EQ(hf.nodes.front(), l.m.inj_node[0]);
  EXPECT_NEAR(hf.axis_x, 1.0, 1e-15);
  EXPECT_NEAR(hf.axis_y, 0.0, 1e-15);
  EXPECT_DOUBLE_EQ(broken_length(l.m, outs[0].damage), 0.0);
}

TEST(PostFractures, VerticalFractureWingAIsUpwards) {
  // A path on x = 0.5 in a 1 x 2 m box; the injection at y = 1.25, broken from y = 0.75 to 1.5.
  const char* scene = R"([domain]
rectangle = [0.0, 0.0, 1.0, 2.0]
[mesh]
size = 0.25
[physics]
fracture_flow = true
mechanics = true
fracturing = true
[[fracture_path]]
from = [0.5, 0.0]
to = [0.5, 2.0]
)";
  std::vector<Mark> marks;
  for (int k = 0; k < 8; ++k) marks.push_back({2, k, 2, k + 1, mesher::Owner::Path, 0});
  const Model m = grid(scene, 4, 8, marks, 0.5, 1.25);
  Output o{0.5, std::vector<double>(m.n_joints(), 0.0), std::vector<double>(m.n_fsegs(), 2e-4),
           std::vector<double>(m.n_fnodes(), 3e6)};
  for (const int k : {3, 4, 5}) o.damage[test::joint_at(m, 0.5, kH * k, 0.5, kH * (k + 1))] = 1;
  const ResultsFile f(m, {o});
  const std::vector<FractureRow> rows = fracture_rows(open_results(f.path));
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_NEAR(rows[0].wing_a, 0.25, 1e-12);
  EXPECT_NEAR(rows[0].wing_b, 0.5, 1e-12);
  EXPECT_NEAR(rows[0].hf_half_length, 0.375, 1e-12);
  EXPECT_NEAR(rows[0].broken_length, 0.75, 1e-12);
  EXPECT_NEAR(rows[0].injection_aperture, 2e-4, 1e-18);
  EXPECT_EQ(rows[0].injection_pressure, 3e6);
  const HydraulicFracture hf = hydraulic_fracture(m, o.damage, m.inj_node[0]);
  EXPECT_NEAR(hf.axis_x, 0.0, 1e-12);
  EXPECT_NEAR(hf.axis_y, 1.0, 1e-12);
}

TEST(PostFractures, NoApertureFieldGivesNaNAndNoPressureFieldToo) {
  const Line l;
  const ResultsFile f(l.m, l.outputs(), {kApertureField});
  const std::vector<FractureRow> rows = fracture_rows(open_results(f.path));
  ASSERT_EQ(rows.size(), 4u);
  for (const FractureRow& r : rows) EXPECT_TRUE(std::isnan(r.injection_aperture));
  EXPECT_NEAR(rows[2].hf_half_length, 0.375, 1e-12);
  EXPECT_EQ(rows[2].injection_pressure, l.pressure(2));
  const ResultsFile g(l.m, l.outputs(), {schema::kFracturePressure});
  EXPECT_TRUE(std::isnan(fracture_rows(open_results(g.path))[1].injection_pressure));
}

TEST(PostFractures, ApertureIsAKnownSegmentFieldAndSamplesOnItsSegment) {
  const Line l;
  const ResultsFile f(l.m, l.outputs());
  const Results r = open_results(f.path);
  ASSERT_TRUE(r.has("aperture"));
  const std::vector<double> a = r.field(1, "aperture");
  ASSERT_EQ(a.size(), static_cast<std::size_t>(l.m.n_fsegs()));
  const Sampler smp(l.m);
  for (int k = 0; k < 8; ++k) EXPECT_EQ(smp.at("aperture", a, kH * (k + 0.3), 0.5), l.aperture(1, k)) << k;
  EXPECT_TRUE(std::isnan(smp.at("aperture", a, 0.3, 0.3)));
}

TEST(PostFractures, VtkCarriesApertureOnTheSegmentCells) {
  const Line l;
  const ResultsFile f(l.m, l.outputs());
  ASSERT_EQ(write_vtk_series(open_results(f.path), f.dir + "/vtk"), 4);
  vtkNew<vtkXMLUnstructuredGridReader> rd;
  rd->SetFileName((f.dir + "/vtk/results_000002.vtu").c_str());
  rd->Update();
  vtkDataArray* a = rd->GetOutput()->GetCellData()->GetArray("aperture");
  ASSERT_NE(a, nullptr);
  const int ne = l.m.n_triangles();
  for (int k = 0; k < 8; ++k) EXPECT_EQ(a->GetComponent(ne + l.edge_seg[k], 0), l.aperture(2, k)) << k;
  EXPECT_TRUE(std::isnan(a->GetComponent(0, 0)));  // a triangle
}

TEST(PostFractures, NoMechanicsOrNoInjectionIsOneLine) {
  const Line l;
  const ResultsFile f(l.m, l.outputs(), {schema::kDamage});
  const std::string e = error_of([&] { fracture_rows(open_results(f.path)); });
  EXPECT_NE(e.find(f.path), std::string::npos) << e;
  EXPECT_NE(e.find("no mechanics"), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  Model m = l.m;
  m.inj_node.clear();
  m.inj_rate.clear();
  const ResultsFile g(m, l.outputs());
  const std::string n = error_of([&] { fracture_rows(open_results(g.path)); });
  EXPECT_NE(n.find("no [[injection]]"), std::string::npos) << n;
  EXPECT_EQ(n.find('\n'), std::string::npos) << n;
}

// ---- The executable ----------------------------------------------------------------------------

namespace {
struct Outcome {
  int rc;
  std::string out, err;
};
std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
Outcome run_post(const std::string& dir, const std::string& args) {
  const std::string cmd = std::string(HFDEM_BIN_DIR) + "/hfdem-post " + args + " >" + dir + "/stdout 2>" + dir + "/stderr";
  const int st = std::system(cmd.c_str());
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, slurp(dir + "/stdout"), slurp(dir + "/stderr")};
}
std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string s; std::getline(in, s);) out.push_back(s);
  return out;
}
}  // namespace

TEST(PostFracturesCli, WritesTheHeaderAndOneRowPerOutput) {
  const Line l;
  const ResultsFile f(l.m, l.outputs());
  const Outcome r = run_post(f.dir, "fractures " + f.path);
  ASSERT_EQ(r.rc, 0) << r.err;
  const std::vector<std::string> lines = lines_of(r.out);
  ASSERT_EQ(lines.size(), 5u) << r.out;
  EXPECT_EQ(lines[0],
            "time,hf_half_length,injection_aperture,injection_pressure,broken_length,wing_a,wing_b,max_aperture");
  char want[256];
  std::snprintf(want, sizeof want, "2,0.375,%.10g,%.10g,%.10g,0.5,0.25,%.10g",
                0.5 * (l.aperture(2, 2) + l.aperture(2, 3)), l.pressure(2), 4 * kH + std::sqrt(2.0) * kH,
                l.aperture(2, 4));
  EXPECT_EQ(lines[3], want);
  EXPECT_EQ(lines[4].rfind("3,0.625,", 0), 0u) << lines[4];

  const Outcome o = run_post(f.dir, "fractures " + f.path + " -o " + f.dir + "/fr.csv");
  ASSERT_EQ(o.rc, 0) << o.err;
  EXPECT_EQ(o.out, "");
  EXPECT_EQ(slurp(f.dir + "/fr.csv"), r.out);
  EXPECT_FALSE(std::filesystem::exists(f.dir + "/fr.csv.tmp"));

  const ResultsFile g(l.m, l.outputs(), {kApertureField});
  const Outcome n = run_post(g.dir, "fractures " + g.path);
  ASSERT_EQ(n.rc, 0) << n.err;
  EXPECT_EQ(lines_of(n.out)[2].rfind("1,0.5,nan,", 0), 0u) << n.out;
}

TEST(PostFracturesCli, ResultsWithoutMechanicsFailInOneLineAndWriteNothing) {
  const Line l;
  const ResultsFile f(l.m, l.outputs(), {schema::kDamage, schema::kDisplacementX, schema::kDisplacementY});
  const Outcome r = run_post(f.dir, "fractures " + f.path + " -o " + f.dir + "/fr.csv");
  EXPECT_NE(r.rc, 0);
  EXPECT_EQ(lines_of(r.err).size(), 1u) << r.err;
  EXPECT_EQ(r.err.rfind("hfdem-post: error: " + f.path + ": no mechanics", 0), 0u) << r.err;
  EXPECT_FALSE(std::filesystem::exists(f.dir + "/fr.csv"));
  EXPECT_FALSE(std::filesystem::exists(f.dir + "/fr.csv.tmp"));
  const Outcome u = run_post(f.dir, "fractures " + f.path + " --time 1");
  EXPECT_NE(u.rc, 0);
  EXPECT_NE(u.err.find("unknown option --time"), std::string::npos) << u.err;
  const Outcome h = run_post(f.dir, "--help");
  EXPECT_NE(h.out.find("fractures [-o FILE]"), std::string::npos) << h.out;
}
