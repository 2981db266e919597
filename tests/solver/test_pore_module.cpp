// Pore-flow module on real meshes: patch test, convergence to the linear profile, mass balance,
// stability of the reported step, determinism across threads, allocation, CPU vs CUDA.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "backend/array.hpp"
#include "fixtures.hpp"
#include "run_options.hpp"
#include "results.hpp"
#include "simulation.hpp"
#include "run.hpp"

using namespace hfdem;
using namespace hfdem::pore_flow;

namespace {
const char* kLeftRight =
    "[[boundary]]\nside = \"left\"\npore_pressure = 1000.0\n[[boundary]]\nside = \"right\"\npore_pressure = 0.0\n";

struct Setup {
  Model m;
  Setups su;
  PoreSetup& ps = su.pore;
  State<Cpu> st;
};
std::unique_ptr<Setup> setup(const std::string& scene) {
  auto s = std::make_unique<Setup>();
  s->m = test::model_from_scene(scene);
  s->st = make_state<Cpu>(s->m, &s->su);
  return s;
}
void set_pressure(PoreFlowState<Cpu>& p, const std::vector<real>& v) { p.pressure.upload(v); }
void step(PoreFlowState<Cpu>& p, real dt, real rho_g = 0) {
  compute_inflow(Cpu{}, p.triangles(), p.nodes().pressure, p.q_corner.span(), rho_g);
  update_pressure(Cpu{}, p.nodes(), p.q_corner.cspan(), Span<const real>{}, dt);
}
}  // namespace

TEST(PoreFlowModule, LinearFieldIsSteadyPatchTest) {
  // Any linear pressure (with and without gravity) gives zero net inflow at every interior node.
  auto s = setup(test::box_scene(0.2, ""));
  auto& q = *s->st.pore;
  std::vector<real> v(s->m.n_pore());
  for (idx k = 0; k < s->m.n_pore(); ++k) {
    const idx vt = s->m.pore_vertex[k];
    v[k] = 300 + 120 * s->m.vx[vt] - 75 * s->m.vy[vt];
  }
  for (real rho_g : {0.0, 9810.0}) {
    set_pressure(q, v);
    compute_inflow(Cpu{}, q.triangles(), q.nodes().pressure, q.q_corner.span(), rho_g);
    const auto qc = q.q_corner.download();
    for (idx k = 0; k < s->m.n_pore(); ++k) {
      const idx vt = s->m.pore_vertex[k];
      const bool boundary = s->m.vx[vt] < 1e-9 || s->m.vx[vt] > 2 - 1e-9 || s->m.vy[vt] < 1e-9 || s->m.vy[vt] > 2 - 1e-9;
      if (boundary) continue;
      real sum = 0, mag = 0;
      for (idx c = s->m.pore_corner_begin[k]; c < s->m.pore_corner_begin[k + 1]; ++c) {
        sum += qc[s->m.pore_corner[c]];
        mag += std::fabs(qc[s->m.pore_corner[c]]);
      }
      ASSERT_LE(std::fabs(sum), 1e-12 * mag + 1e-30) << "node " << k << " rho_g " << rho_g;
    }
  }
}

TEST(PoreFlowModule, HomogeneousBoxConvergesToLinearProfile) {
  const Model m = test::model_from_scene(test::box_scene(
      0.2, std::string(kLeftRight) + "[time]\nend = 50.0\noutput_interval = 10.0\nsteady = true\nsteady_tolerance = 1e-7\n"));
  const std::string dir = test::temp_dir();
  const RunOptions o = test::written_model(m, dir);
  const RunReport r = run_cpu(m, o);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.status, "steady");
  const post::Results res = post::open_results(o.results_path);
  const auto p = res.field(res.times.size() - 1, "pore_pressure");
  real worst = 0;
  for (idx k = 0; k < m.n_pore(); ++k) worst = std::fmax(worst, std::fabs(p[k] - 1000 * (1 - m.vx[m.pore_vertex[k]] / 2)));
  EXPECT_LT(worst, 1e-3);  // Pa, of a 1000 Pa drop
}

TEST(PoreFlowModule, TwoRocksInSeriesMeetAtTheirInterfacePressure) {
  // [[rock_zone]]: the right half 10 times tighter. Steady, the flux k dp/dx is the same in both halves,
  // so the interface x = 1 sits at p0 k1 / (k1 + k2) and each half is linear.
  const Model m = test::model_from_scene(test::box_scene(
      0.2, std::string(kLeftRight) + "[[rock_zone]]\nbox = [1.0, -1.0, 3.0, 3.0]\npermeability = 1e-13\n"
                                     "[time]\nend = 500.0\noutput_interval = 100.0\nsteady = true\nsteady_tolerance = 1e-7\n"));
  ASSERT_EQ(m.n_zones(), 1);
  const RunOptions o = test::written_model(m, test::temp_dir());
  const RunReport r = run_cpu(m, o);
  EXPECT_EQ(r.status, "steady");
  const post::Results res = post::open_results(o.results_path);
  const auto p = res.field(res.times.size() - 1, "pore_pressure");
  const double pi = 1000 * 1e-12 / (1e-12 + 1e-13);
  real worst = 0;
  for (idx k = 0; k < m.n_pore(); ++k) {
    const double x = m.vx[m.pore_vertex[k]];
    const double ref = x <= 1 ? 1000 + (pi - 1000) * x : pi * (2 - x);
    worst = std::fmax(worst, std::fabs(p[k] - ref));
  }
  std::printf("two rocks in series: interface %.6g Pa, worst node %.3g Pa off the piecewise-linear profile\n", pi, worst);
  EXPECT_LT(worst, 1e-2);  // Pa, of a 1000 Pa drop
}

TEST(PoreFlowModule, ARockZoneStoresWithItsOwnPorosity) {
  // Eq 11 with alpha = 1: M = K_f / n per rock; a node between rocks stores as their volume-weighted sum.
  auto s = setup(test::box_scene(0.25, "[[rock_zone]]\nbox = [1.0, -1.0, 3.0, 3.0]\nporosity = 0.05\n"));
  const Model& m = s->m;
  const double Kf = m.params.fluid_bulk_modulus;
  int inside = 0, outside = 0, between = 0;
  for (idx k = 0; k < m.n_pore(); ++k) {
    const double x = m.vx[m.pore_vertex[k]], M = s->ps.biot_modulus[k];
    if (x > 1 + 1e-9) {
      EXPECT_NEAR(M, Kf / 0.05, 1e-12 * Kf / 0.05) << k;
      ++inside;
    } else if (x < 1 - 1e-9) {
      EXPECT_NEAR(M, Kf / 0.2, 1e-12 * Kf / 0.2) << k;
      ++outside;
    } else {
      EXPECT_TRUE(M > Kf / 0.2 && M < Kf / 0.05) << k;
      ++between;
    }
  }
  EXPECT_GT(inside, 0);
  EXPECT_GT(outside, 0);
  EXPECT_GT(between, 0);
}

TEST(PoreFlowModule, ClosedBoxConservesFluidToRoundOff) {
  auto s = setup(test::box_scene(0.25, "[[fracture]]\nfrom = [0.5, 0.5]\nto = [1.5, 1.5]\nflow = \"impervious\"\n"));
  auto& p = *s->st.pore;
  std::mt19937 g(3);
  std::uniform_real_distribution<real> u(0, 1e4);
  std::vector<real> v(s->m.n_pore());
  for (auto& x : v) x = u(g);
  set_pressure(p, v);
  const real dt = 0.9 * critical_dt(Cpu{}, p.triangles(), p.nodes(), p.q_corner.span(), Span<const real>{}, p.dt_node.span());
  const real before = stored_fluid(Cpu{}, p.nodes());
  for (int i = 0; i < 500; ++i) step(p, dt);
  const real after = stored_fluid(Cpu{}, p.nodes());
  EXPECT_NEAR(after, before, 1e-12 * std::fabs(before));
  // And it did diffuse: the spread fell.
  const auto w = p.pressure.download();
  const auto [lo, hi] = std::minmax_element(w.begin(), w.end());
  EXPECT_LT(*hi - *lo, 0.5e4);
}

TEST(PoreFlowModule, InflowBoundaryStoresExactlyWhatEnters) {
  auto s = setup(test::box_scene(0.25, "[[boundary]]\nside = \"left\"\nnormal_inflow = 1e-6\n"));
  auto& p = *s->st.pore;
  const real dt = 0.9 * critical_dt(Cpu{}, p.triangles(), p.nodes(), p.q_corner.span(), Span<const real>{}, p.dt_node.span());
  const real before = stored_fluid(Cpu{}, p.nodes());
  const int n = 300;
  for (int i = 0; i < n; ++i) step(p, dt);
  const real gained = stored_fluid(Cpu{}, p.nodes()) - before;
  const real entered = 1e-6 * 2.0 * n * dt;  // flux times the 2 m left side
  EXPECT_NEAR(gained, entered, 1e-10 * entered);
}

TEST(PoreFlowModule, ReportedStepIsStableAndNotOverlyConservative) {
  auto s = setup(test::box_scene(0.25, kLeftRight));
  auto& p = *s->st.pore;
  const real dtc = critical_dt(Cpu{}, p.triangles(), p.nodes(), p.q_corner.span(), Span<const real>{}, p.dt_node.span());
  // Largest eigenvalue of the free-node iteration matrix by power iteration on the update itself.
  const idx np = s->m.n_pore();
  std::vector<real> v(np), fixed = s->ps.fixed_value;
  std::mt19937 g(5);
  std::uniform_real_distribution<real> u(-1, 1);
  for (idx k = 0; k < np; ++k) v[k] = s->ps.fixed[k] ? 0 : u(g);
  // Zero boundary values: the update is linear, p <- (I - dt A) p; estimate |lambda(A)|max.
  PoreSetup zero = s->ps;
  std::fill(zero.fixed_value.begin(), zero.fixed_value.end(), 0.0);
  std::fill(zero.initial.begin(), zero.initial.end(), 0.0);
  PoreFlowState<Cpu> z(s->m, zero);
  real lambda = 0;
  const real h = 1.0;  // A p = (p - p_new)/h with h = 1 (linear in h)
  for (int it = 0; it < 400; ++it) {
    real norm = 0;
    for (real x : v) norm += x * x;
    norm = std::sqrt(norm);
    for (real& x : v) x /= norm;
    z.pressure.upload(v);
    step(z, h);
    const auto w = z.pressure.download();
    real dot = 0;
    for (idx k = 0; k < np; ++k) {
      v[k] = v[k] - w[k];  // A v
      dot += v[k] * v[k];
    }
    lambda = std::sqrt(dot);
  }
  const real dt_true = 2 / lambda;
  EXPECT_LE(dtc, dt_true * (1 + 1e-6));
  EXPECT_GE(dtc, 0.3 * dt_true);

  // At 0.9 of the reported step a rough start stays bounded (maximum principle) ...
  std::vector<real> start(np);
  for (idx k = 0; k < np; ++k) start[k] = s->ps.fixed[k] ? s->ps.fixed_value[k] : (k % 2 ? 1000.0 : 0.0);
  set_pressure(p, start);
  for (int i = 0; i < 2000; ++i) step(p, 0.9 * dtc);
  EXPECT_EQ(first_bad_value(Cpu{}, p.pressure.cspan(), 1e6 * s->ps.pressure_scale), -1);
  const auto w = p.pressure.download();
  for (real x : w) {
    EXPECT_GE(x, -1e-9);
    EXPECT_LE(x, 1000 + 1e-9);
  }
  // ... and past the true limit the blow-up detector fires.
  set_pressure(p, start);
  for (int i = 0; i < 2000; ++i) step(p, 1.5 * dt_true);
  EXPECT_GE(first_bad_value(Cpu{}, p.pressure.cspan(), 1e6 * s->ps.pressure_scale), 0);
}

TEST(PoreFlowModule, BlowUpStopsTheRunNamingNodeAndTime) {
  Model m = test::model_from_scene(test::box_scene(0.4, std::string(kLeftRight) + "[time]\nend = 1.0\n"));
  const std::string dir = test::temp_dir();
  const RunOptions o = test::written_model(m, dir);
  // An out-of-contract safety factor (readers reject it above 1) must still be caught by the detector.
  m.params.dt_safety = 3.0;
  try {
    run_cpu(m, o);
    FAIL() << "expected a blow-up";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("pore_flow: pore node"), std::string::npos) << msg;
    EXPECT_NE(msg.find("at t = "), std::string::npos) << msg;
  }
  // The results so far are finalized and readable.
  const post::Results res = post::open_results(o.results_path);
  EXPECT_GE(res.times.size(), 1u);
}

TEST(PoreFlowModule, OneAndTwoThreadsGiveIdenticalResults) {
  auto run_with = [](int threads) {
    set_cpu_threads(threads);
    auto s = setup(test::box_scene(0.1, std::string(kLeftRight) +
                                            "[[fracture]]\nfrom = [1.0, 0.5]\nto = [1.0, 1.5]\nflow = \"impervious\"\n"));
    auto& p = *s->st.pore;
    const real dt = 0.9 * critical_dt(Cpu{}, p.triangles(), p.nodes(), p.q_corner.span(), Span<const real>{}, p.dt_node.span());
    for (int i = 0; i < 300; ++i) step(p, dt);
    std::vector<real> out = p.pressure.download();
    out.push_back(stored_fluid(Cpu{}, p.nodes()));
    out.push_back(dt);
    return out;
  };
  const auto a = run_with(1), b = run_with(2);
  set_cpu_threads(0);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i], b[i]) << "entry " << i;  // bitwise
}

TEST(PoreFlowModule, SeepageOnlySceneAllocatesNoOtherModule) {
  MemoryLedger::reset();
  {
    auto s = setup(test::box_scene(0.25, kLeftRight));
    EXPECT_GT(MemoryLedger::bytes("pore_flow"), 0u);
    EXPECT_EQ(MemoryLedger::bytes("mechanics"), 0u);
    EXPECT_EQ(MemoryLedger::bytes("fracture_flow"), 0u);
    EXPECT_EQ(MemoryLedger::bytes("joints"), 0u);
  }
  EXPECT_EQ(MemoryLedger::bytes("pore_flow"), 0u);  // released with the state
  // A model with no flow module switched on allocates nothing at all.
  Model m = test::model_from_scene(test::box_scene(0.25, kLeftRight));
  m.params.physics.pore_flow = false;
  Setups ps;
  MemoryLedger::reset();
  State<Cpu> st = make_state<Cpu>(m, &ps);
  EXPECT_FALSE(st.pore.has_value());
  EXPECT_EQ(MemoryLedger::peak_host_bytes(), 0u);
}

TEST(PoreFlowModule, SteadyMechanicsRefusesToRun) {
  Model m = test::model_from_scene(test::box_scene(0.5, kLeftRight));
  m.params.physics.mechanics = true;
  m.params.steady = true;  // mechanics runs transient only
  Setups ps;
  try {
    make_state<Cpu>(m, &ps);
    FAIL() << "steady with mechanics should be refused";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("time.steady: mechanics runs transient"), std::string::npos) << e.what();
  }
}

TEST(PoreFlowModule, CudaMatchesCpu) {
  if (!cuda_available()) GTEST_SKIP() << "no CUDA device (or built without CUDA)";
  const Model m = test::model_from_scene(test::box_scene(
      0.05, std::string(kLeftRight) +
                "[[fracture]]\nfrom = [1.0, 0.5]\nto = [1.0, 1.5]\nflow = \"impervious\"\n"
                "[time]\nend = 0.05\noutput_interval = 0.01\n"));
  const std::string dir = test::temp_dir();
  RunOptions o = test::written_model(m, dir);
  o.results_path = dir + "/cpu.h5";
  const RunReport rc = run_cpu(m, o);
  o.results_path = dir + "/cuda.h5";
  const RunReport rg = run_cuda(m, o);
  EXPECT_EQ(rc.steps, rg.steps);
  EXPECT_EQ(rc.dt, rg.dt);
  const post::Results a = post::open_results(dir + "/cpu.h5"), b = post::open_results(dir + "/cuda.h5");
  ASSERT_EQ(a.times.size(), b.times.size());
  real worst = 0;
  for (std::size_t i = 0; i < a.times.size(); ++i) {
    const auto pa = a.field(i, "pore_pressure"), pb = b.field(i, "pore_pressure");
    for (std::size_t k = 0; k < pa.size(); ++k) worst = std::fmax(worst, std::fabs(pa[k] - pb[k]) / 1000.0);
  }
  std::printf("CUDA vs CPU: %lld steps, max |p_cuda - p_cpu| / drop = %.3e on %s\n", rc.steps, worst,
              cuda_device_name());
  EXPECT_LT(worst, 1e-9);
}

TEST(RunLoop, StepsTowardAnOutputAreNeverShorterThanHalfTheStableStepAndLandOnIt) {
  // The run loop's steps toward each output time (run.hpp, step_toward): for outputs at 0.3 to 7.7 stable
  // steps apart, every step lies in [dt / 2, dt] (or is the whole gap, when the gap is below dt) and the
  // steps end exactly on the output.
  const double dt = 2.570564328671177e-06;
  for (double gap : {0.3, 0.99, 1.0, 1.0000000001, 1.01, 1.5, 1.99, 2.0, 2.01, 7.7}) {
    double t = 0.25, shortest = INFINITY;
    const double target = t + gap * dt;
    int n = 0;
    while (t < target && n < 100) {
      const double h = step_toward(dt, t, target);
      ASSERT_GT(h, 0.0);
      ASSERT_LE(h, dt * (1 + 1e-9));
      shortest = std::fmin(shortest, h);
      t += h;
      ++n;
    }
    EXPECT_NEAR(t, target, 1e-12 * target) << "gap " << gap;
    EXPECT_GE(shortest, std::fmin(gap, 0.5) * dt * (1 - 1e-9)) << "gap " << gap;
    EXPECT_EQ(n, static_cast<int>(std::ceil(gap - 1e-9))) << "gap " << gap << ": as many steps as before";
  }
}
