// Mechanics (eq 21-22) and joints: pointwise laws, then runs through the solver on small models.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "backend/array.hpp"
#include "error.hpp"
#include "kernels/fluid_wall.hpp"
#include "fixtures.hpp"
#include "grid_model.hpp"
#include "results_read.hpp"
#include "run_options.hpp"
#include "simulation.hpp"
#include "run.hpp"
#include "state.hpp"

using namespace hfdem;

namespace {
constexpr double kE = 10e9, kNu = 0.2, kRho = 2700;
const mechanics::Material kMat{kE / (1 + kNu), kE / ((1 + kNu) * (1 - 2 * kNu)), 0, 0, 0, 0};

/// Stress of a triangle whose corners are mapped by x -> F x (+ translation).
void mapped_stress(const double F[4], double s[3], double tx = 0, double ty = 0) {
  const double X[3] = {0.1, 1.3, 0.4}, Y[3] = {0.2, 0.5, 1.7};
  double x[3], y[3], v[3] = {0, 0, 0}, dm[4], dmi[4];
  for (int m = 0; m < 3; ++m) {
    x[m] = F[0] * X[m] + F[1] * Y[m] + tx;
    y[m] = F[2] * X[m] + F[3] * Y[m] + ty;
  }
  mechanics::edge_matrix(X, Y, dm);
  mechanics::inv2(dm, dmi);
  mechanics::stress(x, y, v, v, dmi, kMat, s);
}

std::string mech_scene(const std::string& extra, const std::string& rect = "0.0, 0.0, 1.0, 0.2",
                       const std::string& physics = "") {
  return "[domain]\nrectangle = [" + rect + "]\n[mesh]\nsize = 0.05\n[physics]\nmechanics = true\n" + physics +
         "[rock]\ndensity = 2700.0\nyoung_modulus = 10e9\npoisson_ratio = 0.2\n" + extra;
}
}  // namespace

TEST(MechanicsUnit, PatchTestUniformStrainGivesHookesStressInPlaneStrain) {
  const double e = 1e-5;
  const double F[4] = {1 + e, 0.5 * e, 0.5 * e, 1 - 0.3 * e};  // exx = e, eyy = -0.3 e, exy = 0.5 e
  double s[3];
  mapped_stress(F, s);
  const double lam = kE * kNu / ((1 + kNu) * (1 - 2 * kNu)), G = kE / (2 * (1 + kNu));
  const double exx = e, eyy = -0.3 * e, exy = 0.5 * e;
  const double ref[3] = {lam * (exx + eyy) + 2 * G * exx, lam * (exx + eyy) + 2 * G * eyy, 2 * G * exy};
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(s[k], ref[k], 1e-4 * std::fabs(ref[0])) << k;
}

TEST(MechanicsUnit, RigidRotationBy90DegreesAndTranslationGiveNoStress) {
  const double R[4] = {0, -1, 1, 0};
  double s[3];
  mapped_stress(R, s, 3.0, -2.0);
  for (int k = 0; k < 3; ++k) EXPECT_LT(std::fabs(s[k]), 1e-9 * kE) << k;
  // the same stretch after a rotation gives the rotated stress tensor
  const double e = 1e-4, F1[4] = {1 + e, 0, 0, 1}, F2[4] = {0, -1, 1 + e, 0};  // F2 = R F1
  double s1[3], s2[3];
  mapped_stress(F1, s1);
  mapped_stress(F2, s2);
  EXPECT_NEAR(s2[1], s1[0], 1e-9 * std::fabs(s1[0]));  // xx becomes yy
  EXPECT_NEAR(s2[0], s1[1], 1e-9 * std::fabs(s1[0]));
}

TEST(MechanicsUnit, Eq22NodalForcesAreTheFiniteElementInternalForces) {
  const double x[3] = {0.1, 1.3, 0.4}, y[3] = {0.2, 0.5, 1.7}, s[3] = {2e6, -1e6, 5e5};
  double fx[3], fy[3];
  mechanics::nodal_forces(x, y, s, fx, fy);
  const double a2 = (x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0]);
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3, k = (i + 2) % 3;
    const double gx = (y[j] - y[k]) / a2, gy = (x[k] - x[j]) / a2;  // grad N_i
    const double area = 0.5 * a2;
    EXPECT_NEAR(fx[i], -area * (s[0] * gx + s[2] * gy), 1e-6) << i;
    EXPECT_NEAR(fy[i], -area * (s[2] * gx + s[1] * gy), 1e-6) << i;
  }
}

TEST(JointsUnit, ModeICurvePeaksAtTheStrengthAndEnclosesTheFractureEnergy) {
  const joints::JointMaterial m{1e6, 5e6, 0.5, 20.0, 100.0};
  const joints::LawParams p{1e12, 1e12, 0};
  double damage = 0, area = 0, peak = 0, prev_sn = 0, prev_d = 0;
  const double dmax = 2 * m.g1 / m.tensile * 1.2;
  const int n = 200000;
  for (int i = 1; i <= n; ++i) {
    const double d = dmax * i / n;
    const joints::EndInput in{d, 0, 0, 0, 0, 0};
    double o_r, s_r;
    joints::softening(in, p, m, o_r, s_r);
    damage = std::fmax(damage, std::fmin(1.0, std::sqrt(o_r * o_r + s_r * s_r)));
    double sn, tau;
    joints::intact_traction(in, p, m, damage, sn, tau);
    if (damage >= 1) sn = 0;
    area += 0.5 * (sn + prev_sn) * (d - prev_d);
    peak = std::fmax(peak, sn);
    prev_sn = sn;
    prev_d = d;
  }
  EXPECT_NEAR(peak, m.tensile, 1e-3 * m.tensile);
  EXPECT_NEAR(area, m.g1, 1e-3 * m.g1);
  EXPECT_EQ(damage, 1.0);
}

namespace {
template <class T>
Span<T> span_of(std::vector<T>& v) {
  return {v.data(), static_cast<idx>(v.size())};
}
template <class T>
Span<const T> cspan_of(const std::vector<T>& v) {
  return {v.data(), static_cast<idx>(v.size())};
}
}  // namespace

TEST(JointsUnit, ReleasedImplicitJointDissipatesTheFractureEnergyAtAnyOpeningRate) {
  // One joint (L = 1 m) pulled open at a constant rate through the joint kernel: implicit while intact
  // (kn = 1e4 E / L), released at the strength to the explicit law (10 E / L). The traction work must be
  // G_I L however far a step overshoots the peak opening (1e-8 m here).
  const joints::JointMaterial mat{1e6, 5e6, 0.5, 100.0, 500.0};
  for (double per_step : {1e-9, 1e-8, 1e-7}) {
    for (double intact : {1e4, 0.0}) {
      std::vector<real> x{0, 1, 1, 0}, y(4, 0.0), vx(4, 0.0), vy(4, 0.0);  // a0, a1, b0 (on a1), b1 (on a0)
      std::vector<idx> corner{0, 1, 2, 3};
      std::vector<real> length0{1}, damage{0}, slip{0, 0}, break_time{-1}, work{0}, force(8, 0.0);
      std::vector<real> shift(4, 0.0), spring(6, 0.0);
      std::vector<std::int8_t> material{0}, mode{joints::kIntact}, implicit{1};
      const std::vector<joints::JointMaterial> table{mat};
      const joints::JointView jv{1, cspan_of(corner), cspan_of(length0), cspan_of(material), span_of(damage),
                                 span_of(slip), span_of(break_time), span_of(work), span_of(mode), cspan_of(implicit),
                                 span_of(shift), span_of(spring)};
      joints::Loading ld;
      ld.young = 1e10;
      ld.intact_penalty = intact;
      const double dt = 1e-6, end = 1.2 * 2 * mat.g1 / mat.tensile;
      for (long long i = 1; i * per_step <= end; ++i) {
        for (int c : {2, 3}) {  // side 1 moves along -y, the joint's normal: opening
          y[c] = -per_step * static_cast<double>(i);
          vy[c] = -per_step / dt;
        }
        joints::forces(Cpu{}, jv, cspan_of(x), cspan_of(y), cspan_of(vx), cspan_of(vy), cspan_of(table), ld, 0.0, dt,
                       span_of(force));
      }
      std::printf("joint opened %.0e m per step, intact_penalty %g: work %.6g J/m against G_I L %.6g (%+.3f%%)\n",
                  per_step, intact, work[0], mat.g1, 100 * (work[0] / mat.g1 - 1));
      EXPECT_EQ(damage[0], 1.0);
      EXPECT_NEAR(work[0], mat.g1, 2e-3 * mat.g1) << per_step << " m per step, intact_penalty " << intact;
    }
  }
}

TEST(JointsUnit, ShearStrengthIsMohrCoulombAndBrokenFacesSlideAtTheFrictionLimit) {
  const joints::JointMaterial m{1e6, 2e6, std::tan(30 * M_PI / 180), 20.0, 100.0};
  const joints::LawParams p{1e12, 1e12, 0};
  const double sigma = 4e6;  // compression on the joint
  // intact: slip until the softening starts, at tau = c + sigma tan(phi)
  const joints::EndInput at_peak{-sigma / p.kn, (m.cohesion + sigma * m.tan_phi) / p.kt * (1 - 1e-9), 0, 0, 0, 0};
  double o_r, s_r;
  joints::softening(at_peak, p, m, o_r, s_r);
  EXPECT_EQ(s_r, 0.0);
  const joints::EndInput past{at_peak.dn, at_peak.dt * 1.01, 0, 0, 0, 0};
  joints::softening(past, p, m, o_r, s_r);
  EXPECT_GT(s_r, 0.0);
  // broken: tau capped at sigma tan(phi); the slip keeps the excess
  double slip = 0, sn, tau;
  const joints::EndInput sliding{-sigma / p.kn, 1e-3, 0, 0, 0, 0};
  joints::broken_traction(sliding, p, m, slip, sn, tau);
  EXPECT_NEAR(sn, -sigma, 1e-6 * sigma);
  EXPECT_NEAR(tau, sigma * m.tan_phi, 1e-6 * sigma);
  EXPECT_NEAR(slip, 1e-3 - tau / p.kt, 1e-15);
  // open broken faces carry nothing
  const joints::EndInput open{1e-4, 1e-3, 0, 0, 0, 0};
  joints::broken_traction(open, p, m, slip, sn, tau);
  EXPECT_EQ(sn, 0.0);
  EXPECT_EQ(tau, 0.0);
}

TEST(JointsUnit, FluidPushesTheWallsApartAndDragsBothAlongTheFlow) {
  // One open broken joint of length 1 along x, side 1 below side 0; fracture pressures p0 > p1 at its
  // ends, aperture a. Eq 23: each end's pressure over half the length, opposite on the two faces.
  // Eq 24: a (p0 - p1) / 2 per wall along +x (the flow's way), a quarter on each corner.
  std::vector<real> x{0, 1, 1, 0}, y{0, 0, -1e-4, -1e-4}, v(4, 0.0);
  std::vector<idx> corner{0, 1, 2, 3}, end_node{0, 1}, segment{0};
  std::vector<real> length0{1}, damage{1}, slip{0, 0}, break_time{0}, work{0}, force(8, 0.0);
  std::vector<std::int8_t> material{0}, mode{joints::kPreexisting};
  const std::vector<joints::JointMaterial> table{{1e6, 2e6, 0.5, 10, 50}};
  const double p0 = 3e6, p1 = 1e6, a = 2e-4;
  std::vector<real> pressure{p0, p1}, aperture{a};
  const joints::JointView jv{1,
                             cspan_of(corner),
                             cspan_of(length0),
                             cspan_of(material),
                             span_of(damage),
                             span_of(slip),
                             span_of(break_time),
                             span_of(work),
                             span_of(mode)};
  joints::Loading ld;
  ld.young = 1e10;
  joints::forces(Cpu{}, jv, cspan_of(x), cspan_of(y), cspan_of(v), cspan_of(v), cspan_of(table), ld, 0.0, 1e-6,
                 span_of(force),
                 joints::FluidLoad{cspan_of(end_node), cspan_of(pressure), cspan_of(segment), cspan_of(aperture)});
  const double drag = a * (p0 - p1) / 4;
  for (int c = 0; c < 4; ++c) EXPECT_NEAR(force[2 * c], drag, 1e-9 * drag) << "corner slot " << c;
  // normal: side 0 (slots 0, 1 = ends 0, 1) pushed up, side 1 (slot 2 = end 1, slot 3 = end 0) down
  EXPECT_NEAR(force[1], p0 / 2, 1e-9 * p0);
  EXPECT_NEAR(force[3], p1 / 2, 1e-9 * p0);
  EXPECT_NEAR(force[5], -p1 / 2, 1e-9 * p0);
  EXPECT_NEAR(force[7], -p0 / 2, 1e-9 * p0);
  // without the segment list the drag is off and the pressure stays
  joints::forces(Cpu{}, jv, cspan_of(x), cspan_of(y), cspan_of(v), cspan_of(v), cspan_of(table), ld, 0.0, 1e-6,
                 span_of(force), joints::FluidLoad{cspan_of(end_node), cspan_of(pressure)});
  for (int c = 0; c < 4; ++c) EXPECT_EQ(force[2 * c], 0.0);
  EXPECT_NEAR(force[1], p0 / 2, 1e-9 * p0);
}

TEST(FluidWallUnit, EachFanMovesByItsWallsAtTheStepsStartPositionsWhateverTheVertexOrder) {
  // One broken joint of length 1 along x, side 1 below side 0: vertex 0 holds corners 0 and 3 (end 0),
  // vertex 1 corners 1 and 2 (end 1). Unequal masses move end 0's midpoint; the force at end 1 must still
  // be dp L/2 along the step-start normal (0, -1), whichever vertex moves first.
  std::vector<real> x{0, 1, 1, 0}, y{0, 0, -1e-4, -1e-4}, vx(4, 0.0), vy(4, 0.0), mass{1, 1, 2, 3};
  const std::vector<idx> corner4{0, 1, 2, 3}, end_node{0, 1}, fan_root{0, 1, 2, 3}, bc{-1, -1};
  const std::vector<real> damage{1}, dp{2e3, 2e3};
  const std::vector<idx> corner_begin{0, 2, 4}, corner{0, 3, 1, 2}, none{0, 0, 0}, fend_begin{0, 1, 2}, fend{0, 1};
  const std::vector<std::int8_t> fend_local{0, 1, 0, 1}, fix;
  const std::vector<idx> no_end;
  const std::vector<std::int8_t> no_local;
  const fluid_wall::WallVertexView wv{
      joints::VertexView{2, cspan_of(corner_begin), cspan_of(corner), cspan_of(none), cspan_of(no_end),
                         cspan_of(no_local)},
      cspan_of(fend_begin), cspan_of(fend), cspan_of(fend_local)};
  std::vector<real> normal(3);
  fluid_wall::wall_normals(Cpu{}, cspan_of(corner4), cspan_of(damage), cspan_of(x), cspan_of(y), span_of(normal));
  EXPECT_EQ(normal, (std::vector<real>{0, -1, 1}));
  const double dt = 1e-2;
  set_cpu_threads(1);  // vertex 0 moves first: its corners shift end 0's midpoint by 0.033 m
  fluid_wall::apply(Cpu{}, wv, cspan_of(normal), cspan_of(damage), cspan_of(end_node), cspan_of(dp),
                    cspan_of(fan_root), cspan_of(mass), span_of(x), span_of(y), span_of(vx), span_of(vy),
                    cspan_of(bc), cspan_of(fix), dt);
  set_cpu_threads(0);
  const double f = 0.5 * dp[0];  // dp L/2, side 0 pushed up (+y), side 1 down
  for (int c = 0; c < 4; ++c) {
    const double up = c < 2 ? 1 : -1;
    EXPECT_EQ(vx[c], 0.0) << "corner " << c;
    EXPECT_NEAR(vy[c], up * dt * f / mass[c], 1e-12 * dt * f) << "corner " << c;
  }
  EXPECT_NEAR(y[0] - y[3], 1e-4 + dt * dt * f * (1 / mass[0] + 1 / mass[3]), 1e-12);
}

namespace {
/// A structured model and its mechanics state, stepped through the drivers.
struct Block {
  Model m;
  MechanicsSetup su;
  std::optional<MechanicsState<Cpu>> st;
  explicit Block(const std::string& extra, int nx = 20, int ny = 10)
      : m(test::grid_model(mech_scene(extra, "0.0, 0.0, 1.0, 0.5"), nx, ny)), su(make_mechanics_setup(m)) {
    st.emplace(su);
  }
  void steps(int n, double dt) {
    auto& me = *st;
    for (int i = 0; i < n; ++i) step_solid(Cpu{}, me, su, {}, {}, su.mass_damping, 0.0, dt);
  }
  /// Leapfrog energy at step n: 1/2 v(n-1/2).M v(n+1/2) + elastic energy at x(n), which the scheme conserves
  /// exactly for a linear undamped system. Takes one step of size dt.
  double energy(double dt) {
    auto& me = *st;
    const double elastic =
        mechanics::strain_energy(Cpu{}, me.triangles(), su.material) +
        joints::elastic_energy(Cpu{}, me.joints(), me.x.cspan(), me.y.cspan(), me.materials.cspan(), su.loading);
    const auto ax = me.vx.download(), ay = me.vy.download();
    steps(1, dt);
    const auto bx = me.vx.download(), by = me.vy.download();
    double kin = 0;
    for (std::size_t c = 0; c < ax.size(); ++c) kin += 0.5 * su.mass[c / 3] * (ax[c] * bx[c] + ay[c] * by[c]);
    return kin + elastic;
  }
  /// Stretches the free body affinely (x -> (1 + e) x) and releases it at rest.
  void stretch(double e) {
    std::vector<double> x = su.x0, y = su.y0;
    for (auto& v : x) v *= 1 + e;
    for (auto& v : y) v *= 1 - 0.5 * e;
    st->x.upload(x);
    st->y.upload(y);
  }
};
}  // namespace

TEST(MechanicsModule, PatchTestEveryTriangleOfTheMeshCarriesTheSameStress) {
  Block b("");
  b.stretch(1e-5);
  mechanics::element_stress(Cpu{}, b.st->triangles(), b.su.material, {}, b.st->stress.span());
  const auto s = b.st->stress.download();
  for (idx e = 1; e < b.m.n_triangles(); ++e)
    for (int k = 0; k < 3; ++k) ASSERT_NEAR(s[3 * e + k], s[k], 1e-9 * std::fabs(s[0])) << e;
}

TEST(MechanicsModule, TotalEnergyNeverGrowsWithoutExternalWork) {
  // Undamped: the measured energy oscillates with the step but has no upward drift.
  Block free_body("[mechanics]\ndamping = 0.0\n");
  free_body.stretch(1e-6);  // small: eq 21 is hyperelastic only to first order in the strain
  const double dt = 0.9 * free_body.su.critical_dt, e0 = free_body.energy(dt);
  double worst = 0;
  for (int k = 0; k < 100; ++k) {
    free_body.steps(20, dt);
    worst = std::fmax(worst, free_body.energy(dt) / e0 - 1);
  }
  EXPECT_LT(worst, 1e-5) << "undamped energy rose by " << worst;
  // Damped (default eq 21 damping): non-increasing from sample to sample, and falling.
  Block damped("");
  damped.stretch(1e-4);
  const double dt2 = 0.9 * damped.su.critical_dt;
  double prev = damped.energy(dt2), rise = 0;
  const double d0 = prev;
  for (int k = 0; k < 100; ++k) {
    damped.steps(20, dt2);
    const double e = damped.energy(dt2);
    rise = std::fmax(rise, (e - prev) / d0);
    prev = e;
  }
  EXPECT_LT(rise, 1e-3);
  EXPECT_LT(prev, 0.9 * d0);  // and it does fall (default damping: half of critical at the top mode only)
  std::printf("energy: undamped largest rise %.2e of E0; damped largest sample-to-sample rise %.2e, final %.3f E0\n",
              worst, rise, prev / d0);
}

TEST(MechanicsModule, InSituStressAloneLeavesTheModelAtRest) {
  const std::string scene = mech_scene(
      "[in_situ_stress]\nx = 8e6\ny = 3e6\nxy = 1e6\n[[boundary]]\nside = \"left\"\nfix_x = true\n"
      "[[boundary]]\nside = \"bottom\"\nfix_y = true\n[[fracture]]\nfrom = [0.4, 0.0]\nto = [0.4, 0.5]\n"
      "flow = \"impervious\"\nfriction_angle = 35.0\n[time]\nend = 2e-3\noutput_interval = 1e-3\n",
      "0.0, 0.0, 1.0, 0.5");
  const Model m = test::grid_model(scene, 20, 10, 8, 0, 10);
  const std::string dir = test::temp_dir();
  const RunOptions o = test::written_model(m, dir);
  const RunReport r = run_cpu(m, o);
  EXPECT_GT(r.steps, 500);
  const auto vx = test::output_field(o.results_path, -1, schema::kVelocityX);
  const auto ux = test::output_field(o.results_path, -1, schema::kDisplacementX);
  const auto sxx = test::output_field(o.results_path, -1, schema::kStressXX);
  const auto sxy = test::output_field(o.results_path, -1, schema::kStressXY);
  double vmax = 0, umax = 0;
  for (double v : vx) vmax = std::fmax(vmax, std::fabs(v));
  for (double u : ux) umax = std::fmax(umax, std::fabs(u));
  EXPECT_LT(vmax, 1e-9);
  EXPECT_LT(umax, 1e-12);
  for (std::size_t e = 0; e < sxx.size(); ++e) {
    ASSERT_NEAR(sxx[e], -8e6, 1e-3) << e;
    ASSERT_NEAR(sxy[e], -1e6, 1e-3) << e;
  }
}

TEST(MechanicsModule, PWaveArrivesAtThePlaneStrainSpeed) {
  // A bar confined laterally (top and bottom fixed in y), its left end pushed at constant speed: the
  // front travels at sqrt(E(1-nu)/((1+nu)(1-2nu)rho)). Joint penalty 100 (10 slows the front, docs).
  const double L = 4.0, v = 0.01;
  const double c = std::sqrt(mechanics::p_wave_modulus(kE, kNu) / kRho);
  const double t_end = 0.7 * L / c;
  const std::string scene = mech_scene(
      "[mechanics]\nregime = \"dynamic\"\ndamping = 0.0\njoint_penalty = 100.0\n[[boundary]]\nside = \"left\"\nvelocity = [0.01, 0.0]\n"
      "[[boundary]]\nside = \"top\"\nfix_y = true\n[[boundary]]\nside = \"bottom\"\nfix_y = true\n"
      "[time]\nend = " + std::to_string(t_end) + "\noutput_interval = " + std::to_string(t_end / 2) + "\n",
      "0.0, 0.0, 4.0, 0.1");
  const Model m = test::grid_model(scene, 160, 4);
  const std::string dir = test::temp_dir();
  const RunOptions o = test::written_model(m, dir);
  run_cpu(m, o);
  // Front: where the particle velocity falls through v/2, averaged over the corners near each x; the
  // speed from the fronts at two times (free of the start-up offset).
  double fronts[2], times[2];
  for (long long i : {1LL, 2LL}) {
    const double t = test::output_time(o.results_path, i);
    const auto vx = test::output_field(o.results_path, i, schema::kVelocityX);
    const int bins = 400;
    std::vector<double> sum(bins, 0), cnt(bins, 0);
    for (std::size_t k = 0; k < vx.size(); ++k) {
      const double x = m.vx[m.tri_vertex[k]];
      const int bin = std::min(bins - 1, static_cast<int>(x / L * bins));
      sum[bin] += vx[k];
      cnt[bin] += 1;
    }
    double front = 0;
    for (int bin = 0; bin < bins; ++bin)
      if (cnt[bin] > 0 && sum[bin] / cnt[bin] > 0.5 * v) front = (bin + 0.5) * L / bins;
    fronts[i - 1] = front;
    times[i - 1] = t;
  }
  const double speed = (fronts[1] - fronts[0]) / (times[1] - times[0]);
  std::printf("P-wave: fronts %.4g m and %.4g m at %.4g s and %.4g s: %.5g m/s, plane-strain theory %.5g m/s (%+.2f%%)\n",
              fronts[0], fronts[1], times[0], times[1], speed, c, 100 * (speed / c - 1));
  EXPECT_NEAR(speed, c, 0.03 * c);
}

TEST(MechanicsModule, OneAndTwoThreadsGiveTheSameAnswer) {
  const std::string s = mech_scene(
      "[mechanics]\nmass_damping = 100.0\n[[boundary]]\nside = \"left\"\nfix_x = true\nfix_y = true\n"
      "[[boundary]]\nside = \"right\"\ntraction = [1e5, -3e4]\n[time]\nend = 1e-3\noutput_interval = 5e-4\n",
      "0.0, 0.0, 1.0, 0.5");
  const Model m = test::grid_model(s, 40, 20);
  const std::string dir = test::temp_dir();
  RunOptions o = test::written_model(m, dir);
  set_cpu_threads(1);
  o.results_path = dir + "/one.h5";
  run_cpu(m, o);
  set_cpu_threads(2);
  o.results_path = dir + "/two.h5";
  run_cpu(m, o);
  set_cpu_threads(0);
  for (const char* f : {schema::kDisplacementX, schema::kDisplacementY, schema::kStressXY})
    EXPECT_EQ(test::output_field(dir + "/one.h5", -1, f), test::output_field(dir + "/two.h5", -1, f)) << f;
}

TEST(MechanicsModule, InvertedOrBlownUpSolidStopsNamingTriangleAndTime) {
  const std::string s = mech_scene(
      "[[boundary]]\nside = \"left\"\nfix_x = true\n[[boundary]]\nside = \"right\"\nvelocity = [-2000.0, 0.0]\n"
      "[time]\nend = 1e-3\noutput_interval = 5e-4\n");
  const Model m = test::grid_model(s, 20, 4);
  const std::string dir = test::temp_dir();
  const RunOptions o = test::written_model(m, dir);
  try {
    run_cpu(m, o);
    FAIL() << "the run should have stopped";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("mechanics: triangle "), std::string::npos) << msg;
    EXPECT_NE(msg.find("at t = "), std::string::npos) << msg;
  }
}

TEST(MechanicsModule, MechanicsOnlySceneAllocatesNoFlowAndFlowSceneNoMechanics) {
  MemoryLedger::reset();
  {
    const Model m = test::grid_model(
        mech_scene("[[boundary]]\nside = \"left\"\nfix_x = true\n[time]\nend = 1e-5\noutput_interval = 1e-5\n"), 10, 4);
    Setups su;
    State<Cpu> st = make_state<Cpu>(m, &su);
    EXPECT_TRUE(st.mech.has_value());
    EXPECT_GT(MemoryLedger::bytes("mechanics"), 0u);
    EXPECT_EQ(MemoryLedger::bytes("pore_flow"), 0u);
    EXPECT_EQ(MemoryLedger::bytes("fracture_flow"), 0u);
  }
  {
    const Model m = test::grid_model(test::box_scene(0.1, ""), 10, 10);
    Setups su;
    State<Cpu> st = make_state<Cpu>(m, &su);
    EXPECT_FALSE(st.mech.has_value());
    EXPECT_EQ(MemoryLedger::bytes("mechanics"), 0u);
  }
}

namespace {
/// Centroid-weighted mean of a corner field over the triangles for which `pick(cx, cy)` holds.
template <class P>
double mean_over(const Model& m, const std::vector<double>& corner_field, P pick) {
  double s = 0;
  int n = 0;
  for (idx e = 0; e < m.n_triangles(); ++e) {
    double cx = 0, cy = 0;
    for (int k = 0; k < 3; ++k) {
      cx += m.vx[m.tri_vertex[3 * e + k]] / 3;
      cy += m.vy[m.tri_vertex[3 * e + k]] / 3;
    }
    if (!pick(cx, cy)) continue;
    for (int k = 0; k < 3; ++k) s += corner_field[3 * e + k];
    n += 3;
  }
  return n ? s / n : NAN;
}

/// Tip deflection of a clamped cantilever (L = 0.625 m, h = 0.125 m) under an end shear load, by damped
/// dynamics (mass damping near critical for the first mode).
double cantilever_tip(const std::string& joints, double* reference) {
  const double L = 0.625, h = 0.125, tau = 1e5;  // end shear traction [Pa]
  const std::string s = mech_scene(
      "[mechanics]\nmass_damping = 1000.0\n" + joints +
          "\n[[boundary]]\nside = \"left\"\nfix_x = true\nfix_y = true\n[[boundary]]\nside = \"right\"\n"
          "traction = [0.0, -1e5]\n[time]\nend = 0.016\noutput_interval = 0.002\n",
      "0.0, 0.0, 0.625, 0.125");
  const Model m = test::grid_model(s, 40, 8);
  const std::string dir = test::temp_dir();
  const RunOptions o = test::written_model(m, dir);
  run_cpu(m, o);
  const auto uy = test::output_field(o.results_path, -1, schema::kDisplacementY);
  const auto uy_prev = test::output_field(o.results_path, -2, schema::kDisplacementY);
  // Timoshenko beam in plane strain: P L^3 / (3 E' I) + P L / (kappa G A), E' = E / (1 - nu^2).
  const double P = tau * h, Ep = kE / (1 - kNu * kNu), I = h * h * h / 12, G = kE / (2 * (1 + kNu));
  *reference = P * L * L * L / (3 * Ep * I) + P * L / (5.0 / 6.0 * G * h);
  const double tip = -mean_over(m, uy, [&](double cx, double) { return cx > L - 0.02; });
  const double before = -mean_over(m, uy_prev, [&](double cx, double) { return cx > L - 0.02; });
  EXPECT_NEAR(tip, before, 0.01 * tip) << "not at rest yet";
  return tip;
}
}  // namespace

TEST(MechanicsModule, DampedCantileverComesToRestAtTheBeamTheoryDeflection) {
  // Explicit intact joints add a compliance ~ 1/p: at p = 100 the tip is within 5 % of Timoshenko, at 10
  // softer. The implicit default must give their p -> infinity limit (Richardson from p = 10 and 100):
  // the CST mesh's own answer, which locks in bending (docs/verification.md: -5.9 % here, -3.6 % at 80 x 16).
  double ref = 0;
  const double stiff = cantilever_tip("intact_joints = \"explicit\"\njoint_penalty = 100.0", &ref);
  const double soft = cantilever_tip("intact_joints = \"explicit\"\njoint_penalty = 10.0", &ref);
  const double implicit = cantilever_tip("", &ref);
  const double limit = (100 * stiff - 10 * soft) / 90;
  std::printf("cantilever tip: %.5g m with explicit joint_penalty 100 (%+.2f%%), %.5g m with 10 (%+.2f%%), their "
              "p -> inf limit %.5g m (%+.2f%%); implicit %.5g m (%+.2f%%); Timoshenko %.5g m\n",
              stiff, 100 * (stiff / ref - 1), soft, 100 * (soft / ref - 1), limit, 100 * (limit / ref - 1), implicit,
              100 * (implicit / ref - 1), ref);
  EXPECT_NEAR(stiff, ref, 0.05 * ref);
  EXPECT_GT(soft, stiff);  // explicit joints add compliance
  EXPECT_NEAR(implicit, limit, 0.005 * limit);
}

TEST(MechanicsModule, TensionBarBreaksAtTheStrengthAndDissipatesTheFractureEnergy) {
  // A weak fracture path across the bar; the rock elsewhere is five times stronger.
  const double ft = 1e6, g1 = 20, h = 0.2;
  const std::string s = mech_scene(
      "tensile_strength = 5e6\ncohesion = 2e7\nfracture_energy_I = 100.0\nfracture_energy_II = 500.0\n"
      "[mechanics]\nmass_damping = 200.0\n"
      "[[fracture_path]]\nfrom = [0.5, 0.0]\nto = [0.5, 0.2]\ntensile_strength = 1e6\nfracture_energy_I = 20.0\n"
      "[[boundary]]\nside = \"left\"\nfix_x = true\n[[boundary]]\nside = \"right\"\nvelocity = [0.005, 0.0]\n"
      "[time]\nend = 0.03\noutput_interval = 2e-4\n",
      "0.0, 0.0, 1.0, 0.2", "fracturing = true\n");
  const Model m = test::model_from_scene(s);
  const std::string dir = test::temp_dir();
  const RunOptions o = test::written_model(m, dir);
  run_cpu(m, o);
  const long long n = test::output_count(o.results_path);
  double peak = 0;
  for (long long i = 0; i < n; ++i) peak = std::fmax(peak, -test::output_field(o.results_path, i, schema::kBoundaryForce)[0] / h);
  const auto d = test::output_field(o.results_path, -1, schema::kDamage);
  const auto w = test::output_field(o.results_path, -1, schema::kJointWork);
  double crack = 0, work = 0, other = 0;
  for (idx j = 0; j < m.n_joints(); ++j) {
    const bool on_path = m.joint_kind[j] == static_cast<std::int8_t>(JointKind::Path);
    if (d[j] < 1) {
      if (!on_path) continue;
    }
    const idx e = m.joint_tri[2 * j], k = m.joint_edge[2 * j];
    const idx a = m.tri_vertex[3 * e + k], b = m.tri_vertex[3 * e + (k + 1) % 3];
    const double len = std::hypot(m.vx[b] - m.vx[a], m.vy[b] - m.vy[a]);
    if (on_path && d[j] >= 1) {
      crack += len;
      work += w[j];
    } else if (!on_path && d[j] >= 1) {
      other += len;
    }
  }
  std::printf("tension bar: peak %.4g Pa (strength %.4g, %+.2f%%), crack %.4g m, dissipated %.4g J/m vs G_I L %.4g "
              "(%+.2f%%), broken off the path %.3g m\n",
              peak, ft, 100 * (peak / ft - 1), crack, work, g1 * crack, 100 * (work / (g1 * crack) - 1), other);
  EXPECT_NEAR(crack, h, 1e-9);
  EXPECT_EQ(other, 0.0);
  EXPECT_NEAR(peak, ft, 0.05 * ft);
  EXPECT_NEAR(work, g1 * crack, 0.1 * g1 * crack);

  // The energy balance across the break: stopped while the path's joints soften and break, and at the end.
  const double steps = test::summary_value(o.results_path, "steps");
  RunOptions mid = o;
  mid.results_path = dir + "/mid.h5";
  mid.max_steps = static_cast<long long>(steps * 0.0202 / 0.03);
  run_cpu(m, mid);
  for (const std::string& r : {mid.results_path, o.results_path}) {
    const double err = test::summary_value(r, "energy_balance_error");
    std::printf("tension bar energy at t = %.4g s: external work %.5g, stored %.4g, kinetic %.4g, dissipated %.5g J/m "
                "(joint work %.4g): balance error %.3f%%\n",
                test::summary_value(r, "time"), test::summary_value(r, "external_work"),
                test::summary_value(r, "stored_energy"), test::summary_value(r, "kinetic_energy"),
                test::summary_value(r, "dissipated_energy"), test::summary_value(r, "joint_work"), 100 * err);
    EXPECT_LT(err, 0.01) << r;
  }
  EXPECT_GT(test::summary_value(mid.results_path, "joint_work"), 0.5 * g1 * h);  // the stop fell inside the break
}

namespace {
/// Mean displacement along the slope (downhill positive) of the block resting on a fracture inclined at
/// `slope` degrees with friction angle 30, after t_end under gravity.
double slide(double slope_deg, double t_end) {
  const double t = std::tan(slope_deg * M_PI / 180), y0 = 0.05;
  const std::string s = mech_scene(
      "[[fracture]]\nfrom = [0.0, " + std::to_string(y0) + "]\nto = [1.0, " +
          std::to_string(y0 + t) + "]\nflow = \"impervious\"\nfriction_angle = 30.0\n"
          "[[boundary]]\nside = \"bottom\"\nfix_x = true\nfix_y = true\n[time]\nend = " + std::to_string(t_end) +
          "\noutput_interval = " + std::to_string(t_end) + "\n[mechanics]\nregime = \"dynamic\"\n",  // a sliding block
      "0.0, 0.0, 1.0, 1.0", "gravity = true\n");
  const Model m = test::model_from_scene(s);
  const std::string dir = test::temp_dir();
  const RunOptions o = test::written_model(m, dir);
  run_cpu(m, o);
  auto above = [&](double cx, double cy) { return cy > y0 + t * cx; };
  const double ux = mean_over(m, test::output_field(o.results_path, -1, schema::kDisplacementX), above);
  const double uy = mean_over(m, test::output_field(o.results_path, -1, schema::kDisplacementY), above);
  const double c = std::cos(slope_deg * M_PI / 180), sn = std::sin(slope_deg * M_PI / 180);
  return -(ux * c + uy * sn);  // downhill: towards -x along the fracture
}
}  // namespace

TEST(MechanicsModule, BlockOnASlopeSlidesOnlyAboveTheFrictionAngle) {
  const double T = 0.04, g = 9.81;
  const double steep = slide(40, T), gentle = slide(20, T);
  const double a = g * (std::sin(40 * M_PI / 180) - std::cos(40 * M_PI / 180) * std::tan(30 * M_PI / 180));
  const double theory = 0.5 * a * T * T;
  std::printf("slope: 40 deg slid %.4g m (rigid block %.4g m, %+.1f%%); 20 deg moved %.3g m\n", steep, theory,
              100 * (steep / theory - 1), gentle);
  EXPECT_NEAR(steep, theory, 0.25 * theory);
  EXPECT_LT(std::fabs(gentle), 0.02 * theory);
}

TEST(MechanicsModule, BoxBoundarySelectsOnlyTheEdgesWhoseMidpointsItHolds) {
  const Model m = test::model_from_scene(mech_scene(
      "[[boundary]]\nbox = [0.3, 0.15, 0.7, 0.25]\nvelocity = [0.0, -0.01]\n[[boundary]]\nside = \"bottom\"\n"
      "fix_y = true\n"));
  int top = 0, bottom = 0;
  for (idx b = 0; b < m.n_bedges(); ++b) {
    const idx e = m.bedge_tri[b], k = m.bedge_edge[b];
    const idx v0 = m.tri_vertex[3 * e + k], v1 = m.tri_vertex[3 * e + (k + 1) % 3];
    const double mx = 0.5 * (m.vx[v0] + m.vx[v1]), my = 0.5 * (m.vy[v0] + m.vy[v1]);
    const bool in_box = mx >= 0.3 && mx <= 0.7 && my >= 0.15;
    if (in_box) {
      ++top;
      EXPECT_EQ(m.bedge_bc[b], 0);
      EXPECT_EQ(m.bedge_fix[b], 3);
      EXPECT_EQ(m.bedge_velocity[2 * b + 1], -0.01);
    } else if (m.bedge_side[b] == 2) {
      ++bottom;
      EXPECT_EQ(m.bedge_bc[b], 1);
      EXPECT_EQ(m.bedge_fix[b], 2);
    } else {
      EXPECT_EQ(m.bedge_bc[b], -1);
      EXPECT_EQ(m.bedge_fix[b], 0);
    }
  }
  EXPECT_EQ(top, 8);  // 0.4 m of top edge at size 0.05
  EXPECT_EQ(bottom, 20);
  try {
    test::model_from_scene(mech_scene("[[boundary]]\nbox = [0.3, 0.05, 0.7, 0.15]\nfix_x = true\n"));
    FAIL() << "an empty box should be an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("boundary[0]: box contains no boundary edge midpoint"), std::string::npos)
        << e.what();
  }
}

namespace {
/// Smallest vertical gap between the two faces of the slot of a C-shaped body whose upper arm is pushed
/// down 0.01 m past closing the 0.04 m slot: negative where the faces overlap.
double slot_gap(bool contact) {
  const std::string s =
      "[domain]\npolygon = [[0.0, 0.0], [1.0, 0.0], [1.0, 0.2], [0.2, 0.2], [0.2, 0.24], [1.0, 0.24], [1.0, 0.44], "
      "[0.0, 0.44]]\n[mesh]\nsize = 0.05\n[physics]\nmechanics = true\n[rock]\nyoung_modulus = 10e9\n"
      "[mechanics]\ncontact = " + std::string(contact ? "true" : "false") +
      "\n[[boundary]]\nbox = [-0.01, -0.01, 1.01, 0.01]\nfix_x = true\nfix_y = true\n"
      "[[boundary]]\nbox = [0.6, 0.43, 1.01, 0.45]\nvelocity = [0.0, -1.0]\n[time]\nend = 0.05\noutput_interval = 0.05\n";
  const Model m = test::model_from_scene(s);
  const std::string dir = test::temp_dir();
  const RunOptions o = test::written_model(m, dir);
  run_cpu(m, o);
  const auto ux = test::output_field(o.results_path, -1, schema::kDisplacementX);
  const auto uy = test::output_field(o.results_path, -1, schema::kDisplacementY);
  std::vector<std::pair<double, double>> low, top;
  for (std::size_t c = 0; c < ux.size(); ++c) {
    const double X = m.vx[m.tri_vertex[c]], Y = m.vy[m.tri_vertex[c]];
    if (X < 0.3) continue;
    if (std::fabs(Y - 0.2) < 1e-9) low.push_back({X + ux[c], Y + uy[c]});
    if (std::fabs(Y - 0.24) < 1e-9) top.push_back({X + ux[c], Y + uy[c]});
  }
  std::sort(low.begin(), low.end());
  double gap = INFINITY;
  for (const auto& [x, y] : top) {
    auto it = std::lower_bound(low.begin(), low.end(), std::make_pair(x, -1e300));
    if (it == low.begin() || it == low.end()) continue;
    const auto& [xa, ya] = *(it - 1);
    const auto& [xb, yb] = *it;
    gap = std::fmin(gap, y - (ya + (yb - ya) * (x - xa) / (xb - xa)));
  }
  return gap;
}
}  // namespace

TEST(MechanicsModule, ContactKeepsTheFacesOfAClosingSlotApart) {
  const double with = slot_gap(true), without = slot_gap(false);
  std::printf("slot: smallest gap %.3g m with contact, %.3g m without\n", with, without);
  // The penalty lets the faces overlap by about 2 eps h / joint_penalty = 2.5e-4 m at the 2.5 % strain
  // each arm carries; without contact the arm passes through by the full 0.01 m.
  EXPECT_GT(with, -3e-4);
  EXPECT_LT(without, -5e-3);
}

namespace {
/// A 1 x 2 m block (E = 10 GPa, nu = 0.25, rho = 2500, h = 0.1) under a suddenly applied
/// 5 MPa top traction, bottom on rollers: mean top displacement at each output, and the results file.
struct LoadedBlock {
  std::vector<double> t, uy;
  std::string results;
};
LoadedBlock load_block(const std::string& mechanics, double t_end, double interval, const std::string& top = "") {
  const std::string s =
      "[domain]\nrectangle = [0.0, 0.0, 1.0, 2.0]\n[mesh]\nsize = 0.1\n[physics]\nmechanics = true\n"
      "[rock]\ndensity = 2500.0\nyoung_modulus = 10e9\npoisson_ratio = 0.25\n[mechanics]\n" + mechanics +
      "[[boundary]]\nside = \"bottom\"\nfix_y = true\n[[boundary]]\nbox = [-0.01, -0.01, 0.11, 0.01]\nfix_x = true\n"
      "[[boundary]]\nside = \"top\"\ntraction = [0.0, -5e6]\n" + top + "[time]\nend = " + std::to_string(t_end) +
      "\noutput_interval = " + std::to_string(interval) + "\nmax_outputs = 1e5\n";
  const Model m = test::model_from_scene(s);
  LoadedBlock b;
  const RunOptions o = test::written_model(m, test::temp_dir());
  b.results = o.results_path;
  run_cpu(m, o);
  for (long long i = 0; i < test::output_count(b.results); ++i) {
    b.t.push_back(test::output_time(b.results, i));
    const auto uy = test::output_field(b.results, i, schema::kDisplacementY);
    double top = 0;
    int n = 0;
    for (std::size_t c = 0; c < uy.size(); ++c)
      if (m.vy[m.tri_vertex[c]] > 2.0 - 1e-9) {  // the corners on the loaded edge
        top -= uy[c];
        ++n;
      }
    b.uy.push_back(top / n);
  }
  return b;
}
}  // namespace

TEST(MechanicsModule, QuasiStaticDefaultSettlesASuddenlyLoadedBlockWithinTwoPeriods) {
  // The load's mode, the column's lowest axial one, fixed-free: T1 = 4 L / c, c = sqrt(E / (rho (1 - nu^2))),
  // lengthened by the joints' compliance as the square root of the settled over the elastic displacement.
  const double elastic = 5e6 * 2.0 * (1 - 0.25 * 0.25) / 10e9;  // 0.9375 mm, plane strain
  const double t1_elastic = 4 * 2.0 / std::sqrt(10e9 / (2500 * (1 - 0.25 * 0.25)));
  const LoadedBlock q = load_block("", 16 * t1_elastic, t1_elastic / 8);
  const double settled = q.uy.back();
  const double T1 = t1_elastic * std::sqrt(settled / elastic);
  const double omega1 = test::summary_value(q.results, "omega1_estimate");
  auto at = [&](const LoadedBlock& b, double t) {
    std::size_t i = 0;
    while (i + 1 < b.t.size() && b.t[i] < t) ++i;
    return i;
  };
  const std::size_t i2 = at(q, 2 * T1), i8 = at(q, 8 * T1);
  const double ratio8 = test::output_field(q.results, static_cast<long long>(i8), schema::kQuasiStatic)[2];
  std::printf("block: last omega_1 estimate %.4g 1/s; T1 %.3g ms (elastic column %.3g ms); top %.5g mm at 2 T1, settled %.5g mm "
              "(%+.2f%% of it), elasticity %.5g mm (%+.2f%%); unbalanced-force ratio %.2g at "
              "8 T1, %.2g at the end; kinetic/strain energy %.2g\n",
              omega1, 1e3 * T1, 1e3 * t1_elastic, 1e3 * q.uy[i2], 1e3 * settled, 100 * (q.uy[i2] / settled - 1),
              1e3 * elastic, 100 * (settled / elastic - 1), ratio8,
              test::summary_value(q.results, "unbalanced_force_ratio"),
              test::summary_value(q.results, "kinetic_energy_ratio"));
  ASSERT_GT(q.t.back(), 10 * T1);
  EXPECT_NEAR(q.uy[i2], settled, 0.01 * settled);  // at its static solution within two periods
  for (std::size_t i = i2; i < q.uy.size(); ++i) EXPECT_NEAR(q.uy[i], settled, 0.01 * settled) << q.t[i];
  EXPECT_LE(ratio8, 1e-5);
  EXPECT_LT(test::summary_value(q.results, "kinetic_energy_ratio"), 1e-6);
  EXPECT_NEAR(settled, elastic, 0.01 * elastic);  // the implicit intact joints add no compliance

  // The dynamic regime, same defaults otherwise, still rings at 2 T1.
  const LoadedBlock d = load_block("regime = \"dynamic\"\n", 2.5 * T1, T1 / 8);
  double swing = 0;
  for (std::size_t i = at(d, 1.5 * T1); i < d.uy.size(); ++i) swing = std::fmax(swing, std::fabs(d.uy[i] / settled - 1));
  std::printf("block, dynamic: largest departure from the settled value between 1.5 and 2.5 T1: %.0f%%\n", 100 * swing);
  EXPECT_GT(swing, 0.1);
}

TEST(MechanicsModule, EnergyBalanceOfASuddenlyLoadedBlockClosesInEveryRegime) {
  // Work of the top traction = strain (with the joints) + kinetic + dissipated, within 1 % (docs/numerics.md).
  const double t1 = 4 * 2.0 / std::sqrt(10e9 / (2500 * (1 - 0.25 * 0.25)));  // the axial mode's period
  struct Case {
    const char* name;
    const char* mechanics;
  };
  for (const Case& c : {Case{"quasi-static", ""}, Case{"dynamic", "regime = \"dynamic\"\n"},
                        Case{"dynamic, undamped", "regime = \"dynamic\"\ndamping = 0.0\n"}}) {
    const LoadedBlock q = load_block(c.mechanics, 8 * t1, 2 * t1);
    const double w = test::summary_value(q.results, "external_work"), u = test::summary_value(q.results, "stored_energy");
    const double k = test::summary_value(q.results, "kinetic_energy"), d = test::summary_value(q.results, "dissipated_energy");
    const double err = test::summary_value(q.results, "energy_balance_error");
    std::printf("block, %s, 8 T1: external work %.6g J/m = stored %.6g + kinetic %.4g + dissipated %.5g; balance error "
                "%.3f%%\n", c.name, w, u, k, d, 100 * err);
    EXPECT_LT(err, 0.01) << c.name;
    EXPECT_NEAR(err, std::fabs(w - u - k - d) / std::fmax(w, u + k + d), 1e-12) << c.name;
    if (c.mechanics[0] == 0) EXPECT_NEAR(w, 2 * u, 0.01 * w);  // settled: a sudden load does twice the work held
    if (std::string(c.name) == "dynamic, undamped") EXPECT_LT(d, 0.01 * w);
  }
}

TEST(MechanicsModule, EnergyBalanceCountsTheFracturePressureOnTheWalls) {
  // The stability suite's water-filled crack (notch in a fracture path under 5 MPa, walls clamped), with a
  // fluid soft enough that the step resolves its wall spring (omega dt 1.4): the fluid's work on the walls
  // is the energy the solid takes. At water's K_w (omega dt 15) it is not closed (docs/numerics.md).
  const std::string s =
      "[domain]\nrectangle = [-6.0, -6.0, 6.0, 6.0]\n[mesh]\nsize = 1.0\nfracture_size = 0.1\n[physics]\n"
      "fracture_flow = true\nmechanics = true\nfracturing = true\n[fluid]\ndensity = 1000.0\nviscosity = 1.0e-3\n"
      "bulk_modulus = 2.2e7\n[rock]\ndensity = 2700.0\nyoung_modulus = 17.0e9\npoisson_ratio = 0.2\n"
      "tensile_strength = 5.0e6\ncohesion = 2.0e7\nfracture_energy_I = 1000.0\nfracture_energy_II = 1.0e4\n"
      "[in_situ_stress]\nx = 5.0e6\ny = 5.0e6\n[[fracture_path]]\nfrom = [-2.0, 0.0]\nto = [2.0, 0.0]\n"
      "tensile_strength = 0.5e6\nfracture_energy_I = 1.0\naperture = 1e-6\n[[injection]]\nat = [0.0, 0.0]\n"
      "rate = 1e-4\n[[boundary]]\nside = \"left\"\nfix_x = true\n[[boundary]]\nside = \"right\"\nfix_x = true\n"
      "[[boundary]]\nside = \"top\"\nfix_y = true\n[[boundary]]\nside = \"bottom\"\nfix_y = true\n"
      "[time]\nfracture_flow = \"implicit\"\nend = 0.02\noutput_interval = 0.01\n";
  const Model m = test::model_from_scene(s);
  const RunOptions o = test::written_model(m, test::temp_dir());
  run_cpu(m, o);
  const double w = test::summary_value(o.results_path, "fluid_work");
  const double err = test::summary_value(o.results_path, "energy_balance_error");
  std::printf("water-filled crack, K_w 2.2e7: fluid work %.5g J/m = stored %.5g + kinetic %.3g + dissipated %.4g; "
              "wall omega dt %.3g; balance error %.4f%%\n",
              w, test::summary_value(o.results_path, "stored_energy"),
              test::summary_value(o.results_path, "kinetic_energy"),
              test::summary_value(o.results_path, "dissipated_energy"),
              test::summary_value(o.results_path, "fluid_wall_omega_dt"), 100 * err);
  EXPECT_GT(w, 1.0);  // the fluid does work
  EXPECT_EQ(test::summary_value(o.results_path, "external_work"), 0.0);  // clamped walls
  EXPECT_LT(err, 0.01);
}

TEST(MechanicsModule, JointsAtAVertexOfMoreThanSixteenCornersStayExplicitAndTheRunHolds) {
  // A fan of 20 triangles around the origin: its 20 joints (the spokes) meet at a vertex of 20 corners,
  // more than the vertex solve takes; they stay explicit at joint_penalty, and the fan, its rim fixed
  // (every rim edge is labelled "left"), runs under its weight.
  const std::string scene = mech_scene("[[boundary]]\nside = \"left\"\nfix_x = true\nfix_y = true\n"
                                       "[time]\nend = 0.01\noutput_interval = 0.005\n",
                                       "-1.0, -1.0, 1.0, 1.0", "gravity = true\n");
  const mesher::Scene sc = mesher::parse_scene(scene, "fan.toml");
  mesher::TriMesh t;
  const int n = 20;
  t.x.push_back(0);
  t.y.push_back(0);
  for (int k = 0; k < n; ++k) {
    t.x.push_back(std::cos(2 * M_PI * k / n));
    t.y.push_back(std::sin(2 * M_PI * k / n));
  }
  for (int k = 0; k < n; ++k) {
    const std::int32_t a = 1 + k, b = 1 + (k + 1) % n;
    t.tri.insert(t.tri.end(), {0, a, b});
    t.labels[{std::min(a, b), std::max(a, b)}] = mesher::Pslg::Edge{a, b, mesher::Owner::Boundary, 0};
  }
  const Model m = mesher::build_model(sc, t);
  const MechanicsSetup su = make_mechanics_setup(m);
  ASSERT_EQ(m.n_joints(), n);
  EXPECT_EQ(su.fan_fallback, n);
  for (idx j = 0; j < n; ++j) EXPECT_EQ(su.j_implicit[j], 0);
  const std::string dir = test::temp_dir();
  const RunOptions o = test::written_model(m, dir);
  const RunReport r = run_cpu(m, o);
  EXPECT_EQ(r.status, "completed");
  const auto uy = test::output_field(o.results_path, -1, schema::kDisplacementY);
  for (double u : uy) EXPECT_TRUE(std::isfinite(u));
}

TEST(MechanicsModule, QuasiStaticDefaultTracksALoadRampedOverTwentyPeriods) {
  // The block's top traction rises linearly over 20 periods of its lowest mode: from 2 T1 on the top
  // follows the static answer of the load of the moment within 1 % of the final one (the damping's lag
  // is about 2 xi / (omega_1 T_ramp) = 0.8 %).
  const double elastic = 5e6 * 2.0 * (1 - 0.25 * 0.25) / 10e9;
  const double T1 = 4 * 2.0 / std::sqrt(10e9 / (2500 * (1 - 0.25 * 0.25))), ramp = 20 * T1;
  char top[64];
  std::snprintf(top, sizeof top, "ramp = %.9g\n", ramp);
  const LoadedBlock q = load_block("", 24 * T1, T1 / 4, top);
  double worst = 0, lag = 0;
  for (std::size_t i = 0; i < q.t.size(); ++i) {
    if (q.t[i] < 2 * T1) continue;
    const double target = elastic * std::fmin(q.t[i] / ramp, 1.0);
    worst = std::fmax(worst, std::fabs(q.uy[i] - target) / elastic);
    if (q.t[i] < ramp) lag = std::fmax(lag, (target - q.uy[i]) / elastic);
  }
  std::printf("ramp over 20 T1: largest departure from the static answer %.2f%% of the final one (lag during "
              "the ramp %.2f%%); at the end %.5g mm against %.5g mm\n",
              100 * worst, 100 * lag, 1e3 * q.uy.back(), 1e3 * elastic);
  ASSERT_GT(q.t.back(), 23 * T1);
  EXPECT_LT(worst, 0.01);
  EXPECT_NEAR(q.uy.back(), elastic, 0.01 * elastic);
}

TEST(MechanicsModule, MassScalingSlowsTheInertiaNotTheWeight) {
  // A 1 x 2 m column settling under its own weight, quasi-static defaults: its static sag does not depend on
  // the mass scaling, and x100 equals a hundredfold density bitwise when gravity is off.
  auto column = [](const std::string& rock, const std::string& mech, bool gravity, double t_end) {
    const std::string s =
        "[domain]\nrectangle = [0.0, 0.0, 1.0, 2.0]\n[mesh]\nsize = 0.2\n[physics]\nmechanics = true\n" +
        std::string(gravity ? "gravity = true\n" : "") + "[rock]\nyoung_modulus = 1e9\npoisson_ratio = 0.25\n" +
        rock + "[mechanics]\n" + mech +
        "[[boundary]]\nside = \"bottom\"\nfix_y = true\n[[boundary]]\nbox = [-0.01, -0.01, 0.21, 0.01]\n"
        "fix_x = true\n[[boundary]]\nside = \"top\"\ntraction = [0.0, -1e5]\n[time]\nend = " +
        std::to_string(t_end) + "\noutput_interval = " + std::to_string(t_end / 4) + "\n";
    const Model m = test::grid_model(s, 5, 10);
    const RunOptions o = test::written_model(m, test::temp_dir());
    run_cpu(m, o);
    return o.results_path;
  };
  const double t1 = 4 * 2.0 / std::sqrt(1e9 / 2500);  // fixed-free column, about 10 ms
  const std::string a = column("density = 2.5e5\n", "", false, 4 * t1);
  const std::string b = column("density = 2500.0\n", "mass_scaling = 100.0\n", false, 4 * t1);
  EXPECT_EQ(test::output_field(a, -1, schema::kDisplacementY), test::output_field(b, -1, schema::kDisplacementY));
  EXPECT_EQ(test::summary_value(b, "mass_scaling"), 100.0);

  const std::string real = column("density = 2500.0\n", "", true, 20 * t1);
  const std::string scaled = column("density = 2500.0\n", "mass_scaling = 100.0\n", true, 200 * t1);
  const auto ur = test::output_field(real, -1, schema::kDisplacementY);
  const auto us = test::output_field(scaled, -1, schema::kDisplacementY);
  const double top_r = *std::min_element(ur.begin(), ur.end()), top_s = *std::min_element(us.begin(), us.end());
  std::printf("column under weight and 0.1 MPa: top %.6g mm at the rock's inertia, %.6g mm at x100 (%+.3f%%); "
              "kinetic/strain energy %.2g and %.2g\n",
              1e3 * top_r, 1e3 * top_s, 100 * (top_s / top_r - 1), test::summary_value(real, "kinetic_energy_ratio"),
              test::summary_value(scaled, "kinetic_energy_ratio"));
  EXPECT_NEAR(top_s, top_r, 1e-3 * std::fabs(top_r));
}

TEST(MechanicsSetup, ADfnOfManyFracturesSharesOneMaterialPerFrictionAngle) {
  // 300 random fractures in a mechanics scene: more than the 126 materials an int8 index holds, had
  // each its own; they differ only by friction, so they share one per angle and the run starts.
  const std::string scene =
      "[domain]\nrectangle = [0.0, 0.0, 4.0, 4.0]\n[mesh]\nsize = 0.2\n[physics]\nmechanics = true\n"
      "[rock]\nyoung_modulus = 10e9\npoisson_ratio = 0.2\n"
      "[[fracture_set]]\nflow = \"impervious\"\nrandom = { seed = 5, count = 300, length = 0.3 }\n"
      "[[fracture]]\nfrom = [0.1, 3.9]\nto = [3.9, 3.9]\nflow = \"impervious\"\nfriction_angle = 20.0\n"
      "[[boundary]]\nside = \"bottom\"\nfix_y = true\n[[boundary]]\nside = \"top\"\ntraction = [0.0, -1e6]\n"
      "[time]\nend = 1.0\n";
  const Model m = test::model_from_scene(scene);
  ASSERT_EQ(m.frac_friction.size(), 301u);
  const MechanicsSetup ms = make_mechanics_setup(m);
  EXPECT_EQ(ms.materials.size(), 3u);  // rock, the set's (the rock's 30 degrees), the one at 20 degrees
  for (idx j = 0; j < m.n_joints(); ++j)
    if (m.joint_kind[j] == static_cast<std::int8_t>(JointKind::Fracture)) {
      const double want = m.frac_friction[m.joint_fracture[j]];
      EXPECT_NEAR(std::atan(ms.materials[ms.j_material[j]].tan_phi) * 180 / M_PI, want, 1e-9) << "joint " << j;
    }
  RunOptions o = test::written_model(m, test::temp_dir());
  o.max_steps = 20;
  EXPECT_NO_THROW(run_cpu(m, o));
}

namespace {
struct Column {
  Model m;
  std::string results;
};
/// A 1 x 2 m column on a grid of 0.1 m squares (E = 1e10, nu = 0.25) with `zone` appended, rollers on
/// its sides and bottom, 1e5 Pa on top, settled quasi-statically for 0.02 s (the soft layer's lowest
/// period is about 2 ms).
Column layered_column(const std::string& zone) {
  const std::string s =
      "[domain]\nrectangle = [-0.5, -1.0, 0.5, 1.0]\n[mesh]\nsize = 0.1\n[physics]\nmechanics = true\n"
      "[rock]\ndensity = 2700.0\nyoung_modulus = 1e10\npoisson_ratio = 0.25\n" + zone +
      "[[boundary]]\nside = \"left\"\nfix_x = true\n[[boundary]]\nside = \"right\"\nfix_x = true\n"
      "[[boundary]]\nside = \"bottom\"\nfix_y = true\n[[boundary]]\nside = \"top\"\ntraction = [0.0, -1e5]\n"
      "[time]\nend = 0.02\noutput_interval = 0.01\n";
  Column c{test::grid_model(s, 10, 20), ""};
  const RunOptions o = test::written_model(c.m, test::temp_dir());
  run_cpu(c.m, o);
  c.results = o.results_path;
  return c;
}
}  // namespace

TEST(MechanicsModule, LayeredColumnSettlesAsItsTwoRocksInSeries) {
  // The lower half 10 times stiffer ([[rock_zone]]): in uniaxial strain each layer shortens by
  // sigma h / M, M = E (1 - nu) / ((1 + nu) (1 - 2 nu)); every triangle carries sigma_yy = -1e5 Pa.
  const Column c = layered_column("[[rock_zone]]\nbox = [-1.0, -1.0, 1.0, 0.0]\nyoung_modulus = 1e11\n");
  const auto M = [](double E) { return E * 0.75 / (1.25 * 0.5); };
  const double top_ref = 1e5 * (1 / M(1e10) + 1 / M(1e11)), mid_ref = 1e5 / M(1e11);
  const auto uy = test::output_field(c.results, -1, schema::kDisplacementY);
  double top = 0, mid = 0;
  int nt = 0, nm = 0;
  for (std::size_t k = 0; k < uy.size(); ++k) {
    const double y = c.m.vy[c.m.tri_vertex[k]];
    if (y > 1 - 1e-9) top -= uy[k], ++nt;
    if (std::fabs(y) < 1e-9) mid -= uy[k], ++nm;
  }
  top /= nt;
  mid /= nm;
  const auto syy = test::output_field(c.results, -1, schema::kStressYY);
  double worst = 0;
  for (double v : syy) worst = std::max(worst, std::fabs(v / -1e5 - 1));
  std::printf("layered column: top %.6g mm (series %.6g, %+.3f %%), interface %.6g mm (%.6g, %+.3f %%), sigma_yy "
              "within %.3f %%; energy balance %.3g %%\n", 1e3 * top, 1e3 * top_ref, 100 * (top / top_ref - 1), 1e3 * mid,
              1e3 * mid_ref, 100 * (mid / mid_ref - 1), 100 * worst,
              100 * test::summary_value(c.results, "energy_balance_error"));
  EXPECT_NEAR(top, top_ref, 0.005 * top_ref);
  EXPECT_NEAR(mid, mid_ref, 0.02 * mid_ref);
  EXPECT_LT(worst, 0.01);
  EXPECT_LT(test::summary_value(c.results, "energy_balance_error"), 0.01);
}

TEST(MechanicsModule, ARockZoneOfTheRocksOwnValuesChangesNoBit) {
  // The zone path (per-triangle constants, per-joint E, zone joint materials) must be the one-rock path
  // where the values agree.
  const Column one = layered_column("");
  const Column two = layered_column("[[rock_zone]]\nbox = [-1.0, -1.0, 1.0, 0.0]\n");
  ASSERT_EQ(two.m.n_zones(), 1);
  for (const char* f : {schema::kDisplacementX, schema::kDisplacementY, schema::kStressYY})
    EXPECT_EQ(test::output_field(one.results, -1, f), test::output_field(two.results, -1, f)) << f;
}
