// CPU vs CUDA on the same model (skips without a GPU), and bitwise reruns on each backend.
// Built without gmsh/CGAL/VTK so the binary can be carried to a GPU machine with few libraries.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "backend/array.hpp"
#include "grid_model.hpp"
#include "temp_dir.hpp"
#include "h5file.hpp"
#include "run_options.hpp"
#include "schema.hpp"
#include "simulation.hpp"

using namespace hfdem;

namespace {
const char* kScene =
    "[domain]\nrectangle = [0.0, 0.0, 2.0, 2.0]\n[mesh]\nsize = 0.1\n[physics]\npore_flow = true\n"
    "[rock]\npermeability = 1e-12\nporosity = 0.2\n"
    "[[fracture]]\nfrom = [1.0, 0.5]\nto = [1.0, 1.5]\nflow = \"impervious\"\n"
    "[[boundary]]\nside = \"left\"\npore_pressure = 1000.0\n[[boundary]]\nside = \"right\"\npore_pressure = 0.0\n"
    "[time]\nend = 0.05\noutput_interval = 0.025\n";

const char* kMixedScene =
    "[domain]\nrectangle = [0.0, 0.0, 2.0, 2.0]\n[mesh]\nsize = 0.1\n[physics]\npore_flow = true\n"
    "fracture_flow = true\n[rock]\npermeability = 1e-12\nporosity = 0.2\n"
    "[[fracture]]\nfrom = [1.0, 0.5]\nto = [1.0, 1.5]\naperture = 1e-4\nexchange_coefficient = 1e-7\n"
    "[[boundary]]\nside = \"left\"\npore_pressure = 1000.0\n[[boundary]]\nside = \"right\"\npore_pressure = 0.0\n"
    "[time]\nend = 0.02\noutput_interval = 0.01\n";

std::vector<double> last_field(const std::string& path, const char* field) {
  h5::Handle f = h5::open_read(path);
  h5::Handle s = h5::open_group(f.id(), schema::kSeries, path);
  const long long n = h5::get_int(s.id(), "count", path);
  char g[32];
  std::snprintf(g, sizeof g, "%06lld", n - 1);
  h5::Handle grp = h5::open_group(s.id(), g, path);
  return h5::read<double>(grp.id(), field, path);
}

std::vector<double> last_pressure(const std::string& path) { return last_field(path, schema::kPorePressure); }

struct Case {
  Model m;
  std::string dir;
  RunOptions o;
};
Case make_case(int n, const char* scene = kScene) {
  Case c;
  c.m = test::grid_model(scene, n, n, n / 2, n / 4, 3 * n / 4);
  c.dir = test::temp_dir();
  c.o.model_path = c.dir + "/model.h5";
  c.o.quiet = true;
  write_model(c.o.model_path, c.m);
  return c;
}
}  // namespace

TEST(Backends, GridModelHasTheSplitOfItsFracture) {
  const Case c = make_case(20);
  // A vertical fracture over 10 rows has 11 vertices; its 2 tips stay shared: 9 split nodes.
  EXPECT_EQ(c.m.n_split(), 9);
  EXPECT_EQ(c.m.n_fsegs(), 10);
}

TEST(Backends, CpuRerunIsBitwiseIdentical) {
  Case c = make_case(40);
  c.o.results_path = c.dir + "/a.h5";
  run_cpu(c.m, c.o);
  c.o.results_path = c.dir + "/b.h5";
  run_cpu(c.m, c.o);
  EXPECT_EQ(last_pressure(c.dir + "/a.h5"), last_pressure(c.dir + "/b.h5"));
}

TEST(Backends, CudaMatchesCpuAndRerunsBitwise) {
  if (!cuda_available()) GTEST_SKIP() << "no CUDA device (or built without CUDA)";
  Case c = make_case(200);
  c.o.results_path = c.dir + "/cpu.h5";
  const RunReport rc = run_cpu(c.m, c.o);
  c.o.results_path = c.dir + "/cuda.h5";
  const RunReport rg = run_cuda(c.m, c.o);
  c.o.results_path = c.dir + "/cuda2.h5";
  run_cuda(c.m, c.o);
  EXPECT_EQ(rc.steps, rg.steps);
  const auto a = last_pressure(c.dir + "/cpu.h5"), b = last_pressure(c.dir + "/cuda.h5");
  ASSERT_EQ(a.size(), b.size());
  double worst = 0;
  for (std::size_t k = 0; k < a.size(); ++k) worst = std::fmax(worst, std::fabs(a[k] - b[k]) / 1000.0);
  std::printf("CUDA vs CPU on %s: %d triangles, %lld steps, max |p_cuda - p_cpu| / 1000 Pa = %.3e\n",
              cuda_device_name(), c.m.n_triangles(), rc.steps, worst);
  EXPECT_LT(worst, 1e-9);
  EXPECT_EQ(b, last_pressure(c.dir + "/cuda2.h5"));  // GPU rerun: bitwise
}

TEST(Backends, CudaMatchesCpuWithFractureFlowAndExchange) {
  if (!cuda_available()) GTEST_SKIP() << "no CUDA device (or built without CUDA)";
  Case c = make_case(100, kMixedScene);
  c.o.results_path = c.dir + "/cpu.h5";
  const RunReport rc = run_cpu(c.m, c.o);
  c.o.results_path = c.dir + "/cuda.h5";
  const RunReport rg = run_cuda(c.m, c.o);
  EXPECT_EQ(rc.steps, rg.steps);
  double worst = 0;
  for (const char* f : {schema::kPorePressure, schema::kFracturePressure}) {
    const auto a = last_field(c.dir + "/cpu.h5", f), b = last_field(c.dir + "/cuda.h5", f);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k) worst = std::fmax(worst, std::fabs(a[k] - b[k]) / 1000.0);
  }
  std::printf("CUDA vs CPU with fracture flow on %s: %d triangles, %d fracture nodes, %lld steps, max diff / 1000 Pa "
              "= %.3e\n", cuda_device_name(), c.m.n_triangles(), c.m.n_fnodes(), rc.steps, worst);
  EXPECT_LT(worst, 1e-9);
}

namespace {
// A bar pulled fast enough that joints soften and break within 1000 steps; a pre-existing fracture in it.
const char* kMechScene =
    "[domain]\nrectangle = [0.0, 0.0, 2.0, 0.5]\n[mesh]\nsize = 0.05\n[physics]\nmechanics = true\nfracturing = true\n"
    "[rock]\nyoung_modulus = 10e9\npoisson_ratio = 0.2\ntensile_strength = 2e5\ncohesion = 1e6\n"
    "fracture_energy_I = 2.0\nfracture_energy_II = 10.0\n[in_situ_stress]\nx = 1e5\ny = 2e5\n"
    "[[fracture]]\nfrom = [1.0, 0.1]\nto = [1.0, 0.4]\nflow = \"impervious\"\n"
    "[[boundary]]\nside = \"left\"\nfix_x = true\n[[boundary]]\nside = \"right\"\nvelocity = [2.0, 0.1]\n"
    "[time]\nend = 1.0\noutput_interval = 1.0\n";
}  // namespace

TEST(Backends, CudaMatchesCpuForMechanicsAfter1000Steps) {
  if (!cuda_available()) GTEST_SKIP() << "no CUDA device (or built without CUDA)";
  Model m = test::grid_model(kMechScene, 160, 40, 80, 8, 32);
  const std::string dir = test::temp_dir();
  RunOptions o;
  o.model_path = dir + "/model.h5";
  o.quiet = true;
  o.max_steps = 1000;
  write_model(o.model_path, m);
  o.results_path = dir + "/cpu.h5";
  run_cpu(m, o);
  o.results_path = dir + "/cuda.h5";
  run_cuda(m, o);
  double worst = 0, scale = 0;
  for (const char* f : {schema::kDisplacementX, schema::kDisplacementY}) {
    const auto a = last_field(dir + "/cpu.h5", f), b = last_field(dir + "/cuda.h5", f);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k) {
      worst = std::fmax(worst, std::fabs(a[k] - b[k]));
      scale = std::fmax(scale, std::fabs(a[k]));
    }
  }
  const auto da = last_field(dir + "/cpu.h5", schema::kDamage), db = last_field(dir + "/cuda.h5", schema::kDamage);
  int broken_a = 0, broken_b = 0;
  for (std::size_t j = 0; j < da.size(); ++j) {
    broken_a += da[j] >= 1;
    broken_b += db[j] >= 1;
  }
  std::printf("CUDA vs CPU mechanics on %s: %d triangles, 1000 steps, max |u_cuda - u_cpu| / max |u| = %.3e, "
              "broken joints %d / %d\n", cuda_device_name(), m.n_triangles(), worst / scale, broken_a, broken_b);
  EXPECT_LT(worst / scale, 1e-9);
  EXPECT_EQ(broken_a, broken_b);
  EXPECT_GT(broken_a, 0);
}

TEST(Backends, CpuMechanicsBreaksJointsInTheCudaComparisonModel) {
  // The model of the CUDA comparison does fracture on the CPU (so the GPU test compares breakage).
  Model m = test::grid_model(kMechScene, 160, 40, 80, 8, 32);
  const std::string dir = test::temp_dir();
  RunOptions o = test::written_model(m, dir);
  o.max_steps = 1000;
  run_cpu(m, o);
  const auto d = last_field(o.results_path, schema::kDamage);
  int broken = 0, preexisting = 0;
  for (std::size_t j = 0; j < d.size(); ++j) {
    broken += d[j] >= 1 && m.joint_kind[j] == 0;
    preexisting += m.joint_kind[j] == 1;
  }
  EXPECT_GT(broken, 0);
  EXPECT_EQ(preexisting, 24);
}

// Parity on model files made by hfdem-mesh (junctions, growth, every module): HFDEM_PARITY_MODELS lists
// them (comma-separated), HFDEM_PARITY_STEPS caps the steps (default 2000). Without fracturing every
// field of the last output must agree to 1e-9 of its largest magnitude. With fracturing a joint that
// reaches its strength within the last bits may break a step earlier on one backend (a last-bit
// difference: measured to remain with FMA contraction off, so libm against CUDA's math functions or a
// sum's order), and the runs part from there: the same joints must have broken and both must
// hold the same fluid (the injected volume), and the field differences are reported. Skips without a
// GPU or without models.
TEST(Backends, CudaMatchesCpuOnModelFiles) {
  if (!cuda_available()) GTEST_SKIP() << "no CUDA device (or built without CUDA)";
  const char* list = std::getenv("HFDEM_PARITY_MODELS");
  if (!list || !*list) GTEST_SKIP() << "HFDEM_PARITY_MODELS is not set";
  const char* steps = std::getenv("HFDEM_PARITY_STEPS");
  std::string all = list;
  for (std::size_t start = 0; start < all.size();) {
    std::size_t end = all.find(',', start);
    if (end == std::string::npos) end = all.size();
    const std::string path = all.substr(start, end - start);
    start = end + 1;
    const Model m = read_model_file(path);
    const std::string dir = test::temp_dir();
    RunOptions o;
    o.model_path = path;
    o.quiet = true;
    o.steady_route = "explicit";
    o.max_steps = steps ? std::atoll(steps) : 2000;
    o.results_path = dir + "/cpu.h5";
    const RunReport rc = run_cpu(m, o);
    o.results_path = dir + "/cuda.h5";
    const RunReport rg = run_cuda(m, o);
    EXPECT_EQ(rc.steps, rg.steps) << path;
    h5::Handle f = h5::open_read(dir + "/cpu.h5");
    h5::Handle s = h5::open_group(f.id(), schema::kSeries, path);
    char g[32];
    std::snprintf(g, sizeof g, "%06lld", h5::get_int(s.id(), "count", path) - 1);
    h5::Handle grp = h5::open_group(s.id(), g, path);
    double worst = 0;
    std::string worst_field;
    for (const char* name : {schema::kPorePressure, schema::kFracturePressure, schema::kAperture, schema::kFractureFluid,
                             schema::kDisplacementX, schema::kDisplacementY, schema::kVelocityX, schema::kVelocityY,
                             schema::kStressXX, schema::kStressYY, schema::kStressXY, schema::kDamage,
                             schema::kBreakTime, schema::kJointWork, schema::kBoundaryForce}) {
      if (!h5::exists(grp.id(), name)) continue;
      const auto a = last_field(dir + "/cpu.h5", name), b = last_field(dir + "/cuda.h5", name);
      ASSERT_EQ(a.size(), b.size()) << path << " " << name;
      double d = 0, scale = 0;
      for (std::size_t k = 0; k < a.size(); ++k) {
        if (std::isnan(a[k]) && std::isnan(b[k])) continue;
        d = std::fmax(d, std::fabs(a[k] - b[k]));
        scale = std::fmax(scale, std::fabs(a[k]));
      }
      const double rel = scale > 0 ? d / scale : d;
      std::printf("  %s %s: max diff / max |cpu| = %.3e\n", path.c_str(), name, rel);
      if (rel > worst) worst = rel, worst_field = name;
    }
    std::printf("CUDA vs CPU on %s (%s): %d triangles, %d fracture nodes, %d junctions, %lld steps: worst %.3e (%s)\n",
                path.c_str(), cuda_device_name(), m.n_triangles(), m.n_fnodes(), m.n_rule_junctions(), rc.steps, worst,
                worst_field.c_str());
    if (!m.params.physics.fracturing) {
      EXPECT_LT(worst, 1e-9) << path << ": " << worst_field;
      continue;
    }
    const auto da = last_field(dir + "/cpu.h5", schema::kDamage), db = last_field(dir + "/cuda.h5", schema::kDamage);
    for (std::size_t j = 0; j < da.size(); ++j) EXPECT_EQ(da[j] >= 1, db[j] >= 1) << path << ": joint " << j;
    if (h5::exists(grp.id(), schema::kFractureFluid)) {
      double fa = 0, fb = 0;
      for (double v : last_field(dir + "/cpu.h5", schema::kFractureFluid)) fa += v;
      for (double v : last_field(dir + "/cuda.h5", schema::kFractureFluid)) fb += v;
      EXPECT_NEAR(fb, fa, 1e-9 * std::fabs(fa)) << path << ": fluid held";
    }
  }
}
