// A stopped run continued with --restart gives the same answer as an unbroken run.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>

#include "fixtures.hpp"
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
    "fracture_flow = true\n[rock]\npermeability = 1e-12\nporosity = 0.2\n"
    "[[fracture]]\nfrom = [1.0, 0.5]\nto = [1.0, 1.5]\naperture = 1e-4\nexchange_coefficient = 1e-7\n"
    "[[boundary]]\nside = \"left\"\npore_pressure = 1000.0\n[[boundary]]\nside = \"right\"\npore_pressure = 0.0\n"
    "[time]\nend = 0.002\noutput_interval = 0.00047\n";

/// A field of the last output of a results file.
std::vector<double> last(const std::string& path, const char* name) {
  h5::Handle f = h5::open_read(path);
  h5::Handle g = h5::open_group(f.id(), schema::kSeries, path);
  char out[32];
  std::snprintf(out, sizeof out, "%06lld", h5::get_int(g.id(), "count", path) - 1);
  h5::Handle o = h5::open_group(g.id(), out, path);
  return h5::read<double>(o.id(), name, path);
}

struct Series {
  std::vector<double> times;
  std::vector<std::vector<double>> pore, frac;
  std::string status;
};
Series read_series(const std::string& path) {
  Series s;
  h5::Handle f = h5::open_read(path);
  h5::Handle g = h5::open_group(f.id(), schema::kSeries, path);
  const long long n = h5::get_int(g.id(), "count", path);
  for (long long i = 0; i < n; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "%06lld", i);
    h5::Handle o = h5::open_group(g.id(), name, path);
    s.times.push_back(h5::get_double(o.id(), "time", path));
    s.pore.push_back(h5::read<double>(o.id(), schema::kPorePressure, path));
    s.frac.push_back(h5::read<double>(o.id(), schema::kFracturePressure, path));
  }
  h5::Handle sm = h5::open_group(f.id(), schema::kSummary, path);
  s.status = h5::get_string(sm.id(), "status", path);
  return s;
}

/// Runs `m` unbroken, then stopped after a fraction 1 / `part` of its steps (+ 7) and continued with --restart; returns
/// the unbroken, stopped and continued options.
struct Runs {
  RunOptions whole, stopped, continued;
};
Runs run_three_ways(const Model& m, double part) {
  const std::string dir = test::temp_dir();
  Runs r;
  r.whole = test::written_model(m, dir);
  r.whole.results_path = dir + "/unbroken.h5";
  const RunReport whole = run_cpu(m, r.whole);
  EXPECT_EQ(whole.status, "completed");
  r.stopped = r.whole;
  r.stopped.results_path = dir + "/stopped.h5";
  r.stopped.max_steps = static_cast<long long>(whole.steps / part) + 7;  // between two outputs
  EXPECT_TRUE(run_cpu(m, r.stopped).interrupted);
  {
    h5::Handle f = h5::open_read(r.stopped.results_path);
    h5::Handle sm = h5::open_group(f.id(), schema::kSummary, r.stopped.results_path);
    EXPECT_EQ(h5::get_string(sm.id(), "status", r.stopped.results_path), "interrupted");
  }
  r.continued.quiet = true;
  r.continued.results_path = dir + "/continued.h5";
  const Model mr = read_restart(r.stopped.results_path, r.continued);
  EXPECT_EQ(r.continued.restart_step, r.stopped.max_steps);
  const RunReport second = run_cpu(mr, r.continued);
  EXPECT_EQ(second.status, "completed");
  EXPECT_EQ(second.steps, whole.steps);
  return r;
}
}  // namespace

TEST(Restart, StoppedAndContinuedRunEqualsUnbrokenRunBitwise) {
  const Model m = test::grid_model(kScene, 30, 30, 15, 7, 22);
  const Runs r = run_three_ways(m, 3);
  const RunOptions &o = r.whole, &b = r.continued;

  const Series u = read_series(o.results_path), c = read_series(b.results_path);
  // The continued file holds the stop-time output in addition; every regular output matches bitwise.
  ASSERT_EQ(c.times.size(), u.times.size() + 1);
  std::size_t j = 0;
  for (std::size_t i = 0; i < c.times.size(); ++i) {
    if (j < u.times.size() && c.times[i] == u.times[j]) {
      EXPECT_EQ(c.pore[i], u.pore[j]) << "output " << j;
      EXPECT_EQ(c.frac[i], u.frac[j]) << "output " << j;
      ++j;
    }
  }
  EXPECT_EQ(j, u.times.size());

  // A finished run has nothing to continue.
  RunOptions again;
  EXPECT_THROW(read_restart(o.results_path, again), Error);
}

TEST(Restart, QuasiStaticMechanicsContinuesBitwiseWithItsAdaptiveDamping) {
  // The default regime re-estimates its mass damping at the checks: a restart must carry it.
  const char* scene =
      "[domain]\nrectangle = [0.0, 0.0, 1.0, 2.0]\n[mesh]\nsize = 0.1\n[physics]\nmechanics = true\n"
      "[rock]\ndensity = 2500.0\nyoung_modulus = 10e9\npoisson_ratio = 0.25\n"
      "[[boundary]]\nside = \"bottom\"\nfix_y = true\n[[boundary]]\nbox = [-0.01, -0.01, 0.11, 0.01]\nfix_x = true\n"
      "[[boundary]]\nside = \"top\"\ntraction = [0.0, -5e6]\n[time]\nend = 0.01\noutput_interval = 0.002\n";
  const Model m = test::grid_model(scene, 10, 20);
  const Runs r = run_three_ways(m, 2);  // stopped between two checks
  const RunOptions &o = r.whole, &b = r.continued;
  EXPECT_EQ(last(b.results_path, schema::kDisplacementY), last(o.results_path, schema::kDisplacementY));
  EXPECT_EQ(last(b.results_path, schema::kVelocityX), last(o.results_path, schema::kVelocityX));
  EXPECT_EQ(last(b.results_path, schema::kQuasiStatic), last(o.results_path, schema::kQuasiStatic));
  EXPECT_EQ(last(b.results_path, schema::kEnergyState), last(o.results_path, schema::kEnergyState));
}

TEST(Restart, ReleasedImplicitJointsContinueBitwiseFromTheirShifts) {
  // A bar pulled across a weak path: stopped after its joints began to release (intact -> explicit with
  // per-end offsets), the continued run must read the offsets back.
  const char* scene =
      "[domain]\nrectangle = [0.0, 0.0, 1.0, 0.2]\n[mesh]\nsize = 0.05\n[physics]\nmechanics = true\n"
      "fracturing = true\n[rock]\ndensity = 2700.0\nyoung_modulus = 10e9\npoisson_ratio = 0.2\n"
      "tensile_strength = 5e6\ncohesion = 2e7\nfracture_energy_I = 100.0\nfracture_energy_II = 500.0\n"
      "[mechanics]\nmass_damping = 200.0\n"
      "[[fracture_path]]\nfrom = [0.5, 0.0]\nto = [0.5, 0.2]\ntensile_strength = 1e6\nfracture_energy_I = 20.0\n"
      "[[boundary]]\nside = \"left\"\nfix_x = true\n[[boundary]]\nside = \"right\"\nvelocity = [0.005, 0.0]\n"
      "[time]\nend = 0.024\noutput_interval = 1e-3\n";
  const Model m = test::model_from_scene(scene);
  const Runs r = run_three_ways(m, 1.1);  // stopped at ~0.022 s, past the peak
  const auto shift = last(r.stopped.results_path, schema::kJointShift);
  const auto damage = last(r.stopped.results_path, schema::kDamage);
  std::size_t released = 0, broken = 0;
  for (std::size_t j = 0; j < damage.size(); ++j) {
    released += damage[j] > 0;
    broken += damage[j] >= 1;
  }
  std::size_t shifted = 0;
  for (double v : shift) shifted += v != 0;
  std::printf("restart point: %zu joints released, %zu broken, %zu nonzero offsets\n", released, broken, shifted);
  EXPECT_GT(shifted, 0u);  // the restart comes after releases
  // The energy balance's sums too: the stop fell between two checks, so its per-entity sums went with it.
  EXPECT_GT(last(r.stopped.results_path, schema::kEnergyTriangles).size(), 0u);
  for (const char* f : {schema::kDisplacementX, schema::kVelocityY, schema::kDamage, schema::kJointShift,
                        schema::kEnergyState})
    EXPECT_EQ(last(r.continued.results_path, f), last(r.whole.results_path, f)) << f;
}

TEST(Restart, ImplicitFluidWallsContinueBitwiseWithTheirEnergySums) {
  // A closed crack fed under 5 MPa (the stability suite's water-filled crack, 1 ms), stopped between two
  // checks: the wall solve's work summed since the last check (per vertex) must go with the stop, or the
  // continued run's fluid work and energy balance differ from the unbroken run's.
  const char* scene =
      "[domain]\nrectangle = [-6.0, -6.0, 6.0, 6.0]\n[mesh]\nsize = 1.0\nfracture_size = 0.1\n"
      "[physics]\nfracture_flow = true\nmechanics = true\nfracturing = true\n"
      "[fluid]\ndensity = 1000.0\nviscosity = 1.0e-3\nbulk_modulus = 2.2e9\n"
      "[rock]\ndensity = 2700.0\nyoung_modulus = 17.0e9\npoisson_ratio = 0.2\ntensile_strength = 5.0e6\n"
      "cohesion = 2.0e7\nfracture_energy_I = 1000.0\nfracture_energy_II = 1.0e4\n"
      "[in_situ_stress]\nx = 5e6\ny = 5e6\n"
      "[[fracture_path]]\nfrom = [-2.0, 0.0]\nto = [2.0, 0.0]\ntensile_strength = 0.5e6\nfracture_energy_I = 1.0\n"
      "aperture = 1e-6\n[[injection]]\nat = [0.0, 0.0]\nrate = 1e-3\n"
      "[[boundary]]\nside = \"left\"\nfix_x = true\n[[boundary]]\nside = \"right\"\nfix_x = true\n"
      "[[boundary]]\nside = \"top\"\nfix_y = true\n[[boundary]]\nside = \"bottom\"\nfix_y = true\n"
      "[time]\nfracture_flow = \"implicit\"\nend = 0.001\noutput_interval = 0.0004\n";
  const Model m = test::model_from_scene(scene);
  ASSERT_TRUE(m.params.fluid_wall_implicit);
  const Runs r = run_three_ways(m, 2);
  for (const char* f : {schema::kDisplacementX, schema::kFracturePressure, schema::kFractureFluid,
                        schema::kEnergyState})
    EXPECT_EQ(last(r.continued.results_path, f), last(r.whole.results_path, f)) << f;
}
