// Hydro-mechanical coupling (eq 11, 25-26): undrained response and consolidation on a column.
#include <gtest/gtest.h>

#include <Eigen/Sparse>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "backend/array.hpp"
#include "cst.hpp"
#include "model.hpp"
#include "fixtures.hpp"
#include "grid_model.hpp"
#include "results_read.hpp"
#include "run_options.hpp"
#include "simulation.hpp"
#include "state.hpp"
#include "temp_dir.hpp"

using namespace hfdem;

namespace {
// Terzaghi's column (SPEC terzaghi): G = 2e8, K = 5e8, M = 4e9, alpha = 1; stiff joints, scaled density.
std::string column(const std::string& permeability, double t_end, bool drained_top = true) {
  return "[domain]\nrectangle = [0.0, 0.0, 1.0, 10.0]\n[mesh]\nsize = 0.5\n[physics]\npore_flow = true\n"
         "mechanics = true\n[rock]\npermeability = " + permeability +
         "\nbiot_coefficient = 1.0\nbiot_modulus = 4.0e9\ndensity = 2.0e5\nyoung_modulus = 5.294117647e8\n"
         "poisson_ratio = 0.3235294118\n[mechanics]\nmass_damping = 15.0\njoint_penalty = 1000.0\n"
         "[[boundary]]\nside = \"top\"\n" + std::string(drained_top ? "pore_pressure = 0.0\n" : "") +
         "traction = [0.0, -1.0e5]\n"
         "[[boundary]]\nside = \"left\"\nfix_x = true\n[[boundary]]\nside = \"right\"\nfix_x = true\n"
         "[[boundary]]\nside = \"bottom\"\nfix_y = true\n[time]\nend = " + std::to_string(t_end) +
         "\noutput_interval = " + std::to_string(t_end) + "\n";
}
constexpr double kG = 2e8, kK = 5e8, kM = 4e9, kPz = 1e5;
}  // namespace

TEST(Coupling, UndrainedLoadGivesTheSkemptonPressureP0) {
  // Sealed: the load is shared by the skeleton and the fluid, p = alpha Pz / (alpha1 S) everywhere.
  const Model m = test::grid_model(column("8e-12", 1.0, false), 2, 20);
  const std::string dir = test::temp_dir();
  const RunOptions o = test::written_model(m, dir);
  run_cpu(m, o);
  const double a1 = kK + 4 * kG / 3, S = 1 / kM + 1 / a1, P0 = kPz / (a1 * S);
  const auto p = test::output_field(o.results_path, -1, schema::kPorePressure);
  double lo = 1e300, hi = -1e300;
  for (std::size_t k = 0; k < p.size(); ++k) {
    lo = std::fmin(lo, p[k]);
    hi = std::fmax(hi, p[k]);
  }
  std::printf("undrained: p in [%.6g, %.6g] Pa, P0 = %.6g Pa\n", lo, hi, P0);
  EXPECT_NEAR(lo, P0, 0.01 * P0);
  EXPECT_NEAR(hi, P0, 0.01 * P0);
  // the settlement is the undrained one, Pz H / (alpha1 + alpha^2 M)
  const auto uy = test::output_field(o.results_path, -1, schema::kDisplacementY);
  double top = 0;
  int n = 0;
  for (std::size_t c = 0; c < uy.size(); ++c)
    if (m.vy[m.tri_vertex[c]] > 9.99) {
      top -= uy[c];
      ++n;
    }
  const double ref = kPz * 10 / (a1 + kM);
  EXPECT_NEAR(top / n, ref, 0.03 * ref);
}

namespace {
/// Opening at the origin: the mean y of `uy_of(corner)` over the corners there in triangles above the
/// crack, less the mean below.
template <class U>
double origin_opening(const Model& m, U uy_of) {
  double up = 0, down = 0;
  int nu = 0, nd = 0;
  for (idx e = 0; e < m.n_triangles(); ++e) {
    double cy = 0;
    for (int k = 0; k < 3; ++k) cy += m.vy[m.tri_vertex[3 * e + k]] / 3;
    for (int k = 0; k < 3; ++k) {
      const idx v = m.tri_vertex[3 * e + k];
      if (std::hypot(m.vx[v], m.vy[v]) > 1e-9) continue;
      (cy > 0 ? up : down) += uy_of(3 * e + k);
      ++(cy > 0 ? nu : nd);
    }
  }
  EXPECT_GT(nu, 0);
  EXPECT_GT(nd, 0);
  return up / std::fmax(nu, 1) - down / std::fmax(nd, 1);
}

/// Static small-strain plane-strain FE solution of a model's own mesh (CST, one node per pore node: the
/// corners joined by non-fracture joints), every boundary vertex fixed, pressure p on the pre-existing fractures'
/// faces: the opening at the origin (upper minus lower corner), the static answer the coupled solver must
/// settle to on that mesh.
double static_fe_opening(const Model& m, double p, double E, double nu) {
  // The mesher's pore nodes are exactly these groups where no fracture path splits them (none here).
  EXPECT_TRUE(m.path_tensile.empty());
  const std::vector<std::int32_t>& node = m.tri_pore;
  const idx nn = m.n_pore();
  auto corner = [&](idx j, int side, int k) { return 3 * m.joint_tri[2 * j + side] + (m.joint_edge[2 * j + side] + k) % 3; };
  std::vector<bool> fixed(nn, false);
  for (idx b = 0; b < m.n_bedges(); ++b)
    for (int k = 0; k < 2; ++k) fixed[node[3 * m.bedge_tri[b] + (m.bedge_edge[b] + k) % 3]] = true;
  const double lam = E * nu / ((1 + nu) * (1 - 2 * nu)), G = E / (2 * (1 + nu));
  std::vector<Eigen::Triplet<double>> trip;
  Eigen::VectorXd f = Eigen::VectorXd::Zero(2 * nn);
  for (idx e = 0; e < m.n_triangles(); ++e) {
    double x[3], y[3];
    for (int i = 0; i < 3; ++i) {
      x[i] = m.vx[m.tri_vertex[3 * e + i]];
      y[i] = m.vy[m.tri_vertex[3 * e + i]];
    }
    const Eigen::Matrix<double, 6, 6> K = cst_stiffness(x, y, lam, G);
    for (int i = 0; i < 6; ++i)
      for (int k = 0; k < 6; ++k) {
        const idx r = 2 * node[3 * e + i / 2] + i % 2, c = 2 * node[3 * e + k / 2] + k % 2;
        if (!fixed[r / 2] && !fixed[c / 2]) trip.emplace_back(r, c, K(i, k));
      }
  }
  for (idx j = 0; j < m.n_joints(); ++j) {
    if (static_cast<JointKind>(m.joint_kind[j]) != JointKind::Fracture) continue;
    for (int side = 0; side < 2; ++side) {  // p L / 2 on each corner of the face, along its outward normal
      const idx c0 = corner(j, side, 0), c1 = corner(j, side, 1);
      const double dx = m.vx[m.tri_vertex[c1]] - m.vx[m.tri_vertex[c0]], dy = m.vy[m.tri_vertex[c1]] - m.vy[m.tri_vertex[c0]];
      for (idx c : {c0, c1}) {  // counter-clockwise edge: outward normal (dy, -dx); the pressure pushes inward
        f[2 * node[c]] -= 0.5 * p * dy;
        f[2 * node[c] + 1] += 0.5 * p * dx;
      }
    }
  }
  for (idx n = 0; n < nn; ++n)
    if (fixed[n]) {
      trip.emplace_back(2 * n, 2 * n, 1.0);
      trip.emplace_back(2 * n + 1, 2 * n + 1, 1.0);
      f[2 * n] = f[2 * n + 1] = 0;
    }
  Eigen::SparseMatrix<double> K(2 * nn, 2 * nn);
  K.setFromTriplets(trip.begin(), trip.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(K);
  const Eigen::VectorXd u = solver.solve(f);
  return origin_opening(m, [&](idx c) { return u[2 * node[c] + 1]; });
}
}  // namespace

TEST(Coupling, PressurizedStaticCrackOpensAsSneddonsEllipse) {
  // A pre-existing crack of half-length c = 0.1 m in a 2 x 2 m block (edges fixed), filled by an injection
  // at its centre: the fracture pressure pushes the faces apart (eq 23), the aperture follows the opening
  // and the nodes' volume change enters eq 3. Sneddon (plane strain): w(0) = 4 (1 - nu^2) p c / E.
  // A very compressible fluid (2.2e5 Pa) and a high k_f keep the pressure uniform at a stable step.
  const std::string s =
      "[domain]\nrectangle = [-1.0, -1.0, 1.0, 1.0]\n[mesh]\nsize = 0.1\nfracture_size = 0.01\n[physics]\n"
      "fracture_flow = true\nmechanics = true\n[fluid]\nbulk_modulus = 2.2e5\n[rock]\nyoung_modulus = 10e9\n"
      "poisson_ratio = 0.2\n[mechanics]\nmass_damping = 2000.0\njoint_penalty = 30.0\n"
      "[[fracture]]\nfrom = [-0.1, 0.0]\nto = [0.1, 0.0]\naperture = 1e-6\npermeability = 1e-6\n"
      "[[injection]]\nat = [0.0, 0.0]\nrate = 1e-4\n"
      "[[boundary]]\nside = \"left\"\nfix_x = true\nfix_y = true\n[[boundary]]\nside = \"right\"\nfix_x = true\n"
      "fix_y = true\n[[boundary]]\nside = \"top\"\nfix_x = true\nfix_y = true\n[[boundary]]\nside = \"bottom\"\n"
      "fix_x = true\nfix_y = true\n[time]\nend = 0.005\noutput_interval = 0.005\n";
  const Model m = test::model_from_scene(s);
  const std::string dir = test::temp_dir();
  const RunOptions o = test::written_model(m, dir);
  run_cpu(m, o);
  const auto pf = test::output_field(o.results_path, -1, schema::kFracturePressure);
  const auto uy = test::output_field(o.results_path, -1, schema::kDisplacementY);
  double p0 = 0, best = 1e300, pmin = 1e300, pmax = -1e300;
  for (idx c = 0; c < m.n_fnodes(); ++c) {
    const idx v = m.fnode_vertex[c];
    const double r = std::hypot(m.vx[v], m.vy[v]);
    if (r < best) {
      best = r;
      p0 = pf[c];
    }
    pmin = std::fmin(pmin, pf[c]);
    pmax = std::fmax(pmax, pf[c]);
  }
  const double w = origin_opening(m, [&](idx c) { return uy[c]; }), ref = 4 * (1 - 0.04) * p0 * 0.1 / 10e9;
  const double fe = static_fe_opening(m, p0, 10e9, 0.2);
  std::printf("Sneddon: p = %.4g Pa (range %.4g..%.4g), centre opening %.4g m; static FE of the mesh %.4g m "
              "(%+.2f%%); Sneddon %.4g m (%+.2f%%, the mesh's own error %+.2f%%)\n",
              p0, pmin, pmax, w, fe, 100 * (w / fe - 1), ref, 100 * (w / ref - 1), 100 * (fe / ref - 1));
  EXPECT_GT(p0, 1e4);
  EXPECT_LT(pmax - pmin, 0.02 * p0);
  // The coupled run settles to the static answer of its mesh (the pressure's 1 % spread aside); that answer
  // is 7 % below Sneddon at c / 10 along the crack (docs/verification.md: -4.7 % at c / 40).
  EXPECT_NEAR(w, fe, 0.02 * fe);
  EXPECT_GT(test::summary_value(o.results_path, "fluid_wall_omega_dt"), 0.0);  // the wet faces are seen
}

namespace {
/// A weak fracture path on y = 0 in a 6 x 4 m block (edges fixed normal), injection at its centre.
std::string growth_scene(const std::string& mesh_size, const std::string& bulk_modulus) {
  return "[domain]\nrectangle = [-3.0, -2.0, 3.0, 2.0]\n[mesh]\nsize = " + mesh_size +
         "\nfracture_size = 0.05\n[physics]\n"
         "fracture_flow = true\nmechanics = true\nfracturing = true\n[fluid]\nbulk_modulus = " + bulk_modulus +
         "\n[rock]\n"
         "density = 2.7e5\nyoung_modulus = 17e9\npoisson_ratio = 0.2\ntensile_strength = 5e6\ncohesion = 2e7\n"
         "fracture_energy_I = 1000.0\nfracture_energy_II = 1.0e4\n[mechanics]\nmass_damping = 200.0\n"
         "[[fracture_path]]\nfrom = [-3.0, 0.0]\nto = [3.0, 0.0]\ntensile_strength = 0.5e6\nfracture_energy_I = 1.0\n"
         "[[injection]]\nat = [0.0, 0.0]\nrate = 1.0e-4\n"
         "[[boundary]]\nside = \"left\"\nfix_x = true\n[[boundary]]\nside = \"right\"\nfix_x = true\n"
         "[[boundary]]\nside = \"top\"\nfix_y = true\n[[boundary]]\nside = \"bottom\"\nfix_y = true\n"
         "[time]\nend = 0.2\noutput_interval = 0.05\n";
}
}  // namespace

TEST(Coupling, InjectionDrivesAFractureAlongItsPathOnly) {
  // Fluid-driven growth (fracture_flow + mechanics + fracturing): a weak path on y = 0, injection at its
  // centre (notched: its two path joints start broken). The fracture must grow along the path only,
  // about symmetrically, with open apertures where it is broken and the dormant segments closed.
  const std::string s = growth_scene("0.5", "2.2e7");
  const Model m = test::model_from_scene(s);
  const std::string dir = test::temp_dir();
  const RunOptions o = test::written_model(m, dir);
  run_cpu(m, o);
  const long long n = test::output_count(o.results_path);
  ASSERT_EQ(n, 5);
  double prev_len = 0, p_mid = 0;
  for (long long i = 1; i < n; ++i) {
    const auto d = test::output_field(o.results_path, i, schema::kDamage);
    const auto ap = test::output_field(o.results_path, i, schema::kAperture);
    const auto pf = test::output_field(o.results_path, i, schema::kFracturePressure);
    double left = 0, right = 0, len = 0;
    int rock = 0;
    for (idx j = 0; j < m.n_joints(); ++j) {
      if (d[j] < 1) continue;
      if (m.joint_kind[j] != static_cast<std::int8_t>(JointKind::Path)) {
        ++rock;
        continue;
      }
      const idx e = m.joint_tri[2 * j], k = m.joint_edge[2 * j];
      const idx a = m.tri_vertex[3 * e + k], b = m.tri_vertex[3 * e + (k + 1) % 3];
      len += std::hypot(m.vx[b] - m.vx[a], m.vy[b] - m.vy[a]);
      right = std::fmax(right, std::fmax(m.vx[a], m.vx[b]));
      left = std::fmax(left, -std::fmin(m.vx[a], m.vx[b]));
    }
    for (idx g = 0; g < m.n_fsegs(); ++g) {
      if (d[m.fseg_joint[g]] >= 1) EXPECT_GT(ap[g], 1e-6) << "broken segment " << g << " closed at output " << i;
      else EXPECT_EQ(ap[g], 0.0) << "intact segment " << g << " open at output " << i;
    }
    const double p_inj = pf[m.inj_node[0]];
    std::printf("growth: t = %.2f s, broken %.3f m (wings %.3f / %.3f m), injection pressure %.4g Pa\n",
                test::output_time(o.results_path, i), len, right, left, p_inj);
    EXPECT_EQ(rock, 0);
    EXPECT_GE(len, prev_len);
    EXPECT_LE(std::fabs(right - left), 0.1 + 1e-9);
    EXPECT_GT(p_inj, 0);
    if (i == 2) p_mid = p_inj;
    if (i == n - 1) {
      EXPECT_GT(len, 2 * 0.1);  // the notch was 0.1 m
      EXPECT_LT(p_inj, p_mid);  // past breakdown the pressure falls as the fracture grows
    }
    prev_len = len;
  }
}

namespace {
/// Eq 30, the Terzaghi pressure at `depth` below the drained top of the 10 m column, consolidation
/// coefficient c.
double terzaghi_pressure(double depth, double t, double c, double p0) {
  double s = 0;
  for (int m = 0; m < 400; ++m) {
    const double a = M_PI / 2 * (2 * m + 1);
    s += std::sin(a * depth / 10) / a * std::exp(-a * a * c * t / 100);
  }
  return 2 * p0 * s;
}
}  // namespace

TEST(Coupling, StressDependentPermeabilitySlowsConsolidationAsEq27Says) {
  // The Terzaghi column under a 10 MPa in-situ stress, with beta and H of eq 27 chosen so that
  // k = k0 exp(-beta sigma'_m / H) = k0 / 2: the pressure must follow eq 30 at half the consolidation
  // coefficient, and clearly not at the full one. The 1e5 Pa load changes k by under 1 %.
  const double nu = 0.3235294118, s0 = 1e7;
  const double mean_eff = s0 * (2 + 2 * nu) / 3;  // (sxx + syy + szz)/3 with szz = nu (sxx + syy), p = 0
  char rock[200];
  std::snprintf(rock, sizeof rock, "permeability_beta = 1.0\npermeability_modulus = %.12g\n", mean_eff / std::log(2.0));
  std::string s = column("8e-12", 2.0);
  s.replace(s.find("[rock]\n"), 7, std::string("[rock]\n") + rock);
  s += "[in_situ_stress]\nx = 1.0e7\ny = 1.0e7\n";
  const Model m = test::grid_model(s, 2, 20);
  ASSERT_EQ(m.params.permeability_beta, 1.0);
  const std::string dir = test::temp_dir();
  const RunOptions o = test::written_model(m, dir);
  run_cpu(m, o);
  const double a1 = kK + 4 * kG / 3, S = 1 / kM + 1 / a1, P0 = kPz / (a1 * S), c = 8e-12 / (1e-3 * S);
  const long long last = test::output_count(o.results_path) - 1;
  ASSERT_NEAR(test::output_time(o.results_path, last), 2.0, 1e-9);
  const auto p = test::output_field(o.results_path, last, schema::kPorePressure);
  double err_half = 0, err_full = 0;
  for (idx k = 0; k < m.n_pore(); ++k) {
    const double depth = 10 - m.vy[m.pore_vertex[k]];
    err_half = std::fmax(err_half, std::fabs(p[k] - terzaghi_pressure(depth, 2.0, c / 2, P0)) / P0);
    err_full = std::fmax(err_full, std::fabs(p[k] - terzaghi_pressure(depth, 2.0, c, P0)) / P0);
  }
  std::printf("eq 27: at t = 2 s, max |p - eq 30| = %.2f%% of P0 with c/2, %.2f%% with c\n", 100 * err_half,
              100 * err_full);
  EXPECT_LT(err_half, 0.03);
  EXPECT_GT(err_full, 0.10);
}

TEST(Coupling, PoreFlowFasterThanTheSolidIsSubcycledAndAgreesWithAnUnsubcycledRun) {
  // The Terzaghi column 25 times more permeable: the pore step (3.9e-5 s) falls below the solid's
  // (6.1e-5 s), and the pore flow takes two substeps per mechanics step. Stiffer joints (penalty 4000)
  // halve the solid's step to 3.0e-5 s, below the pore step: no substeps. The two runs must agree on the
  // pressure at t = 0.5 s; both are about 6 % of P0 off eq 30 there, the start-up transient of a column
  // consolidating this fast (ct/H^2 = 0.64).
  std::vector<double> pressure[2];
  for (int stiff = 0; stiff < 2; ++stiff) {
    std::string s = column("2e-10", 0.5);
    if (stiff) s.replace(s.find("joint_penalty = 1000.0"), 22, "joint_penalty = 4000.0");
    s.replace(s.find("joint_penalty"), 0, "intact_joints = \"explicit\"\n");  // the penalty sets the solid's step
    const Model m = test::grid_model(s, 2, 20);
    const std::string dir = test::temp_dir();
    const RunOptions o = test::written_model(m, dir);
    run_cpu(m, o);
    const double steps = test::summary_value(o.results_path, "steps");
    const double pore_steps = test::summary_value(o.results_path, "pore_flow_steps");
    EXPECT_EQ(pore_steps, (stiff ? 1 : 2) * steps);
    const long long last = test::output_count(o.results_path) - 1;
    ASSERT_NEAR(test::output_time(o.results_path, last), 0.5, 1e-9);
    pressure[stiff] = test::output_field(o.results_path, last, schema::kPorePressure);
    const double a1 = kK + 4 * kG / 3, S = 1 / kM + 1 / a1, P0 = kPz / (a1 * S), c = 2e-10 / (1e-3 * S);
    double err = 0;
    for (idx k = 0; k < m.n_pore(); ++k)
      err = std::fmax(err, std::fabs(pressure[stiff][k] - terzaghi_pressure(10 - m.vy[m.pore_vertex[k]], 0.5, c, P0)) / P0);
    std::printf("pore subcycling: penalty %s, %.0f pore steps in %.0f mechanics steps; max |p - eq 30| = %.2f%% of P0\n",
                stiff ? "4000" : "1000", pore_steps, steps, 100 * err);
  }
  ASSERT_EQ(pressure[0].size(), pressure[1].size());
  const double a1 = kK + 4 * kG / 3, S = 1 / kM + 1 / a1, P0 = kPz / (a1 * S);
  double diff = 0;
  for (std::size_t k = 0; k < pressure[0].size(); ++k) diff = std::fmax(diff, std::fabs(pressure[0][k] - pressure[1][k]));
  std::printf("pore subcycling: runs differ by %.3g%% of P0\n", 100 * diff / P0);
  EXPECT_LT(diff, 0.005 * P0);
}

TEST(Coupling, GrowingFractureHoldsExactlyTheInjectedFluidWithEitherScheme) {
  // Impermeable rock, no boundary outflow: the fluid the fracture nodes hold grows by exactly Q t,
  // through breakage, newly opened (cavitated) nodes, and explicit subcycling or implicit steps.
  // The two schemes agree on the inlet aperture.
  double inlet[2] = {0, 0};
  for (int implicit = 0; implicit < 2; ++implicit) {
    const std::string s = growth_scene("0.5", "2.2e7") + (implicit ? "fracture_flow = \"implicit\"\n" : "");
    const Model m = test::model_from_scene(s);
    ASSERT_EQ(m.params.fracture_implicit, implicit == 1);
    const std::string dir = test::temp_dir();
    const RunOptions o = test::written_model(m, dir);
    run_cpu(m, o);
    const long long n = test::output_count(o.results_path);
    ASSERT_EQ(n, 5);
    auto held = [&](long long i) {
      double v = 0;
      for (double f : test::output_field(o.results_path, i, schema::kFractureFluid)) v += f;
      return v;
    };
    const double v0 = held(0);
    int cavitated = 0;
    for (long long i = 1; i < n; ++i) {
      const double injected = 1e-4 * test::output_time(o.results_path, i);
      EXPECT_NEAR(held(i) - v0, injected, 1e-6 * injected) << "output " << i << (implicit ? " (implicit)" : "");
      const auto pf = test::output_field(o.results_path, i, schema::kFracturePressure);
      const auto fl = test::output_field(o.results_path, i, schema::kFractureFluid);
      for (idx c = 0; c < m.n_fnodes(); ++c) {
        EXPECT_GE(pf[c], 0.0) << "fracture node " << c << " in tension at output " << i;
        cavitated += fl[c] > 0 && pf[c] == 0;
      }
    }
    if (implicit) {  // the solver keeps its ordering while the pattern holds, and redoes it as the crack grows
      const double solves = test::summary_value(o.results_path, "fracture_implicit_solves");
      const double analyses = test::summary_value(o.results_path, "fracture_implicit_analyses");
      EXPECT_GE(analyses, 2.0);
      EXPECT_LT(analyses, 0.5 * solves);
    }
    const auto ap = test::output_field(o.results_path, n - 1, schema::kAperture);
    const idx c = m.inj_node[0];
    for (idx k = m.fnode_seg_begin[c]; k < m.fnode_seg_begin[c + 1]; ++k) inlet[implicit] += ap[m.fnode_seg[k]] / 2;
    std::printf("fluid balance (%s): %d cavitated node-outputs, inlet aperture %.5g m\n",
                implicit ? "implicit" : "explicit", cavitated, inlet[implicit]);
  }
  EXPECT_NEAR(inlet[1], inlet[0], 0.02 * inlet[0]);
}

TEST(Coupling, InjectedFluidIsHeldByFracturesPoresAndTheSolidsVolumeChangeWithAllThreeModules) {
  // Pore flow, fracture flow and mechanics together on the growth scene, with leak-off into a permeable
  // matrix and impervious edges: Q t = the fluid held by the fracture nodes + sum V (p - p0) / M over the
  // pore nodes + alpha (A - A0) summed over the triangles (eq 3, 11, 16-18), with either fracture scheme.
  for (int implicit = 0; implicit < 2; ++implicit) {
    std::string s = growth_scene("0.5", "2.2e7") + (implicit ? "fracture_flow = \"implicit\"\n" : "");
    s.replace(s.find("[physics]\n"), 10, "[physics]\npore_flow = true\n");
    s.replace(s.find("[rock]\n"), 7, "[rock]\npermeability = 1.0e-14\n");
    const Model m = test::model_from_scene(s);
    ASSERT_TRUE(m.params.physics.pore_flow && m.params.physics.fracture_flow && m.params.physics.mechanics);
    const PoreSetup ps = make_pore_setup(m);
    const std::string dir = test::temp_dir();
    const RunOptions o = test::written_model(m, dir);
    run_cpu(m, o);
    const long long n = test::output_count(o.results_path);
    ASSERT_EQ(n, 5);
    const double alpha = m.params.biot_coefficient;
    auto held = [&](long long i, double& fracture, double& pore, double& solid) {
      fracture = pore = solid = 0;
      for (double f : test::output_field(o.results_path, i, schema::kFractureFluid)) {
        EXPECT_GE(f, 0.0) << "a fracture node below empty at output " << i;  // dry nodes resist pore suction
        fracture += f;
      }
      const auto p = test::output_field(o.results_path, i, schema::kPorePressure);
      for (idx k = 0; k < m.n_pore(); ++k) pore += ps.volume[k] * p[k] / ps.biot_modulus[k];
      const auto ux = test::output_field(o.results_path, i, schema::kDisplacementX);
      const auto uy = test::output_field(o.results_path, i, schema::kDisplacementY);
      for (idx e = 0; e < m.n_triangles(); ++e) {
        double x[3], y[3];
        for (int c = 0; c < 3; ++c) {
          x[c] = m.vx[m.tri_vertex[3 * e + c]] + ux[3 * e + c];
          y[c] = m.vy[m.tri_vertex[3 * e + c]] + uy[3 * e + c];
        }
        solid += alpha * 0.5 * ((x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0]));
      }
    };
    // Eq 20: the mesher split the pore nodes along the path; the two faces of an intact path joint act
    // as one node (equal pressures), those of a broken one have their own.
    auto side_pores = [&](idx j, int end, idx& a, idx& b) {
      const idx e0 = m.joint_tri[2 * j], k0 = m.joint_edge[2 * j], e1 = m.joint_tri[2 * j + 1];
      const idx v = m.tri_vertex[3 * e0 + (k0 + end) % 3];
      a = m.tri_pore[3 * e0 + (k0 + end) % 3];
      b = -1;
      for (int c = 0; c < 3; ++c)
        if (m.tri_vertex[3 * e1 + c] == v) b = m.tri_pore[3 * e1 + c];
    };
    int split = 0;
    for (idx j = 0; j < m.n_joints(); ++j)
      if (m.joint_kind[j] == static_cast<std::int8_t>(JointKind::Path))
        for (int end = 0; end < 2; ++end) {
          idx a, b;
          side_pores(j, end, a, b);
          split += a != b;
        }
    EXPECT_GT(split, 0) << "no pore node split along the path";
    double f0, p0, a0;
    held(0, f0, p0, a0);
    for (long long i = 1; i < n; ++i) {
      double f, p, a;
      held(i, f, p, a);
      const auto pp = test::output_field(o.results_path, i, schema::kPorePressure);
      const auto dmg = test::output_field(o.results_path, i, schema::kDamage);
      int intact = 0, broken = 0;
      double jump = 0;
      for (idx j = 0; j < m.n_joints(); ++j) {
        if (m.joint_kind[j] != static_cast<std::int8_t>(JointKind::Path)) continue;
        for (int end = 0; end < 2; ++end) {
          idx ka, kb;
          side_pores(j, end, ka, kb);
          if (ka == kb) continue;
          if (dmg[j] < 1) {
            ++intact;
            EXPECT_EQ(pp[ka], pp[kb]) << "intact path joint " << j << " at output " << i;
          } else {
            ++broken;
            jump = std::fmax(jump, std::fabs(pp[ka] - pp[kb]));
          }
        }
      }
      if (i == n - 1)
        std::printf("eq 20: %d split node pairs on intact path joints, %d on broken ones (largest jump %.3g Pa)\n",
                    intact, broken, jump);
      const double injected = 1e-4 * test::output_time(o.results_path, i);
      std::printf("all three (%s), t = %.2f s: fractures %.6e, pores %.6e, solid volume %.6e of %.6e m^2\n",
                  implicit ? "implicit" : "explicit", test::output_time(o.results_path, i), f - f0, p - p0, a - a0,
                  injected);
      EXPECT_NEAR((f - f0) + (p - p0) + (a - a0), injected, 1e-6 * injected) << "output " << i;
      if (i == n - 1) EXPECT_GT(p - p0, 1e-3 * injected);  // some fluid did leak off into the matrix
    }
  }
}

TEST(Coupling, FractureFlowThatWouldNeedTooManySubstepsStopsWithAMessage) {
  // Water's bulk modulus and a nearly inviscid fluid on this growth scene: the fracture's stable step,
  // 12 mu L^2 / (K a^2), collapses as the notch opens.
  const std::string s = growth_scene("0.4", "2.2e9\nviscosity = 1.0e-9");
  const Model m = test::model_from_scene(s);
  const std::string dir = test::temp_dir();
  const RunOptions o = test::written_model(m, dir);
  try {
    run_cpu(m, o);
    FAIL() << "the run should have stopped";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("substeps per mechanics step at t = "), std::string::npos) << e.what();
  }
}

namespace {
/// The growth scene without its path, growing anywhere at real rock density, the default damping and
/// water's bulk modulus (the fixture's speed knobs undone); `extra` is inserted before the injection.
std::string anywhere_scene(const std::string& extra) {
  std::string s = growth_scene("0.25", "2.2e9");
  s.replace(s.find("density = 2.7e5"), 15, "density = 2700.0");
  s.erase(s.find("mass_damping = 200.0\n"), 21);
  s.erase(s.find("[[fracture_path]]"), s.find("[[injection]]") - s.find("[[fracture_path]]"));
  s.replace(s.find("[mechanics]\n"), 12, "[mechanics]\ngrowth = \"anywhere\"\n");
  s.replace(s.find("tensile_strength = 5e6"), 22, "tensile_strength = 0.5e6");
  s.replace(s.find("fracture_energy_I = 1000.0"), 26, "fracture_energy_I = 1.0");
  s.insert(s.find("[[injection]]"), extra);
  return s + "fracture_flow = \"implicit\"\n";
}
}  // namespace

TEST(Coupling, GrowthAnywhereOpensRockJointsIntoTheNetworkAndHoldsExactlyTheInjectedFluid) {
  // mechanics.growth = "anywhere", no declared path: every rock joint is a dormant segment until it breaks.
  // The injection notches the joints around its node; cracks must grow beyond the notch, carry fluid
  // only where broken, and the fracture nodes must hold exactly Q t (impermeable rock, closed edges).
  // Real rock density, the default damping and water's bulk modulus (the fixture's speed knobs undone).
  const std::string s = anywhere_scene("");
  const Model m = test::model_from_scene(s);
  int rock_path = 0;
  for (idx j = 0; j < m.n_joints(); ++j) rock_path += m.joint_kind[j] == static_cast<std::int8_t>(JointKind::Path);
  ASSERT_EQ(rock_path, m.n_joints());  // every joint may grow
  ASSERT_EQ(m.n_fsegs(), m.n_joints());
  const std::string dir = test::temp_dir();
  const RunOptions o = test::written_model(m, dir);
  run_cpu(m, o);
  const long long n = test::output_count(o.results_path);
  ASSERT_EQ(n, 5);
  const double v0 = [&] {
    double v = 0;
    for (double f : test::output_field(o.results_path, 0, schema::kFractureFluid)) v += f;
    return v;
  }();
  int notch = 0;
  const auto d0 = test::output_field(o.results_path, 0, schema::kDamage);
  for (double d : d0) notch += d >= 1;
  for (long long i = 1; i < n; ++i) {
    double held = 0;
    for (double f : test::output_field(o.results_path, i, schema::kFractureFluid)) held += f;
    const double injected = 1e-4 * test::output_time(o.results_path, i);
    EXPECT_NEAR(held - v0, injected, 1e-6 * injected) << "output " << i;
    const auto d = test::output_field(o.results_path, i, schema::kDamage);
    const auto ap = test::output_field(o.results_path, i, schema::kAperture);
    int broken = 0;
    for (idx g = 0; g < m.n_fsegs(); ++g) {
      const bool b = d[m.fseg_joint[g]] >= 1;
      broken += b;
      if (!b) {
        EXPECT_EQ(ap[g], 0.0) << "intact segment " << g << " carries an aperture at output " << i;
      }
    }
    if (i == n - 1) {
      // How far the cracks reach from the injection, against the toughness-dominated KGD's half-length
      // l_K = 0.9324 (E' Q t / K')^(2/3), K' = 4 sqrt(2/pi) sqrt(E' G_I) (cases/kgd/run.py's K-vertex):
      // the viscous regime's crack is shorter. Spurious breakage (walls ringing) runs far beyond it.
      double reach = 0;
      for (idx j = 0; j < m.n_joints(); ++j) {
        if (!(d[j] >= 1) || d0[j] >= 1) continue;
        const idx e = m.joint_tri[2 * j], k = m.joint_edge[2 * j];
        for (idx v : {m.tri_vertex[3 * e + k], m.tri_vertex[3 * e + (k + 1) % 3]})
          reach = std::fmax(reach, std::hypot(m.vx[v], m.vy[v]));
      }
      const double t = test::output_time(o.results_path, i), e1 = 17e9 / (1 - 0.2 * 0.2);
      const double l_k = 0.9324 * std::pow(e1 * 1e-4 * t / (4 * std::sqrt(2 / M_PI) * std::sqrt(e1 * 1.0)), 2.0 / 3);
      std::printf("growth anywhere: %d triangles, notch %d joints, %d broken at t = %.2f s, reaching %.2f m "
                  "(toughness KGD half-length %.2f m)\n", m.n_triangles(), notch, broken, t, reach, l_k);
      EXPECT_GT(broken, notch) << "no crack grew beyond the notch";
      EXPECT_LT(reach, 2 * l_k) << "the cracks ran far beyond a toughness-dominated crack's length";
    }
  }
}

TEST(Coupling, GrowthAnywhereFromAStarterFractureLeavesTheRockAroundTheInjectionIntact) {
  // An injection on a [[fracture]] (a notch 0.5 m long along x) starts from it: no rock joint is broken
  // at t = 0, and the crack grows from the starter's two tips, fluid held exactly.
  std::string s = anywhere_scene("[[fracture]]\nfrom = [-0.25, 0.0]\nto = [0.25, 0.0]\naperture = 1.0e-5\n");
  s.erase(s.find("fracture_size = 0.05\n"), 21);  // the starter meshed at the rock's size
  const Model m = test::model_from_scene(s);
  const std::string dir = test::temp_dir();
  const RunOptions o = test::written_model(m, dir);
  run_cpu(m, o);
  const long long n = test::output_count(o.results_path);
  ASSERT_EQ(n, 5);
  const auto rock_broken = [&](long long i) {
    const auto d = test::output_field(o.results_path, i, schema::kDamage);
    std::vector<idx> b;
    for (idx j = 0; j < m.n_joints(); ++j)
      if (m.joint_kind[j] == static_cast<std::int8_t>(JointKind::Path) && d[j] >= 1) b.push_back(j);
    return b;
  };
  EXPECT_TRUE(rock_broken(0).empty()) << "rock joints notched at the starter's injection";
  double v0 = 0;
  for (double f : test::output_field(o.results_path, 0, schema::kFractureFluid)) v0 += f;
  double held = 0;
  for (double f : test::output_field(o.results_path, n - 1, schema::kFractureFluid)) held += f;
  const double injected = 1e-4 * test::output_time(o.results_path, n - 1);
  EXPECT_NEAR(held - v0, injected, 1e-6 * injected) << "held " << held << " at first " << v0;
  int left = 0, right = 0;
  for (idx j : rock_broken(n - 1)) {
    const idx e = m.joint_tri[2 * j], k = m.joint_edge[2 * j];
    const double x = 0.5 * (m.vx[m.tri_vertex[3 * e + k]] + m.vx[m.tri_vertex[3 * e + (k + 1) % 3]]);
    left += x < -0.25;
    right += x > 0.25;
  }
  std::printf("growth from a starter: %d rock joints broken left of it, %d right\n", left, right);
  EXPECT_GT(left, 0);
  EXPECT_GT(right, 0);
}

namespace {
/// A closed crack of 1 um residual aperture, water-filled, fed at 1e-6 m^2/s under 5 MPa (the stability
/// suite's water-filled crack, 0.004 s), one output every 10 steps; `walls`: mechanics.fluid_wall.
std::string closed_crack_scene(const std::string& walls) {
  return "[domain]\nrectangle = [-6.0, -6.0, 6.0, 6.0]\n[mesh]\nsize = 1.0\nfracture_size = 0.1\n"
         "[physics]\nfracture_flow = true\nmechanics = true\nfracturing = true\n"
         "[fluid]\ndensity = 1000.0\nviscosity = 1.0e-3\nbulk_modulus = 2.2e9\n"
         "[rock]\ndensity = 2700.0\nyoung_modulus = 17.0e9\npoisson_ratio = 0.2\ntensile_strength = 5.0e6\n"
         "cohesion = 2.0e7\nfracture_energy_I = 1000.0\nfracture_energy_II = 1.0e4\n"
         "[in_situ_stress]\nx = 5e6\ny = 5e6\n[mechanics]\nfluid_wall = \"" + walls + "\"\n"
         "[[fracture_path]]\nfrom = [-2.0, 0.0]\nto = [2.0, 0.0]\ntensile_strength = 0.5e6\nfracture_energy_I = 1.0\n"
         "aperture = 1e-6\n[[injection]]\nat = [0.0, 0.0]\nrate = 1e-6\n"
         "[[boundary]]\nside = \"left\"\nfix_x = true\n[[boundary]]\nside = \"right\"\nfix_x = true\n"
         "[[boundary]]\nside = \"top\"\nfix_y = true\n[[boundary]]\nside = \"bottom\"\nfix_y = true\n"
         "[time]\nfracture_flow = \"implicit\"\nend = 0.004\noutput_interval = 2.571e-5\n";
}
}  // namespace

TEST(Coupling, ImplicitFluidWallsFillAClosedCrackWithoutRinging) {
  // Explicit, the closed walls ring against the fluid's spring: the inlet reads 0 (cavitated) most steps
  // and ~87 MPa in others (docs/robustness.md). With mechanics.fluid_wall = "implicit" it must rise
  // smoothly as the crack fills: from the 10th output on, positive, never falling by more than 1 %, and
  // no node above 10 times the inlet. The last output is left out: the run's shortened last step moves
  // the walls less, and the pressure, which here holds the walls to the fluid's volume, drops 8 % there.
  for (const char* walls : {"implicit", "explicit"}) {
    const Model m = test::model_from_scene(closed_crack_scene(walls));
    const std::string dir = test::temp_dir();
    const RunOptions o = test::written_model(m, dir);
    run_cpu(m, o);
    const long long n = test::output_count(o.results_path);
    ASSERT_GT(n, 100);
    const idx inj = m.inj_node[0];
    int zero = 0, falls = 0;
    double prev = 0, worst = 0;
    for (long long i = 10; i < n - 1; ++i) {
      const auto p = test::output_field(o.results_path, i, schema::kFracturePressure);
      zero += p[inj] <= 0;
      falls += p[inj] < 0.99 * prev;
      prev = p[inj];
      for (double v : p) worst = std::max(worst, p[inj] > 0 ? v / p[inj] : 0.0);
    }
    std::printf("fluid walls %s: inlet %.4g MPa at the end; %d of %lld outputs at 0, %d falls; largest node %.3g x "
                "the inlet; energy balance %.3g %%\n", walls, prev / 1e6, zero, n - 11, falls, worst,
                100 * test::summary_value(o.results_path, "energy_balance_error"));
    if (std::string(walls) == "implicit") {
      EXPECT_EQ(zero, 0);
      EXPECT_EQ(falls, 0);
      EXPECT_LT(worst, 10.0);
    }
  }
}

TEST(Coupling, FastInjectionIntoAClosedCrackWithOutputsJustOffTheStepStaysFinite) {
  // The closed crack fed at 0.1 m^2/s (the stability suite's injection x 100), 400 stable steps with one
  // output every 1.01 of them. Each output used to leave a step of 0.01 dt: the pressure built at walls
  // that barely moved (5 GPa) and the next full step pushed them with it, to a non-finite velocity at
  // step 6. Now the steps toward an output are at least dt / 2: the run ends, every output finite, the
  // pressure bounded and the energy balance within 1 %.
  std::string scene = closed_crack_scene("implicit");
  scene.replace(scene.find("rate = 1e-6"), 11, "rate = 0.1");
  const std::string dir = test::temp_dir();
  RunOptions one = test::written_model(test::model_from_scene(scene), dir);
  one.max_steps = 1;
  run_cpu(test::model_from_scene(scene), one);
  const double dt = test::summary_value(one.results_path, "dt");
  ASSERT_GT(dt, 0.0);
  const auto at = scene.find("end = 0.004");
  char times[120];
  std::snprintf(times, sizeof times, "end = %.17g\noutput_interval = %.17g\n", 400 * dt, 1.01 * dt);
  scene.replace(at, scene.size() - at, times);
  const Model m = test::model_from_scene(scene);
  const RunOptions o = test::written_model(m, test::temp_dir());
  ASSERT_NO_THROW(run_cpu(m, o));
  const long long n = test::output_count(o.results_path);
  EXPECT_GT(n, 390);
  double top = 0;
  for (long long i = 0; i < n; ++i)
    for (const char* f : {schema::kFracturePressure, schema::kVelocityX, schema::kVelocityY})
      for (double v : test::output_field(o.results_path, i, f)) {
        ASSERT_TRUE(std::isfinite(v)) << f << " at output " << i;
        if (f == schema::kFracturePressure) top = std::max(top, v);
      }
  // The walls are relaxed to each step's fluid after the fracture flow, so the next step pushes them with a
  // pressure their room holds: tens of MPa here. Relaxed mid-step instead (before 2026-12-18, the flow's
  // injection then met walls that had not moved for it), the written pressure reached 1.3 GPa at the first
  // output of the stability suite's injection x 100 and that scene's balance read 86 % (docs/robustness.md).
  const double balance = test::summary_value(o.results_path, "energy_balance_error");
  std::printf("injection x 100, outputs 1.01 dt apart: %.0f steps, largest fracture pressure %.3g MPa, energy "
              "balance %.3g %%\n", test::summary_value(o.results_path, "steps"), top / 1e6, 100 * balance);
  EXPECT_LT(top, 100e6);
  EXPECT_LT(balance, 0.01);
}

TEST(Coupling, EnergyBalanceDoesNotDependOnWhereTheDomainSits) {
  // The closed crack under 5 MPa in-situ stress, its model at the origin and moved by 100 m and 1e5 m.
  // Far from the crack the corners creep by less than their coordinates' last bit per step (1e-17 m
  // against 1.4e-14 m at 100 m): counted on their velocities, the joints' in-situ traction did work the
  // positions never did (6.4 % and 146 % over these 0.004 s, scenes meshed in place); counted on the kept
  // gaps' move, 1.10 % and 1.17 %, and 43 % at 1e5 m, where the lost moves showed in the positions too.
  // The solid now works about the bounding box's centre (MechanicsSetup::origin_x): the moved models give
  // the balance and pressure of the one at the origin.
  std::string scene = closed_crack_scene("implicit");
  scene.replace(scene.find("output_interval = 2.571e-5"), 26, "output_interval = 0.002");
  const Model m0 = test::model_from_scene(scene);
  const double by[3] = {0.0, 100.0, 1.0e5};
  double balance[3], top[3];
  for (int k = 0; k < 3; ++k) {
    Model m = m0;
    for (auto& x : m.vx) x += by[k];
    for (auto& y : m.vy) y -= by[k];
    const RunOptions o = test::written_model(m, test::temp_dir());
    run_cpu(m, o);
    balance[k] = test::summary_value(o.results_path, "energy_balance_error");
    const auto p = test::output_field(o.results_path, -1, schema::kFracturePressure);
    top[k] = *std::max_element(p.begin(), p.end());
  }
  std::printf("closed crack, 0.004 s: energy balance %.6g %% at the origin, %.6g %% 100 m away, %.6g %% 1e5 m away; "
              "largest pressure %.10g, %.10g, %.10g Pa\n",
              100 * balance[0], 100 * balance[1], 100 * balance[2], top[0], top[1], top[2]);
  EXPECT_LT(balance[0], 0.02);
  for (int k = 1; k < 3; ++k) {
    EXPECT_NEAR(balance[k], balance[0], 1e-4) << by[k];
    EXPECT_NEAR(top[k], top[0], 1e-6 * top[0]) << by[k];
  }
}

TEST(Coupling, ImplicitFluidWallsGiveTheSameAnswerOnOneAndTwoThreads) {
  // The wall solve moves fans vertex by vertex; each reads only its own corners and the normals taken
  // before any moved, so the thread count cannot change a bit.
  std::string scene = closed_crack_scene("implicit");
  scene.replace(scene.find("end = 0.004"), 11, "end = 0.001");
  const Model m = test::model_from_scene(scene);
  const std::string dir = test::temp_dir();
  RunOptions o = test::written_model(m, dir);
  for (int threads : {1, 2}) {
    set_cpu_threads(threads);
    o.results_path = dir + "/t" + std::to_string(threads) + ".h5";
    run_cpu(m, o);
  }
  set_cpu_threads(0);
  for (const char* f : {schema::kFracturePressure, schema::kDisplacementX, schema::kDisplacementY, schema::kAperture})
    EXPECT_EQ(test::output_field(dir + "/t1.h5", -1, f), test::output_field(dir + "/t2.h5", -1, f)) << f;
  EXPECT_EQ(test::summary_value(dir + "/t1.h5", "energy_balance_error"),
            test::summary_value(dir + "/t2.h5", "energy_balance_error"));
}
