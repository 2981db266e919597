// hfdem-post interaction: the classification (contact, far-side re-initiation, crossing tolerance,
// pressurised branches, modes) on hand-built joint lattices; then through results files of a structured
// growth-anywhere model (solver's writer) and the CLI: CSV, empty cells, error lines.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "error.hpp"
#include "grid_model.hpp"
#include "interaction.hpp"
#include "results.hpp"
#include "results_io.hpp"
#include "schema.hpp"
#include "temp_dir.hpp"

using namespace hfdem;
using namespace hfdem::post;

namespace {

/// Joints on a lattice of spacing `step` (0.125 m: lengths add up exactly), positions in steps: natural
/// fracture 0 on x = 0 from y = -10 to 10, the injection at (-10, 0) and the hydraulic fracture along
/// y = 0 up to the fracture (break times 0.1 .. 1.0 s, the last one touching at X = (0, 0)). In-situ
/// stress 8 / 3 MPa: 8 MPa on the fracture. Crossing tolerance 3h = 0.375 m.
struct Lattice {
  double step;
  InteractionInput in;
  std::map<std::pair<int, int>, int> ids;
  explicit Lattice(double h = 0.125, int n_fractures = 1) : step(h) {
    in.n_fractures = n_fractures;
    in.in_situ_x = 8e6;
    in.in_situ_y = 3e6;
    in.tolerance = 1e-9;
    for (int j = -10; j < 10; ++j) fracture(0, 0, j, 0, j + 1, 7e6);
    for (int i = -10; i < 0; ++i) rock(i, 0, i + 1, 0, 0.1 * (i + 11));
    rock(-10, 0, -10, -1, 0, false);  // an intact joint at the injection
    in.injection_vertices = {v(-10, 0)};
  }
  int v(int i, int j) {
    auto [it, fresh] = ids.emplace(std::make_pair(i, j), static_cast<int>(in.x.size()));
    if (fresh) {
      in.x.push_back(step * i);
      in.y.push_back(step * j);
    }
    return it->second;
  }
  void rock(int i0, int j0, int i1, int j1, double t, bool broken = true) {
    in.joints.push_back({v(i0, j0), v(i1, j1), -1, broken, broken ? t : -1, std::nan("")});
  }
  void fracture(int f, int i0, int j0, int i1, int j1, double p) {
    in.joints.push_back({v(i0, j0), v(i1, j1), f, true, 0, p});
  }
  /// A chain of n broken joints along +x from (0, j) (far side), break times from t on.
  void far_chain(int j, int n, double t) {
    for (int i = 0; i < n; ++i) rock(i, j, i + 1, j, t + 0.01 * i);
  }
  /// Pressure p on the natural fracture's joints between y = j0 and j1 steps.
  void pressure(int j0, int j1, double p) {
    for (InteractionJoint& q : in.joints)
      if (q.fracture == 0 && std::fmin(in.y[q.a], in.y[q.b]) >= step * j0 - 1e-12 &&
          std::fmax(in.y[q.a], in.y[q.b]) <= step * j1 + 1e-12)
        q.pressure = p;
  }
  InteractionRow row(int f = 0) const { return classify_interactions(in).at(f); }
};

}  // namespace

TEST(PostInteraction, CrossedAtTheContactPoint) {
  Lattice l;
  l.far_chain(0, 3, 1.1);
  const InteractionRow r = l.row();
  EXPECT_EQ(r.fracture, 0);
  EXPECT_EQ(r.mode, InteractionMode::Crossed);
  EXPECT_NEAR(r.offset, 0, 1e-12);
  EXPECT_EQ(r.branch, 0);
  EXPECT_DOUBLE_EQ(r.contact_time, 1.0);
  EXPECT_NEAR(r.contact_x, 0, 1e-12);
  EXPECT_NEAR(r.contact_y, 0, 1e-12);
  EXPECT_NEAR(r.h, 0.125, 1e-12);
  EXPECT_STREQ(mode_name(r.mode), "crossed");
}

TEST(PostInteraction, CrossedWithinThreeElementsAlongTheFracture) {
  Lattice l;
  l.far_chain(2, 3, 1.1);  // re-initiates 0.25 m up: within 3h
  InteractionRow r = l.row();
  EXPECT_EQ(r.mode, InteractionMode::Crossed);
  EXPECT_NEAR(r.offset, 0.25, 1e-12);
  EXPECT_EQ(r.branch, 1);  // + is +y for a vertical fracture
  Lattice m;
  m.far_chain(-4, 3, 1.1);  // 0.5 m down: beyond 3h, not pressurised
  r = m.row();
  EXPECT_EQ(r.mode, InteractionMode::Arrested);
  EXPECT_NEAR(r.offset, 0.5, 1e-12);
  EXPECT_EQ(r.branch, -1);
}

TEST(PostInteraction, CrossingToleranceIsAtLeastOneCentimetre) {
  Lattice l(1.0 / 512);  // 3h = 5.9 mm < 1 cm
  l.far_chain(4, 3, 1.1);
  EXPECT_EQ(l.row().mode, InteractionMode::Crossed);  // 7.8 mm
  EXPECT_NEAR(l.row().offset, 4.0 / 512, 1e-12);
  Lattice m(1.0 / 512);
  m.far_chain(6, 3, 1.1);
  EXPECT_EQ(m.row().mode, InteractionMode::Arrested);  // 11.7 mm
  EXPECT_NEAR(m.row().offset, 6.0 / 512, 1e-12);
}

TEST(PostInteraction, ArrestedWithoutAFarChainOfThreeJoints) {
  Lattice l;
  l.far_chain(0, 2, 1.1);  // two joints only
  l.rock(-1, 3, 0, 3, 2.0);  // broken near-side joint touching the fracture further up: not far side
  l.rock(-1, 0, -1, 1, 2.0);
  l.rock(-1, 1, -1, 2, 2.0);
  l.rock(-1, 2, -1, 3, 2.0);
  l.pressure(0, 5, 9e6);  // half of the + branch above 8 MPa: not more than half
  const InteractionRow r = l.row();
  EXPECT_EQ(r.mode, InteractionMode::Arrested);
  EXPECT_TRUE(std::isnan(r.offset));
  EXPECT_EQ(r.branch, 0);
  EXPECT_DOUBLE_EQ(r.contact_time, 1.0);
  EXPECT_NEAR(r.pressurised_fraction, 0.5, 1e-12);
}

TEST(PostInteraction, DilatedWhenMoreThanHalfABranchIsAboveTheNormalStress) {
  Lattice l;
  l.pressure(-6, 0, 9e6);  // 0.6 of the - branch
  InteractionRow r = l.row();
  EXPECT_EQ(r.mode, InteractionMode::Dilated);
  EXPECT_TRUE(std::isnan(r.offset));
  EXPECT_NEAR(r.pressurised_fraction, 0.6, 1e-12);
  // The normal stress is the in-situ stress resolved on the fracture: sigma_x for a vertical one.
  l.in.in_situ_x = 9.5e6;
  EXPECT_EQ(l.row().mode, InteractionMode::Arrested);
  // Re-initiation beyond the crossing tolerance on a pressurised fracture: dilated with its offset.
  Lattice m;
  m.pressure(-10, 10, 9e6);
  m.far_chain(-6, 4, 1.5);
  r = m.row();
  EXPECT_EQ(r.mode, InteractionMode::Dilated);
  EXPECT_NEAR(r.offset, 0.75, 1e-12);
  EXPECT_EQ(r.branch, -1);
}

TEST(PostInteraction, NoneWhenTheHydraulicFractureNeverTouches) {
  Lattice l(0.1, 3);  // fracture 1 on x = 5 steps, untouched; fracture 2 has no joints (clipped away)
  for (int j = -3; j < 3; ++j) l.fracture(1, 5, j, 5, j + 1, 9e6);
  l.rock(6, 5, 7, 5, 0.5);
  l.rock(5, 3, 6, 3, 0.5);  // broken and touching fracture 1, but not connected to the injection
  l.far_chain(0, 3, 1.1);   // crosses fracture 0, stops before fracture 1
  const std::vector<InteractionRow> rows = classify_interactions(l.in);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].mode, InteractionMode::Crossed);
  for (const int f : {1, 2}) {
    EXPECT_EQ(rows[f].fracture, f);
    EXPECT_EQ(rows[f].mode, InteractionMode::None) << f;
    EXPECT_TRUE(std::isnan(rows[f].offset));
    EXPECT_TRUE(std::isnan(rows[f].contact_time));
    EXPECT_TRUE(std::isnan(rows[f].contact_x));
  }
  // Once the crossing chain reaches it, fracture 1 is met.
  l.rock(3, 0, 4, 0, 1.2);
  l.rock(4, 0, 5, 0, 1.3);
  const InteractionRow r1 = classify_interactions(l.in)[1];
  EXPECT_NE(r1.mode, InteractionMode::None);
  EXPECT_DOUBLE_EQ(r1.contact_time, 1.3);
  EXPECT_NEAR(r1.contact_x, 5 * l.step, 1e-12);  // the joint at (5, 3) joins only along fracture 1
}

TEST(PostInteraction, AStarterFractureAtTheInjectionHasNoRow) {
  Lattice l(0.125, 2);  // fracture 1: a notch through the injection point, the crack's starter
  l.fracture(1, -11, 0, -10, 0, 9e6);
  l.fracture(1, -12, 0, -11, 0, 9e6);
  l.far_chain(0, 3, 1.1);
  const std::vector<InteractionRow> rows = classify_interactions(l.in);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].fracture, 0);
  EXPECT_EQ(rows[0].mode, InteractionMode::Crossed);
}

TEST(PostInteraction, ContactIsTheEarliestBrokenTouchingJoint) {
  Lattice l;
  // A second branch from (-1, 0) up to (-1, 3) and onto the fracture, broken earlier (0.5 s).
  l.rock(-1, 0, -1, 1, 0.3);
  l.rock(-1, 1, -1, 2, 0.4);
  l.rock(-1, 2, -1, 3, 0.45);
  l.rock(-1, 3, 0, 3, 0.5);
  l.far_chain(3, 3, 1.1);
  const InteractionRow r = l.row();
  EXPECT_DOUBLE_EQ(r.contact_time, 0.5);
  EXPECT_NEAR(r.contact_y, 3 * l.step, 1e-12);
  EXPECT_EQ(r.mode, InteractionMode::Crossed);
  EXPECT_NEAR(r.offset, 0, 1e-12);
}

TEST(PostInteraction, ReinitiationIsTheEarliestFarChainsTouchingJoint) {
  Lattice l;
  l.far_chain(-5, 3, 1.4);
  l.far_chain(5, 3, 1.2);   // earlier: this one counts
  l.far_chain(1, 2, 1.05);  // earliest, but two joints
  const InteractionRow r = l.row();
  EXPECT_NEAR(r.offset, 5 * l.step, 1e-12);
  EXPECT_EQ(r.branch, 1);
  EXPECT_EQ(r.mode, InteractionMode::Arrested);
}

TEST(PostInteraction, NormalStressIsTheInSituStressResolvedOnTheNormal) {
  EXPECT_DOUBLE_EQ(resolved_normal_stress(8e6, 3e6, 0, 0, 1), 8e6);  // vertical: sigma_x
  EXPECT_DOUBLE_EQ(resolved_normal_stress(8e6, 3e6, 0, 1, 0), 3e6);  // horizontal: sigma_y
  const double c = std::cos(M_PI / 6), s = std::sin(M_PI / 6);       // 30 degrees to x
  EXPECT_NEAR(resolved_normal_stress(8e6, 3e6, 0, c, s), 8e6 * s * s + 3e6 * c * c, 1e-6);
  EXPECT_NEAR(resolved_normal_stress(0, 0, 1e6, c, s), -2e6 * s * c, 1e-6);
}

// ---- Through a results file ---------------------------------------------------------------------

namespace {

using Mark = test::GridMark;

/// 2 x 2 m, h = 0.25, growth anywhere; natural fracture 0 on x = 1.25 from y = 0.5 to 1.5, the
/// injection at (0.5, 1).
const char* kScene = R"([domain]
rectangle = [0.0, 0.0, 2.0, 2.0]
[mesh]
size = 0.25
[physics]
fracture_flow = true
mechanics = true
fracturing = true
[mechanics]
growth = "anywhere"
[in_situ_stress]
x = 8.0e6
y = 3.0e6
[[fracture]]
from = [1.25, 0.5]
to = [1.25, 1.5]
flow = "conductive"
aperture = 1.0e-4
)";

Model grid(const std::string& toml) {
  std::vector<Mark> marks;
  if (toml.find("[[fracture]]") != std::string::npos)
    for (int j = 2; j < 6; ++j) marks.push_back({5, j, 5, j + 1, mesher::Owner::Fracture, 0});
  Model m = test::grid_model(toml, 8, 8, marks);
  for (int c = 0; c < m.n_fnodes(); ++c)
    if (std::hypot(m.vx[m.fnode_vertex[c]] - 0.5, m.vy[m.fnode_vertex[c]] - 1.0) < 1e-9) m.inj_node = {c};
  m.inj_rate = {1e-3};
  return m;
}

/// Output 0 intact; output 1 (t = 1) with the edges along y = 1 from x = 0.25 k to 0.25 (k+1) broken
/// for k in `broken` (break time 0.1 k), fracture pressure `p` everywhere. Fields in `drop` left out.
struct ResultsFile {
  std::string dir, path;
  ResultsFile(const Model& m, const std::vector<int>& broken, double p,
              const std::vector<std::string>& drop = {})
      : dir(test::temp_dir()), path(dir + "/results.h5") {
    write_model(dir + "/model.h5", m);
    ResultsWriter w(path, dir + "/model.h5");
    for (int i = 0; i < 2; ++i) {
      std::vector<double> damage(m.n_joints(), 0.0), when(m.n_joints(), -1.0);
      for (int j = 0; j < m.n_joints(); ++j)
        if (m.joint_kind[j] == static_cast<std::int8_t>(JointKind::Fracture)) damage[j] = 1, when[j] = 0;
      if (i == 1)
        for (const int k : broken) {
          const int j = test::joint_at(m, 0.25 * k, 1.0, 0.25 * (k + 1), 1.0);
          damage[j] = 1;
          when[j] = 0.1 * k;
        }
      std::map<std::string, std::vector<double>> f;
      f[schema::kDisplacementX].assign(3 * static_cast<std::size_t>(m.n_triangles()), 0.0);
      f[schema::kDisplacementY].assign(3 * static_cast<std::size_t>(m.n_triangles()), 0.0);
      f[schema::kDamage] = damage;
      f[schema::kBreakTime] = when;
      f[schema::kFracturePressure].assign(static_cast<std::size_t>(m.n_fnodes()), i == 1 ? p : 0.0);
      for (const std::string& d : drop) f.erase(d);
      w.write_output(i, i, i + 1, f);
    }
    w.finish({}, {{"status", "completed"}});
  }
  ~ResultsFile() {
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
  const std::string cmd =
      std::string(HFDEM_BIN_DIR) + "/hfdem-post " + args + " >" + dir + "/stdout 2>" + dir + "/stderr";
  const int st = std::system(cmd.c_str());
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, slurp(dir + "/stdout"), slurp(dir + "/stderr")};
}

}  // namespace

TEST(PostInteractionResults, ModesFromAGrowthAnywhereModel) {
  const Model m = grid(kScene);
  ASSERT_EQ(m.joint_kind[test::joint_at(m, 1.25, 1.0, 1.5, 1.0)], static_cast<std::int8_t>(JointKind::Path));
  {  // across: x 0.5 .. 1.25, then 1.25 .. 2.0
    const ResultsFile f(m, {2, 3, 4, 5, 6, 7}, 0);
    const std::vector<InteractionRow> rows = interaction_rows(open_results(f.path));
    ASSERT_EQ(rows.size(), 1u);  // the rock's path row of /fractures is not a natural fracture
    EXPECT_EQ(rows[0].mode, InteractionMode::Crossed);
    EXPECT_NEAR(rows[0].offset, 0, 1e-12);
    EXPECT_DOUBLE_EQ(rows[0].contact_time, 0.4);
    EXPECT_DOUBLE_EQ(rows[0].contact_x, 1.25);
    EXPECT_DOUBLE_EQ(rows[0].contact_y, 1.0);
    EXPECT_DOUBLE_EQ(rows[0].h, 0.25);
  }
  {  // up to the fracture: arrested below 8 MPa, dilated above
    const ResultsFile f(m, {2, 3, 4}, 7e6);
    EXPECT_EQ(interaction_rows(open_results(f.path))[0].mode, InteractionMode::Arrested);
    const ResultsFile g(m, {2, 3, 4}, 9e6);
    EXPECT_EQ(interaction_rows(open_results(g.path))[0].mode, InteractionMode::Dilated);
  }
  {  // not reaching it
    const ResultsFile f(m, {2, 3}, 9e6);
    EXPECT_EQ(interaction_rows(open_results(f.path))[0].mode, InteractionMode::None);
  }
  {  // without break_time: the first output at which the joint is broken
    const ResultsFile f(m, {2, 3, 4}, 0, {schema::kBreakTime});
    EXPECT_DOUBLE_EQ(interaction_rows(open_results(f.path))[0].contact_time, 1.0);
  }
}

TEST(PostInteractionResults, BadInputsAreOneLineNamingTheFile) {
  const Model m = grid(kScene);
  const ResultsFile f(m, {2, 3, 4}, 0, {schema::kDamage});
  std::string e = error_of([&] { interaction_rows(open_results(f.path)); });
  EXPECT_NE(e.find(f.path + ": no mechanics"), std::string::npos) << e;

  std::string no_nf = kScene;
  no_nf = no_nf.substr(0, no_nf.find("[[fracture]]"));
  const ResultsFile g(grid(no_nf), {2, 3, 4}, 0);
  e = error_of([&] { interaction_rows(open_results(g.path)); });
  EXPECT_NE(e.find(g.path + ": the model has no natural fracture"), std::string::npos) << e;

  Model dry = m;
  dry.params.physics.fracturing = false;
  const ResultsFile h(dry, {2, 3, 4}, 0);
  e = error_of([&] { interaction_rows(open_results(h.path)); });
  EXPECT_NE(e.find(h.path + ": no fracturing"), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos) << e;
}

TEST(PostInteractionCli, WritesOneRowPerFractureAndFailsInOneLine) {
  const Model m = grid(kScene);
  const ResultsFile f(m, {2, 3, 4, 5, 6, 7}, 0);
  const Outcome r = run_post(f.dir, "interaction " + f.path);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(r.out, "fracture,mode,offset,contact_time,contact_x,contact_y,branch\n0,crossed,0,0.4,1.25,1,\n");
  const Outcome o = run_post(f.dir, "interaction " + f.path + " -o " + f.dir + "/i.csv");
  ASSERT_EQ(o.rc, 0) << o.err;
  EXPECT_EQ(o.out, "");
  EXPECT_EQ(slurp(f.dir + "/i.csv"), r.out);
  EXPECT_FALSE(std::filesystem::exists(f.dir + "/i.csv.tmp"));

  const ResultsFile g(m, {2, 3}, 0);
  EXPECT_EQ(run_post(g.dir, "interaction " + g.path).out,
            "fracture,mode,offset,contact_time,contact_x,contact_y,branch\n0,none,,,,,\n");
  const ResultsFile a(m, {2, 3, 4}, 7e6);
  EXPECT_EQ(run_post(a.dir, "interaction " + a.path).out,
            "fracture,mode,offset,contact_time,contact_x,contact_y,branch\n0,arrested,,0.4,1.25,1,\n");

  const ResultsFile bad(m, {2, 3, 4}, 0, {schema::kDamage});
  const Outcome e = run_post(bad.dir, "interaction " + bad.path + " -o " + bad.dir + "/i.csv");
  EXPECT_NE(e.rc, 0);
  EXPECT_EQ(e.err.rfind("hfdem-post: error: " + bad.path + ": no mechanics", 0), 0u) << e.err;
  EXPECT_EQ(e.err.find('\n'), e.err.size() - 1) << e.err;
  EXPECT_FALSE(std::filesystem::exists(bad.dir + "/i.csv"));
  EXPECT_FALSE(std::filesystem::exists(bad.dir + "/i.csv.tmp"));
  EXPECT_NE(run_post(f.dir, "--help").out.find("interaction [-o FILE]"), std::string::npos);
}
