// Command-line contract of hfdem-mesh, hfdem-solve and hfdem-post (SPEC §2): exit codes, one error line
// naming the file, no output (or *.tmp) left behind on failure, and one tiny end-to-end run.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::StartsWith;

namespace {

const std::string kBin = HFDEM_BIN_DIR;

/// Single-quoted for /bin/sh.
std::string q(const std::string& s) {
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return o + "'";
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

struct Outcome {
  int rc = -1;
  std::string out, err;
};

/// The result of a tool run in a fresh temporary directory.
class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/hfdem-cli-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    io_ = dir_ / ".io";  // captured streams, kept apart from the tools' outputs
    fs::create_directory(io_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  fs::path path(const std::string& name) const { return dir_ / name; }

  void write(const std::string& name, const std::string& text) const {
    std::ofstream o(path(name), std::ios::binary);
    o << text;
  }

  /// Runs `tool args...` (arguments already quoted), capturing stdout and stderr.
  Outcome run(const std::string& tool, const std::string& args) const {
    const fs::path out = io_ / "stdout", err = io_ / "stderr";
    const std::string cmd = "cd " + q(dir_.string()) + " && " + q(kBin + "/" + tool) + " " + args + " >" +
                            q(out.string()) + " 2>" + q(err.string()) + " </dev/null";
    const int st = std::system(cmd.c_str());
    Outcome r;
    if (st != -1 && WIFEXITED(st)) r.rc = WEXITSTATUS(st);
    else if (st != -1 && WIFSIGNALED(st)) r.rc = 128 + WTERMSIG(st);
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
  }

  /// Files under the temporary directory whose name ends in .tmp.
  std::vector<std::string> leftover_tmp() const {
    std::vector<std::string> found;
    for (const auto& e : fs::recursive_directory_iterator(dir_))
      if (e.path().extension() == ".tmp") found.push_back(e.path().string());
    return found;
  }

  /// Fails unless `r` is a failure with exactly one stderr line that contains `needle`.
  void expect_one_line_failure(const Outcome& r, const std::string& tool, const std::string& needle) const {
    EXPECT_NE(r.rc, 0) << tool << " exited 0; stderr:\n" << r.err;
    const auto ls = lines_of(r.err);
    ASSERT_EQ(ls.size(), 1u) << tool << " wrote " << ls.size() << " stderr lines:\n" << r.err;
    EXPECT_THAT(ls[0], StartsWith(tool + ": ")) << ls[0];
    EXPECT_THAT(ls[0], HasSubstr(needle)) << ls[0];
    EXPECT_EQ(r.err.back(), '\n');
    EXPECT_THAT(leftover_tmp(), ::testing::IsEmpty());
  }

  /// A tiny valid model (2 x 2 m box, pore flow, p = 1000 left, 0 right) at dir/model.h5.
  void make_model() {
    write("scene.toml", kScene);
    const Outcome r = run("hfdem-mesh", "scene.toml -o model.h5 --quiet");
    ASSERT_EQ(r.rc, 0) << r.err;
    ASSERT_TRUE(fs::exists(path("model.h5")));
  }

  /// A tiny mechanics run (1 x 0.2 m bar, left fixed in x, right pulled at 0.5 m/s) at dir/mech.h5.
  /// The smoke scene's model and its flow-only results.h5.
  void make_flow_results() {
    make_model();
    ASSERT_EQ(run("hfdem-solve", "model.h5 -o results.h5 --threads 1 --quiet").rc, 0);
  }

  void make_mech_results() {
    write("mech.toml", kMechScene);
    const Outcome m = run("hfdem-mesh", "mech.toml -o mech_model.h5 --quiet");
    ASSERT_EQ(m.rc, 0) << m.err;
    const Outcome s = run("hfdem-solve", "mech_model.h5 -o mech.h5 --threads 1 --quiet");
    ASSERT_EQ(s.rc, 0) << s.err;
  }

  static constexpr const char* kMechScene = R"(title = "cli mechanics"
[domain]
rectangle = [0.0, 0.0, 1.0, 0.2]
[mesh]
size = 0.1
[physics]
mechanics = true
fracturing = true
[rock]
young_modulus = 10e9
tensile_strength = 1e6
fracture_energy_I = 20.0
[[boundary]]
side = "left"
fix_x = true
[[boundary]]
side = "right"
velocity = [0.5, 0.0]
[time]
end = 2e-4
output_interval = 1e-4
)";

  static constexpr const char* kScene = R"(title = "cli smoke"
[domain]
rectangle = [0.0, 0.0, 2.0, 2.0]
[mesh]
size = 0.5
[physics]
pore_flow = true
[[boundary]]
side = "left"
pore_pressure = 1000.0
[[boundary]]
side = "right"
pore_pressure = 0.0
[time]
end = 5.0
output_interval = 1.0
steady = true
)";

  fs::path dir_, io_;
};

const char* kTextFile = "this is not HDF5\njust text\n";
const char* kBadToml = "[domain]\nrectangle = [0.0, 0.0, 2.0, 2.0]\n[mesh]\nsize = = 0.5\n";
const std::string kLineArgs = " --from 0,1 --to 2,1 --field pore_pressure";

}  // namespace

// ---- hfdem-mesh -------------------------------------------------------------------------------

TEST_F(Cli, MeshMissingScene) {
  const Outcome r = run("hfdem-mesh", "no_such_scene.toml -o model.h5");
  expect_one_line_failure(r, "hfdem-mesh", "no_such_scene.toml");
  EXPECT_FALSE(fs::exists(path("model.h5")));
}

TEST_F(Cli, MeshTomlSyntaxError) {
  write("bad.toml", kBadToml);
  const Outcome r = run("hfdem-mesh", "bad.toml -o model.h5");
  expect_one_line_failure(r, "hfdem-mesh", "bad.toml:4:");  // file:line of the error
  EXPECT_FALSE(fs::exists(path("model.h5")));
}

TEST_F(Cli, MeshBadKeyNamesFileAndKey) {
  write("scene.toml", std::string(kScene) + "[rock]\nporosity = 0.0\n");
  const Outcome r = run("hfdem-mesh", "scene.toml -o model.h5");
  expect_one_line_failure(r, "hfdem-mesh", "scene.toml: rock.porosity:");
  EXPECT_FALSE(fs::exists(path("model.h5")));
}

TEST_F(Cli, MeshGeometryErrorLeavesNoModel) {
  // Fails after parsing, in the geometry stage.
  write("scene.toml", std::string(kScene) + "[[fracture]]\nfrom = [3.0, 0.5]\nto = [4.0, 1.5]\n");
  const Outcome r = run("hfdem-mesh", "scene.toml -o model.h5");
  expect_one_line_failure(r, "hfdem-mesh", "fracture[0]");
  EXPECT_THAT(r.err, HasSubstr("scene.toml"));
  EXPECT_FALSE(fs::exists(path("model.h5")));
}

TEST_F(Cli, MeshUnknownOption) {
  write("scene.toml", kScene);
  const Outcome r = run("hfdem-mesh", "scene.toml -o model.h5 --bogus-option");
  expect_one_line_failure(r, "hfdem-mesh", "--bogus-option");
  EXPECT_FALSE(fs::exists(path("model.h5")));
}

TEST_F(Cli, MeshSetOverridesAnyKeyValidatedAsInTheFile) {
  write("scene.toml", kScene);
  auto triangles = [](const std::string& out) {
    const std::size_t at = out.find("triangles ");
    return at == std::string::npos ? -1 : std::atoi(out.c_str() + at + 10);
  };
  Outcome r = run("hfdem-mesh", "scene.toml -o model.h5");
  ASSERT_EQ(r.rc, 0) << r.err;
  const int base = triangles(r.out);
  r = run("hfdem-mesh", "scene.toml -o model.h5 --set mesh.size=0.25 --set rock.permeability=2e-12");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_GT(triangles(r.out), 3 * base);  // half the size: about four times the triangles
  // Validated as in the file, named by key; a bad override leaves no model.
  fs::remove(path("model.h5"));
  r = run("hfdem-mesh", "scene.toml -o model.h5 --set rock.porosity=0");
  expect_one_line_failure(r, "hfdem-mesh", "scene.toml: rock.porosity:");
  r = run("hfdem-mesh", "scene.toml -o model.h5 --set rock.colour=1");
  expect_one_line_failure(r, "hfdem-mesh", "rock.colour: unknown key");
  r = run("hfdem-mesh", "scene.toml -o model.h5 --set fracture[0].aperture=1e-4");
  expect_one_line_failure(r, "hfdem-mesh", "--set fracture[0].aperture: the scene has 0 [[fracture]] entries");
  r = run("hfdem-mesh", "scene.toml -o model.h5 --set rock.porosity");
  expect_one_line_failure(r, "hfdem-mesh", "--set: expected KEY=VALUE");
  EXPECT_FALSE(fs::exists(path("model.h5")));
}

TEST_F(Cli, MeshRefusesTooManyTrianglesBeforeMeshingAndTheKeyRaisesTheCap) {
  auto scene = [](const std::string& mesh) {
    std::string s = kScene;
    return s.replace(s.find("size = 0.5"), 10, mesh);
  };
  // About 9e10 triangles: refused at once with the estimate (gmsh is never started).
  write("huge.toml", scene("size = 1e-5"));
  Outcome r = run("hfdem-mesh", "huge.toml -o model.h5");
  expect_one_line_failure(r, "hfdem-mesh", "huge.toml: mesh.size:");
  EXPECT_THAT(r.err, HasSubstr("mesh.max_triangles = 1e+07"));
  EXPECT_THAT(r.err, HasSubstr("9.2"));  // the estimate, 9.2e10
  EXPECT_FALSE(fs::exists(path("model.h5")));
  // About 3700 triangles at 0.05 m: above a cap of 1000, below one of 1e4.
  write("capped.toml", scene("size = 0.05\nmax_triangles = 1000"));
  r = run("hfdem-mesh", "capped.toml -o model.h5");
  expect_one_line_failure(r, "hfdem-mesh", "mesh.max_triangles = 1e+03");
  write("raised.toml", scene("size = 0.05\nmax_triangles = 1e4"));
  r = run("hfdem-mesh", "raised.toml -o model.h5 --quiet");
  EXPECT_EQ(r.rc, 0) << r.err;
}

// ---- hfdem-solve ------------------------------------------------------------------------------

TEST_F(Cli, SolveMissingModel) {
  const Outcome r = run("hfdem-solve", "no_such_model.h5 -o results.h5");
  expect_one_line_failure(r, "hfdem-solve", "no_such_model.h5");
  EXPECT_FALSE(fs::exists(path("results.h5")));
}

TEST_F(Cli, SolveTextFileAsModel) {
  write("model.h5", kTextFile);
  const Outcome r = run("hfdem-solve", "model.h5 -o results.h5");
  expect_one_line_failure(r, "hfdem-solve", "model.h5");
  EXPECT_FALSE(fs::exists(path("results.h5")));
}

TEST_F(Cli, SolveResultsFileAsModel) {
  make_model();
  ASSERT_EQ(run("hfdem-solve", "model.h5 -o results.h5 --quiet --threads 1").rc, 0);
  const Outcome r = run("hfdem-solve", "results.h5 -o again.h5");
  expect_one_line_failure(r, "hfdem-solve", "results.h5");
  EXPECT_FALSE(fs::exists(path("again.h5")));
}

// The error itself is right, but a "critical step" info line precedes it (see the report).
TEST_F(Cli, SolveUnwritableOutputIsOneLine) {
  make_model();
  const Outcome r = run("hfdem-solve", "model.h5 -o no_such_dir/results.h5");
  expect_one_line_failure(r, "hfdem-solve", "no_such_dir/results.h5");
}

TEST_F(Cli, SolveRefusesMoreOutputsThanMaxOutputsBeforeAnyWork) {
  auto scene = [](const std::string& time) {
    std::string s = kScene;
    return s.replace(s.find("[time]"), std::string::npos, "[time]\n" + time);
  };
  // 1e-12 s between outputs up to 5 s: 5e12 outputs, refused with no results file.
  write("many.toml", scene("end = 5.0\noutput_interval = 1e-12\n"));
  ASSERT_EQ(run("hfdem-mesh", "many.toml -o many.h5 --quiet").rc, 0);
  Outcome r = run("hfdem-solve", "many.h5 -o results.h5");
  expect_one_line_failure(r, "hfdem-solve", "many.h5: time.output_interval:");
  EXPECT_THAT(r.err, HasSubstr("time.max_outputs = 1e+04"));
  EXPECT_FALSE(fs::exists(path("results.h5")));
  // 11 outputs: above a cap of 5, within one of 11.
  write("capped.toml", scene("end = 5.0\noutput_interval = 0.5\nmax_outputs = 5\n"));
  ASSERT_EQ(run("hfdem-mesh", "capped.toml -o capped.h5 --quiet").rc, 0);
  r = run("hfdem-solve", "capped.h5 -o results.h5");
  expect_one_line_failure(r, "hfdem-solve", "makes 11 outputs");
  write("raised.toml", scene("end = 5.0\noutput_interval = 0.5\nmax_outputs = 11\n"));
  ASSERT_EQ(run("hfdem-mesh", "raised.toml -o raised.h5 --quiet").rc, 0);
  r = run("hfdem-solve", "raised.h5 -o results.h5 --quiet");
  EXPECT_EQ(r.rc, 0) << r.err;
}

// Needs a small file system: a 1 MB tmpfs, mounted where the test may (root); skipped elsewhere.
TEST_F(Cli, SolveRefusesOutputsThatWouldNotFitOnTheDisk) {
  const fs::path small = path("small");
  fs::create_directory(small);
  if (std::system(("mount -t tmpfs -o size=1M tmpfs " + q(small.string()) + " 2>/dev/null").c_str()) != 0)
    GTEST_SKIP() << "cannot mount a small tmpfs here";
  std::string s = kScene;
  s.replace(s.find("[time]"), std::string::npos, "[time]\nend = 5.0\noutput_interval = 0.05\n");
  s.replace(s.find("size = 0.5"), 10, "size = 0.02");
  write("disk.toml", s);
  const bool meshed = run("hfdem-mesh", "disk.toml -o disk.h5 --quiet").rc == 0;
  const Outcome r = run("hfdem-solve", "disk.h5 -o small/results.h5");
  const bool left = fs::exists(small / "results.h5") || fs::exists(small / "results.h5.tmp");
  std::system(("umount " + q(small.string())).c_str());
  ASSERT_TRUE(meshed);
  expect_one_line_failure(r, "hfdem-solve", "GB free in small");
  EXPECT_FALSE(left);
}

TEST_F(Cli, SolveVersionNamesCpuBackend) {
  const Outcome r = run("hfdem-solve", "--version");
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_THAT(r.out, StartsWith("hfdem-solve "));
  EXPECT_THAT(r.out, HasSubstr("cpu"));
}

TEST_F(Cli, SolveUnknownOption) {
  make_model();
  const Outcome r = run("hfdem-solve", "model.h5 -o results.h5 --bogus-option");
  expect_one_line_failure(r, "hfdem-solve", "--bogus-option");
  EXPECT_FALSE(fs::exists(path("results.h5")));
}

TEST_F(Cli, SolveBadBackendValue) {
  make_model();
  const Outcome r = run("hfdem-solve", "model.h5 -o results.h5 --backend opencl");
  expect_one_line_failure(r, "hfdem-solve", "--backend");
  EXPECT_THAT(r.err, HasSubstr("opencl"));
  EXPECT_FALSE(fs::exists(path("results.h5")));
}

// ---- hfdem-post -------------------------------------------------------------------------------

TEST_F(Cli, PostLineMissingResults) {
  const Outcome r = run("hfdem-post", "line no_such_results.h5" + kLineArgs + " -o line.csv");
  expect_one_line_failure(r, "hfdem-post", "no_such_results.h5");
  EXPECT_FALSE(fs::exists(path("line.csv")));
}

TEST_F(Cli, PostLineTextFileAsResults) {
  write("results.h5", kTextFile);
  const Outcome r = run("hfdem-post", "line results.h5" + kLineArgs + " -o line.csv");
  expect_one_line_failure(r, "hfdem-post", "results.h5");
  EXPECT_FALSE(fs::exists(path("line.csv")));
}

TEST_F(Cli, PostLineModelFileAsResults) {
  make_model();
  const Outcome r = run("hfdem-post", "line model.h5" + kLineArgs + " -o line.csv");
  expect_one_line_failure(r, "hfdem-post", "model.h5");
  EXPECT_FALSE(fs::exists(path("line.csv")));
}

TEST_F(Cli, PostVtkMissingResults) {
  const Outcome r = run("hfdem-post", "vtk no_such_results.h5 -o vtk");
  expect_one_line_failure(r, "hfdem-post", "no_such_results.h5");
  EXPECT_FALSE(fs::exists(path("vtk")));
}

TEST_F(Cli, PostVtkTextFileAsResults) {
  write("results.h5", kTextFile);
  const Outcome r = run("hfdem-post", "vtk results.h5 -o vtk");
  expect_one_line_failure(r, "hfdem-post", "results.h5");
  EXPECT_FALSE(fs::exists(path("vtk")));
}

TEST_F(Cli, PostVtkModelFileAsResults) {
  make_model();
  const Outcome r = run("hfdem-post", "vtk model.h5 -o vtk");
  expect_one_line_failure(r, "hfdem-post", "model.h5");
  EXPECT_FALSE(fs::exists(path("vtk")));
}

TEST_F(Cli, PostUnknownOption) {
  make_model();
  const Outcome r = run("hfdem-post", "line model.h5 --bogus-option 1");
  expect_one_line_failure(r, "hfdem-post", "--bogus-option");
}

TEST_F(Cli, PostUnknownSubcommand) {
  const Outcome r = run("hfdem-post", "bogus-subcommand results.h5");
  expect_one_line_failure(r, "hfdem-post", "bogus-subcommand");
}

// ---- end to end -------------------------------------------------------------------------------

TEST_F(Cli, MeshSolvePostLineEndToEnd) {
  make_model();
  const Outcome s = run("hfdem-solve", "model.h5 -o results.h5 --threads 1");
  ASSERT_EQ(s.rc, 0) << s.err;
  ASSERT_TRUE(fs::exists(path("results.h5")));
  const Outcome p = run("hfdem-post", "line results.h5" + kLineArgs + " --samples 21 -o line.csv");
  ASSERT_EQ(p.rc, 0) << p.err;
  EXPECT_THAT(leftover_tmp(), ::testing::IsEmpty());

  const auto rows = lines_of(slurp(path("line.csv")));
  ASSERT_EQ(rows.size(), 22u);  // header + 21 samples
  EXPECT_EQ(rows[0], "s,x,y,value");
  for (std::size_t i = 1; i < rows.size(); ++i) {
    double s = 0, x = 0, y = 0, v = 0;
    char tail = 0;
    ASSERT_EQ(std::sscanf(rows[i].c_str(), "%lf,%lf,%lf,%lf%c", &s, &x, &y, &v, &tail), 4) << rows[i];
    EXPECT_NEAR(x, 0.1 * (i - 1), 1e-12);
    EXPECT_DOUBLE_EQ(y, 1.0);
    EXPECT_NEAR(s, x, 1e-12);
    // Between the boundary pressures (maximum principle) ...
    EXPECT_GE(v, 0.0) << rows[i];
    EXPECT_LE(v, 1000.0) << rows[i];
    // ... and, with no fracture and no-flow top and bottom, the steady field is linear in x.
    EXPECT_NEAR(v, 1000.0 * (1 - x / 2), 1.0) << rows[i];
  }
}

// ---- hfdem-post on mechanics results ----------------------------------------------------------

TEST_F(Cli, PostLoadsEndToEnd) {
  make_mech_results();
  const Outcome p = run("hfdem-post", "loads mech.h5 -o loads.csv");
  ASSERT_EQ(p.rc, 0) << p.err;
  EXPECT_THAT(leftover_tmp(), ::testing::IsEmpty());
  const auto rows = lines_of(slurp(path("loads.csv")));
  ASSERT_EQ(rows.size(), 1u + 3 * 2);  // header + 3 outputs (0, 1e-4, 2e-4) x 2 boundary entries
  EXPECT_EQ(rows[0], "time,boundary,fx,fy");
  for (std::size_t i = 1; i < rows.size(); ++i) {
    double t = 0, fx = 0, fy = 0;
    int b = -1;
    char tail = 0;
    ASSERT_EQ(std::sscanf(rows[i].c_str(), "%lf,%d,%lf,%lf%c", &t, &b, &fx, &fy, &tail), 4) << rows[i];
    EXPECT_NEAR(t, 1e-4 * ((i - 1) / 2), 1e-15) << rows[i];
    EXPECT_EQ(b, static_cast<int>((i - 1) % 2)) << rows[i];
    if (i <= 2) {
      EXPECT_EQ(fx, 0.0) << rows[i];  // initial state: no reaction
    }
    if (b == 0) {
      EXPECT_EQ(fy, 0.0) << rows[i];  // left only fixes x
    }
  }
  // The bar is pulled to the right: the right support pulls (fx > 0) by the last output.
  double t = 0, fx = 0, fy = 0;
  int b = -1;
  ASSERT_EQ(std::sscanf(rows.back().c_str(), "%lf,%d,%lf,%lf", &t, &b, &fx, &fy), 4);
  EXPECT_EQ(b, 1);
  EXPECT_GT(fx, 0.0);
}

TEST_F(Cli, PostQuasiStaticListsTheRegimesStatePerOutputAndInfoTheSummary) {
  make_mech_results();
  const Outcome p = run("hfdem-post", "quasi-static mech.h5 -o qs.csv");
  ASSERT_EQ(p.rc, 0) << p.err;
  const auto rows = lines_of(slurp(path("qs.csv")));
  ASSERT_EQ(rows.size(), 1u + 3);  // header + 3 outputs
  EXPECT_EQ(rows[0], "time,mass_damping,omega1,unbalanced_force_ratio,kinetic_energy_ratio");
  double t = 0, c = 0, w = 0, ratio = 0, ke = 0;
  ASSERT_EQ(std::sscanf(rows.back().c_str(), "%lf,%lf,%lf,%lf,%lf", &t, &c, &w, &ratio, &ke), 5) << rows.back();
  EXPECT_NEAR(t, 2e-4, 1e-15);
  EXPECT_GT(c, 0.0);  // the adaptive damping is on
  const Outcome i = run("hfdem-post", "info mech.h5");
  ASSERT_EQ(i.rc, 0) << i.err;
  EXPECT_THAT(i.out, ::testing::HasSubstr("summary: status \"completed\""));
  EXPECT_THAT(i.out, ::testing::HasSubstr("kinetic_energy_ratio"));
}

TEST_F(Cli, PostQuasiStaticWithoutTheRegimesStateIsOneLine) {
  make_flow_results();
  const Outcome r = run("hfdem-post", "quasi-static results.h5 -o qs.csv");
  expect_one_line_failure(r, "hfdem-post", "no quasi_static_state");
  EXPECT_FALSE(fs::exists(path("qs.csv")));
}

TEST_F(Cli, PostLoadsWithoutMechanicsIsOneLine) {
  make_flow_results();
  const Outcome r = run("hfdem-post", "loads results.h5 -o loads.csv");
  expect_one_line_failure(r, "hfdem-post", "no mechanics");
  EXPECT_FALSE(fs::exists(path("loads.csv")));
}

TEST_F(Cli, PostProbeDisplacementFollowsThePulledSide) {
  make_mech_results();
  const Outcome p = run("hfdem-post", "probe mech.h5 --at 1,0.1 --field displacement_x");
  ASSERT_EQ(p.rc, 0) << p.err;
  const auto rows = lines_of(p.out);
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0], "time,value");
  for (std::size_t i = 1; i < rows.size(); ++i) {
    double t = 0, v = 0;
    ASSERT_EQ(std::sscanf(rows[i].c_str(), "%lf,%lf", &t, &v), 2) << rows[i];
    EXPECT_NEAR(v, 0.5 * t, 1e-9) << rows[i];  // prescribed velocity 0.5 m/s on the right side
  }
  const Outcome l = run("hfdem-post", "line mech.h5 --from 0,0.1 --to 1,0.1 --field stress_xx --samples 5");
  ASSERT_EQ(l.rc, 0) << l.err;
  ASSERT_EQ(lines_of(l.out).size(), 6u);
  EXPECT_THAT(l.out, ::testing::Not(HasSubstr("nan")));
}

TEST_F(Cli, PostFieldErrorsNameTheFieldAndListThePresentOnes) {
  make_mech_results();
  const Outcome u = run("hfdem-post", "line mech.h5 --from 0,0.1 --to 1,0.1 --field bogus -o line.csv");
  expect_one_line_failure(u, "hfdem-post", "unknown field 'bogus'");
  EXPECT_THAT(u.err, HasSubstr("displacement_x"));
  EXPECT_FALSE(fs::exists(path("line.csv")));
  const Outcome a = run("hfdem-post", "probe mech.h5 --at 0.5,0.1 --field pore_pressure");
  expect_one_line_failure(a, "hfdem-post", "'pore_pressure' is not in these results");
  EXPECT_THAT(a.err, HasSubstr("stress_xx"));
  const Outcome s = run("hfdem-post", "probe mech.h5 --at 0.5,0.1 --field boundary_force");
  expect_one_line_failure(s, "hfdem-post", "cannot be sampled at a point");
}

TEST_F(Cli, PostInfoAndVtkOnMechanicsResults) {
  make_mech_results();
  const Outcome i = run("hfdem-post", "info mech.h5");
  ASSERT_EQ(i.rc, 0) << i.err;
  EXPECT_THAT(i.out, HasSubstr("mechanics fields: displacement_x (per triangle corner, m)"));
  EXPECT_THAT(i.out, HasSubstr("broken joints at the last output (t = 0.0002 s): "));
  EXPECT_THAT(i.out, HasSubstr("mechanical boundary entries: 0 1"));
  const Outcome v = run("hfdem-post", "vtk mech.h5 -o vtk");
  ASSERT_EQ(v.rc, 0) << v.err;
  EXPECT_TRUE(fs::exists(path("vtk/results.pvd")));
  EXPECT_TRUE(fs::exists(path("vtk/results_000002.vtu")));
  EXPECT_THAT(slurp(path("vtk/results_000002.vtu")), HasSubstr("Name=\"displacement\" NumberOfComponents=\"3\""));
  EXPECT_THAT(leftover_tmp(), ::testing::IsEmpty());
}
