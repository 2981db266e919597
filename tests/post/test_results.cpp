// hfdem-post on mechanics results: field table and checks, point sampling of every location, boundary
// loads and the VTK layouts, on results files written by the solver's ResultsWriter with known fields.
#include <gtest/gtest.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkIdList.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "error.hpp"
#include "grid_model.hpp"
#include "loads.hpp"
#include "results.hpp"
#include "results_io.hpp"
#include "schema.hpp"
#include "temp_dir.hpp"
#include "vtk_series.hpp"

using namespace hfdem;
using namespace hfdem::post;

namespace {

// 1 x 0.5 m, 4 x 2 squares; a pre-existing impervious fracture on x = 0.5 in the upper row.
// Boundary entry 0 is pore-only, 1 fixes the left side, 2 loads the right side.
const char* kScene = R"([domain]
rectangle = [0.0, 0.0, 1.0, 0.5]
[mesh]
size = 0.25
[physics]
pore_flow = true
mechanics = true
[[fracture]]
from = [0.5, 0.25]
to = [0.5, 0.5]
flow = "impervious"
[[boundary]]
side = "left"
pore_pressure = 0.0
[[boundary]]
side = "left"
fix_x = true
[[boundary]]
side = "right"
traction = [1.0e6, 0.0]
)";
constexpr double kJump = 0.01;  // displacement_x jump across x = 0.5 [m]
constexpr double kTimes[2] = {0.0, 0.5};

/// Known linear corner fields: f(X, Y) per output, plus kJump right of x = 0.5 (output 1).
double ux(const Model& m, int slot, int i) {
  const int e = slot / 3, v = m.tri_vertex[slot];
  const double cx = (m.vx[m.tri_vertex[3 * e]] + m.vx[m.tri_vertex[3 * e + 1]] + m.vx[m.tri_vertex[3 * e + 2]]) / 3;
  return i * (1e-3 + 2e-3 * m.vx[v] + 3e-3 * m.vy[v] + (cx > 0.5 ? kJump : 0));
}
double uy(const Model& m, int slot, int i) { return (i + 1) * (-4e-3 * m.vx[m.tri_vertex[slot]] + 5e-3 * m.vy[m.tri_vertex[slot]]); }
double vel(const Model& m, int slot, int i, int comp) {
  return (comp ? 0.5 : -0.25) * m.vx[m.tri_vertex[slot]] + 0.125 * m.vy[m.tri_vertex[slot]] + i;
}

/// Midpoint of joint j's edge.
void joint_mid(const Model& m, int j, double& x, double& y) {
  const int e = m.joint_tri[2 * j], k = m.joint_edge[2 * j];
  const int a = m.tri_vertex[3 * e + k], b = m.tri_vertex[3 * e + (k + 1) % 3];
  x = 0.5 * (m.vx[a] + m.vx[b]);
  y = 0.5 * (m.vy[a] + m.vy[b]);
}

/// Output 1 breaks the horizontal joints on y = 0.25 left of x = 0.5; joint 0 carries damage 0.4.
double damage(const Model& m, int j, int i) {
  if (m.joint_kind[j] == static_cast<std::int8_t>(JointKind::Fracture)) return 1;
  double x, y;
  joint_mid(m, j, x, y);
  if (i == 1 && std::fabs(y - 0.25) < 1e-9 && x < 0.5) return 1;
  return i == 1 && j == 0 ? 0.4 : 0;
}

std::map<std::string, std::vector<double>> fields(const Model& m, int i, bool mechanics) {
  std::map<std::string, std::vector<double>> f;
  auto& p = f[schema::kPorePressure];
  for (int k = 0; k < m.n_pore(); ++k) p.push_back(100 + k + 1000 * i);
  if (!mechanics) return f;
  const int ne = m.n_triangles(), nj = m.n_joints();
  for (int s = 0; s < 3 * ne; ++s) {
    f[schema::kDisplacementX].push_back(ux(m, s, i));
    f[schema::kDisplacementY].push_back(uy(m, s, i));
    f[schema::kVelocityX].push_back(vel(m, s, i, 0));
    f[schema::kVelocityY].push_back(vel(m, s, i, 1));
  }
  for (int e = 0; e < ne; ++e) {
    f[schema::kStressXX].push_back(1000.0 * e + i);
    f[schema::kStressYY].push_back(-2000.0 * e);
    f[schema::kStressXY].push_back(3.0 * e);
  }
  for (int j = 0; j < nj; ++j) {
    const double d = damage(m, j, i);
    const bool frac = m.joint_kind[j] == static_cast<std::int8_t>(JointKind::Fracture);
    f[schema::kDamage].push_back(d);
    f[schema::kBreakMode].push_back(frac ? 4 : d >= 1 ? 1 : 0);
    f[schema::kBreakTime].push_back(frac ? 0 : d >= 1 ? 0.25 : -1);
    f[schema::kJointWork].push_back(0.1 * j);
    f[schema::kSlip].insert(f[schema::kSlip].end(), {0.0, 0.0});
  }
  for (int b = 0; b < m.n_mech_bc(); ++b) f[schema::kBoundaryForce].insert(f[schema::kBoundaryForce].end(), {10.0 * b + i, -1.0 * b});
  return f;
}

/// A model and a two-output results file with the fields above, in a fresh directory.
struct Fixture {
  Model m;
  std::string dir, results;
  explicit Fixture(bool mechanics, const std::string& extra = "")
      : m(test::grid_model(std::string(kScene) + extra, 4, 2, 2, 1, 2)), dir(test::temp_dir()) {
    write_model(dir + "/model.h5", m);
    results = dir + "/results.h5";
    ResultsWriter w(results, dir + "/model.h5");
    for (int i = 0; i < 2; ++i) w.write_output(kTimes[i], i, kTimes[i] + 0.5, fields(m, i, mechanics));
    w.finish({}, {{"status", "completed"}});
  }
  ~Fixture() {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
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

vtkNew<vtkUnstructuredGrid> read_vtu(const std::string& path) {
  vtkNew<vtkXMLUnstructuredGridReader> r;
  r->SetFileName(path.c_str());
  r->Update();
  vtkNew<vtkUnstructuredGrid> g;
  g->ShallowCopy(r->GetOutput());
  return g;
}

}  // namespace

TEST(PostResults, ListsMechanicsFieldsInSchemaOrder) {
  const Fixture fx(true);
  const Results r = open_results(fx.results);
  const std::vector<std::string> want = {"pore_pressure", "displacement_x", "displacement_y", "velocity_x",
                                         "velocity_y",    "stress_xx",      "stress_yy",      "stress_xy",
                                         "damage",        "break_time",     "break_mode",     "joint_slip",
                                         "joint_work",    "boundary_force"};
  EXPECT_EQ(r.fields, want);
  EXPECT_TRUE(r.mechanics());
  EXPECT_EQ(r.field(1, "displacement_x").size(), 3u * fx.m.n_triangles());
  EXPECT_EQ(r.field(1, "stress_xy").size(), static_cast<std::size_t>(fx.m.n_triangles()));
  EXPECT_EQ(r.field(1, "joint_slip").size(), 2u * fx.m.n_joints());
  EXPECT_FALSE(open_results(Fixture(false).results).mechanics());
}

TEST(PostResults, UnknownAbsentAndUnsampleableFieldsAreOneLineNamingThePresentOnes) {
  const Fixture fx(true), px(false);
  const Results r = open_results(fx.results), p = open_results(px.results);
  const std::string unknown = error_of([&] { r.require("bogus", true); });
  EXPECT_NE(unknown.find("unknown field 'bogus'"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("displacement_x, displacement_y"), std::string::npos) << unknown;
  const std::string absent = error_of([&] { p.field(0, "displacement_x"); });
  EXPECT_NE(absent.find("'displacement_x' is not in these results"), std::string::npos) << absent;
  EXPECT_NE(absent.find("(fields in this file: pore_pressure)"), std::string::npos) << absent;
  const std::string slip = error_of([&] { r.require("joint_slip", true); });
  EXPECT_NE(slip.find("'joint_slip' (2 per joint) cannot be sampled"), std::string::npos) << slip;
  EXPECT_EQ(slip.find("boundary_force"), std::string::npos) << slip;  // only sampleable ones listed
  EXPECT_NO_THROW(r.require("joint_slip"));
  for (const std::string& s : {unknown, absent, slip}) EXPECT_EQ(s.find('\n'), std::string::npos);
  const Sampler smp(fx.m);
  EXPECT_THROW(smp.at("joint_slip", r.field(1, "joint_slip"), 0.3, 0.1), Error);
  EXPECT_THROW(smp.at("bogus", r.field(1, "damage"), 0.3, 0.1), Error);
}

TEST(PostSampler, CornerFieldsAreLinearInsideEachTriangleFromItsOwnCorners) {
  const Fixture fx(true);
  const Model& m = fx.m;
  const Results r = open_results(fx.results);
  const Sampler smp(m);
  const auto dx = r.field(1, "displacement_x"), dy = r.field(1, "displacement_y"), vy = r.field(1, "velocity_y");
  for (int e = 0; e < m.n_triangles(); ++e) {
    const int* v = &m.tri_vertex[3 * e];
    const double w[3] = {0.2, 0.3, 0.5};
    const double x = w[0] * m.vx[v[0]] + w[1] * m.vx[v[1]] + w[2] * m.vx[v[2]];
    const double y = w[0] * m.vy[v[0]] + w[1] * m.vy[v[1]] + w[2] * m.vy[v[2]];
    double ex = 0, ey = 0, ev = 0;
    for (int k = 0; k < 3; ++k) {
      ex += w[k] * ux(m, 3 * e + k, 1);
      ey += w[k] * uy(m, 3 * e + k, 1);
      ev += w[k] * vel(m, 3 * e + k, 1, 1);
    }
    EXPECT_NEAR(smp.at("displacement_x", dx, x, y), ex, 1e-15) << e;
    EXPECT_NEAR(smp.at("displacement_y", dy, x, y), ey, 1e-15) << e;
    EXPECT_NEAR(smp.at("velocity_y", vy, x, y), ev, 1e-14) << e;
  }
  // The jump across x = 0.5 shows: each side interpolates its own triangles' corners.
  const double left = smp.at("displacement_x", dx, 0.5 - 1e-7, 0.1), right = smp.at("displacement_x", dx, 0.5 + 1e-7, 0.1);
  EXPECT_NEAR(right - left, kJump, 1e-9);
  EXPECT_NEAR(left, 1e-3 + 2e-3 * 0.5 + 3e-3 * 0.1, 1e-9);
  EXPECT_TRUE(std::isnan(smp.at("displacement_x", dx, 1.5, 0.1)));  // outside
  EXPECT_DOUBLE_EQ(smp.at("displacement_x", r.field(0, "displacement_x"), 0.7, 0.3), 0.0);
}

TEST(PostSampler, StressIsTheContainingTrianglesValue) {
  const Fixture fx(true);
  const Model& m = fx.m;
  const Results r = open_results(fx.results);
  const Sampler smp(m);
  const auto sxx = r.field(1, "stress_xx"), syy = r.field(1, "stress_yy");
  for (int e = 0; e < m.n_triangles(); ++e) {
    const int* v = &m.tri_vertex[3 * e];
    for (const double w0 : {1.0 / 3, 0.8}) {  // centroid and near corner 0
      const double w1 = (1 - w0) / 2;
      const double x = w0 * m.vx[v[0]] + w1 * (m.vx[v[1]] + m.vx[v[2]]);
      const double y = w0 * m.vy[v[0]] + w1 * (m.vy[v[1]] + m.vy[v[2]]);
      EXPECT_EQ(smp.at("stress_xx", sxx, x, y), 1000.0 * e + 1) << e;
      EXPECT_EQ(smp.at("stress_yy", syy, x, y), -2000.0 * e) << e;
    }
  }
  EXPECT_TRUE(std::isnan(smp.at("stress_xx", sxx, -0.1, 0.1)));
}

TEST(PostSampler, JointFieldsOnTheJointEdgeWithinTheToleranceElseNaN) {
  const Fixture fx(true);
  const Model& m = fx.m;
  const Results r = open_results(fx.results);
  const Sampler smp(m);
  const auto d = r.field(1, "damage"), bt = r.field(1, "break_time"), work = r.field(1, "joint_work");
  int broken = 0;
  for (int j = 0; j < m.n_joints(); ++j) {
    double x, y;
    joint_mid(m, j, x, y);
    // A quarter of the way along, and just off the edge (within the tolerance).
    const int e = m.joint_tri[2 * j], k = m.joint_edge[2 * j];
    const int a = m.tri_vertex[3 * e + k], b = m.tri_vertex[3 * e + (k + 1) % 3];
    const double qx = 0.75 * m.vx[a] + 0.25 * m.vx[b], qy = 0.75 * m.vy[a] + 0.25 * m.vy[b];
    const double len = std::hypot(m.vx[b] - m.vx[a], m.vy[b] - m.vy[a]);
    const double nx = -(m.vy[b] - m.vy[a]) / len, ny = (m.vx[b] - m.vx[a]) / len;
    const double tol = smp.tolerance();
    EXPECT_EQ(smp.at("damage", d, x, y), damage(m, j, 1)) << j;
    EXPECT_EQ(smp.at("damage", d, qx + 0.5 * tol * nx, qy + 0.5 * tol * ny), damage(m, j, 1)) << j;
    EXPECT_TRUE(std::isnan(smp.at("damage", d, qx + 10 * tol * nx, qy + 10 * tol * ny))) << j;
    EXPECT_EQ(smp.at("break_time", bt, x, y), bt[j]) << j;
    EXPECT_EQ(smp.at("joint_work", work, x, y), 0.1 * j) << j;
    broken += damage(m, j, 1) >= 1;
  }
  EXPECT_GT(broken, 2);
  EXPECT_TRUE(std::isnan(smp.at("damage", d, 0.1, 0.05)));   // inside a triangle
  EXPECT_TRUE(std::isnan(smp.at("damage", d, 0.125, 0.0)));  // on a boundary edge: no joint
  EXPECT_EQ(smp.at("damage", d, 0.25, 0.25), 1.0);           // a vertex on the crack: the largest
  EXPECT_EQ(smp.at("damage", r.field(0, "damage"), 0.25, 0.25), 0.0);
}

TEST(PostSampler, PorePressureStillInterpolatesThroughTheCornerPoreNodes) {
  const Fixture fx(true);
  const Model& m = fx.m;
  const Results r = open_results(fx.results);
  const Sampler smp(m);
  const auto p = r.field(1, "pore_pressure");
  for (int e = 0; e < m.n_triangles(); ++e) {
    const int* v = &m.tri_vertex[3 * e];
    const double x = (m.vx[v[0]] + m.vx[v[1]] + m.vx[v[2]]) / 3, y = (m.vy[v[0]] + m.vy[v[1]] + m.vy[v[2]]) / 3;
    const double want = (p[m.tri_pore[3 * e]] + p[m.tri_pore[3 * e + 1]] + p[m.tri_pore[3 * e + 2]]) / 3;
    EXPECT_NEAR(smp.at("pore_pressure", p, x, y), want, 1e-9) << e;
  }
}

TEST(PostLoads, OneRowPerOutputAndMechanicalBoundaryEntry) {
  const Fixture fx(true);
  const Results r = open_results(fx.results);
  EXPECT_EQ(load_entries(fx.m), (std::vector<int>{1, 2}));  // entry 0 sets only a pore pressure
  const std::vector<LoadRow> rows = boundary_loads(r);
  ASSERT_EQ(rows.size(), 4u);
  for (std::size_t n = 0; n < rows.size(); ++n) {
    const int i = static_cast<int>(n / 2), b = 1 + static_cast<int>(n % 2);
    EXPECT_EQ(rows[n].time, kTimes[i]);
    EXPECT_EQ(rows[n].boundary, b);
    EXPECT_EQ(rows[n].fx, 10.0 * b + i);
    EXPECT_EQ(rows[n].fy, -1.0 * b);
  }
  const Fixture px(false);
  const std::string e = error_of([&] { boundary_loads(open_results(px.results)); });
  EXPECT_NE(e.find("no mechanics"), std::string::npos) << e;
}

TEST(PostVtk, MechanicsLayoutHasCornerPointsCracksAndStress) {
  const Fixture fx(true);
  const Model& m = fx.m;
  const Results r = open_results(fx.results);
  const std::string dir = fx.dir + "/vtk";
  ASSERT_EQ(write_vtk_series(r, dir), 2);
  const int ne = m.n_triangles(), nc = m.n_fnodes(), ns = m.n_fsegs();
  ASSERT_GT(ns, 0);
  std::vector<int> cracks;
  for (int j = 0; j < m.n_joints(); ++j)
    if (damage(m, j, 1) >= 1 && m.joint_kind[j] != static_cast<std::int8_t>(JointKind::Fracture)) cracks.push_back(j);
  ASSERT_EQ(cracks.size(), 2u);  // the two horizontal joints left of the fracture
  EXPECT_EQ(read_vtu(dir + "/results_000000.vtu")->GetNumberOfCells(), ne + ns);  // nothing broken yet

  const auto g = read_vtu(dir + "/results_000001.vtu");
  ASSERT_EQ(g->GetNumberOfPoints(), 3 * ne + nc);
  ASSERT_EQ(g->GetNumberOfCells(), ne + ns + static_cast<vtkIdType>(cracks.size()));
  vtkDataArray* disp = g->GetPointData()->GetArray("displacement");
  vtkDataArray* velo = g->GetPointData()->GetArray("velocity");
  vtkDataArray* pp = g->GetPointData()->GetArray("pore_pressure");
  ASSERT_TRUE(disp && velo && pp);
  ASSERT_EQ(disp->GetNumberOfComponents(), 3);
  const auto p = r.field(1, "pore_pressure");
  for (int s = 0; s < 3 * ne; ++s) {
    double pt[3];
    g->GetPoint(s, pt);
    EXPECT_EQ(pt[0], m.vx[m.tri_vertex[s]]);
    EXPECT_EQ(pt[1], m.vy[m.tri_vertex[s]]);
    EXPECT_EQ(disp->GetComponent(s, 0), ux(m, s, 1)) << s;
    EXPECT_EQ(disp->GetComponent(s, 1), uy(m, s, 1)) << s;
    EXPECT_EQ(disp->GetComponent(s, 2), 0.0);
    EXPECT_EQ(velo->GetComponent(s, 0), vel(m, s, 1, 0)) << s;
    EXPECT_EQ(pp->GetComponent(s, 0), p[m.tri_pore[s]]) << s;
  }
  for (int c = 0; c < nc; ++c) {  // fracture nodes: NaN pore pressure, mean corner displacement
    const int v = m.fnode_vertex[c];
    double sum = 0;
    int n = 0;
    for (int s = 0; s < 3 * ne; ++s)
      if (m.tri_vertex[s] == v) sum += ux(m, s, 1), ++n;
    EXPECT_TRUE(std::isnan(pp->GetComponent(3 * ne + c, 0)));
    EXPECT_NEAR(disp->GetComponent(3 * ne + c, 0), sum / n, 1e-15);
  }
  vtkDataArray* kind = g->GetCellData()->GetArray("cell_kind");
  vtkDataArray* sxx = g->GetCellData()->GetArray("stress_xx");
  vtkDataArray* dmg = g->GetCellData()->GetArray("damage");
  vtkDataArray* mode = g->GetCellData()->GetArray("break_mode");
  vtkDataArray* btime = g->GetCellData()->GetArray("break_time");
  ASSERT_TRUE(kind && sxx && dmg && mode && btime && g->GetCellData()->GetArray("stress_xy"));
  EXPECT_EQ(g->GetCellData()->GetArray("rock_zone"), nullptr);  // one rock: no zone field
  vtkNew<vtkIdList> ids;
  for (int e = 0; e < ne; ++e) {
    EXPECT_EQ(g->GetCellType(e), VTK_TRIANGLE);
    g->GetCellPoints(e, ids);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(ids->GetId(k), 3 * e + k);
    EXPECT_EQ(kind->GetComponent(e, 0), 0);
    EXPECT_EQ(sxx->GetComponent(e, 0), 1000.0 * e + 1);
    EXPECT_TRUE(std::isnan(dmg->GetComponent(e, 0)));
  }
  for (int s = 0; s < ns; ++s) {
    const vtkIdType cell = ne + s;
    g->GetCellPoints(cell, ids);
    EXPECT_EQ(ids->GetId(0), 3 * ne + m.fseg_node[2 * s]);
    EXPECT_EQ(kind->GetComponent(cell, 0), 1);  // impervious
    EXPECT_EQ(mode->GetComponent(cell, 0), 4);  // pre-existing
    EXPECT_TRUE(std::isnan(sxx->GetComponent(cell, 0)));
  }
  for (std::size_t n = 0; n < cracks.size(); ++n) {
    const vtkIdType cell = ne + ns + static_cast<vtkIdType>(n);
    const int j = cracks[n], e = m.joint_tri[2 * j], k = m.joint_edge[2 * j];
    EXPECT_EQ(g->GetCellType(cell), VTK_LINE);
    g->GetCellPoints(cell, ids);
    EXPECT_EQ(ids->GetId(0), 3 * e + k);
    EXPECT_EQ(ids->GetId(1), 3 * e + (k + 1) % 3);
    EXPECT_EQ(kind->GetComponent(cell, 0), 3);
    EXPECT_EQ(dmg->GetComponent(cell, 0), 1.0);
    EXPECT_EQ(mode->GetComponent(cell, 0), 1);
    EXPECT_EQ(btime->GetComponent(cell, 0), 0.25);
  }
  for (const auto& f : std::filesystem::directory_iterator(dir)) EXPECT_NE(f.path().extension(), ".tmp");
}

TEST(PostVtk, RockZonesAreACellFieldOfTheTrianglesInBothLayouts) {
  for (bool mechanics : {true, false}) {
    const Fixture fx(mechanics, "\n[[rock_zone]]\nbox = [0.5, -1.0, 2.0, 2.0]\nyoung_modulus = 3e10\n");
    ASSERT_EQ(fx.m.n_zones(), 1);
    const std::string dir = fx.dir + "/vtk";
    ASSERT_EQ(write_vtk_series(open_results(fx.results), dir), 2);
    const auto g = read_vtu(dir + "/results_000001.vtu");
    vtkDataArray* z = g->GetCellData()->GetArray("rock_zone");
    ASSERT_TRUE(z) << "mechanics " << mechanics;
    int in_zone = 0;
    for (int e = 0; e < fx.m.n_triangles(); ++e) {
      EXPECT_EQ(z->GetComponent(e, 0), fx.m.tri_zone[e]) << e;
      in_zone += fx.m.tri_zone[e] == 1;
    }
    EXPECT_GT(in_zone, 0);
    EXPECT_LT(in_zone, fx.m.n_triangles());
    for (vtkIdType c = fx.m.n_triangles(); c < g->GetNumberOfCells(); ++c) EXPECT_TRUE(std::isnan(z->GetComponent(c, 0)));
  }
}

TEST(PostVtk, PressureOnlyResultsKeepThePoreNodeLayout) {
  const Fixture fx(false);
  const Model& m = fx.m;
  const std::string dir = fx.dir + "/vtk";
  ASSERT_EQ(write_vtk_series(open_results(fx.results), dir), 2);
  const auto g = read_vtu(dir + "/results_000001.vtu");
  ASSERT_EQ(g->GetNumberOfPoints(), m.n_pore() + m.n_fnodes());
  ASSERT_EQ(g->GetNumberOfCells(), m.n_triangles() + m.n_fsegs());
  vtkNew<vtkIdList> ids;
  g->GetCellPoints(0, ids);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(ids->GetId(k), m.tri_pore[k]);
  EXPECT_EQ(g->GetPointData()->GetArray("pore_pressure")->GetComponent(3, 0), 1103.0);
  EXPECT_EQ(g->GetPointData()->GetArray("displacement"), nullptr);
  EXPECT_EQ(g->GetCellData()->GetArray("stress_xx"), nullptr);
  EXPECT_EQ(g->GetCellData()->GetArray("damage"), nullptr);
}
