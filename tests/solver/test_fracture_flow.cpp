// Fracture flow (eq 1-3), junctions, exchange (eq 13-18) and the steady solver, on real meshes.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "fixtures.hpp"
#include "grid_model.hpp"
#include "results.hpp"
#include "run_options.hpp"
#include "run.hpp"

using namespace hfdem;

namespace {
const char* kLeftRight =
    "[[boundary]]\nside = \"left\"\npore_pressure = 1000.0\n[[boundary]]\nside = \"right\"\npore_pressure = 0.0\n";

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

std::string scene(double k, bool pore, const std::string& extra) {
  return "[domain]\nrectangle = [0.0, 0.0, 2.0, 2.0]\n[mesh]\nsize = 0.25\n[physics]\npore_flow = " +
         std::string(pore ? "true" : "false") + "\nfracture_flow = true\n[rock]\npermeability = " +
         num(k) + "\nporosity = 0.2\n" + extra;
}

struct FlowRun {
  Model m;
  RunReport rep;
  std::vector<double> pore, frac;
};
FlowRun solve(const Model& m, const std::string& route = "direct") {
  FlowRun r;
  r.m = m;
  const std::string dir = test::temp_dir();
  RunOptions o = test::written_model(m, dir);
  o.steady_route = route;
  r.rep = run_cpu(m, o);
  const post::Results res = post::open_results(o.results_path);
  const std::size_t last = res.times.size() - 1;
  if (m.params.physics.pore_flow) r.pore = res.field(last, "pore_pressure");
  r.frac = res.field(last, "fracture_pressure");
  return r;
}

/// One explicit step of both flow modules in the solver's order (run.hpp).
void coupled_step(PoreFlowState<Cpu>& pr, FractureFlowState<Cpu>& fr, real dt) {
  pore_flow::compute_inflow(Cpu{}, pr.triangles(), pr.nodes().pressure, pr.q_corner.span(), 0.0);
  fracture_flow::segment_fluxes(Cpu{}, fr.segments(), fr.pressure.cspan(), pr.pressure.cspan(), fr.q.span(), fr.ex.span());
  fracture_flow::update_pressure(Cpu{}, fr.nodes(), fr.segments(), fr.q.cspan(), fr.ex.cspan(), fr.bulk_modulus, dt);
  pore_flow::update_pressure(Cpu{}, pr.nodes(), pr.q_corner.cspan(), fr.ex.cspan(), dt);
}

/// The smaller of the two modules' critical steps.
real coupled_critical_dt(PoreFlowState<Cpu>& pr, FractureFlowState<Cpu>& fr) {
  return std::fmin(pore_flow::critical_dt(Cpu{}, pr.triangles(), pr.nodes(), pr.q_corner.span(), fr.exchange.cspan(),
                                          pr.dt_node.span()),
                   fracture_flow::critical_dt(Cpu{}, fr.nodes(), fr.segments(), fr.bulk_modulus, fr.dt_node.span()));
}

double seg_len(const Model& m, idx g) {
  const idx v0 = m.fnode_vertex[m.fseg_node[2 * g]], v1 = m.fnode_vertex[m.fseg_node[2 * g + 1]];
  return std::hypot(m.vx[v1] - m.vx[v0], m.vy[v1] - m.vy[v0]);
}
double seg_flux(const FlowRun& r, idx g, double T) {
  return T * (r.frac[r.m.fseg_node[2 * g]] - r.frac[r.m.fseg_node[2 * g + 1]]) / seg_len(r.m, g);
}
}  // namespace

TEST(FractureFlowUnit, CubicLawAndExchangeHandValues) {
  const real a = 1e-3, mu = 1e-3;
  EXPECT_DOUBLE_EQ(fracture_flow::segment_flux(a * a * a / (12 * mu), 100, 40, 0, 2), a * a * a / (12 * mu) * 60 / 2);
  // Gravity (eq 1): equal pressures, node 0 higher by 1 m -> flow 0 -> 1 driven by rho g.
  EXPECT_NEAR(fracture_flow::segment_flux(1.0, 0, 0, 1000 * 9.81 * 1.0, 1), 9810.0, 1e-9);
  EXPECT_DOUBLE_EQ(fracture_flow::exchange_flux(0.5, 10, 4), 3.0);
  EXPECT_DOUBLE_EQ(fracture_flow::updated_pressure(1, 2e9, 1e-9, 1e-4, 1e-3), 1 + 2e9 * 1e-9 * 1e-3 / 1e-4);
}

TEST(FractureFlowUnit, JunctionConductanceIsTheHarmonicRuleAndRelaxingConservesFluid) {
  // One junction of 4 branches: fracture 0 (k = 1e-8, two branches), fracture 1 (k = 1e-12, two branches).
  const double mu = 1e-3, a = 1e-4, k0 = 1e-8, k1 = 1e-12;
  std::vector<idx> begin{0, 4}, node{0, 1, 2, 3}, seg{0, 1, 2, 3}, frac{0, 0, 1, 1};
  std::vector<real> T{k0 * a / mu, k0 * a / mu, k1 * a / mu, k1 * a / mu}, ap(4, a), V{1e-5, 2e-5, 3e-5, 4e-5}, G(4);
  std::vector<std::int8_t> cond(4, 1);
  auto sp = [](auto& v) { return Span<std::remove_reference_t<decltype(v[0])>>{v.data(), static_cast<idx>(v.size())}; };
  const fracture_flow::JunctionView j{1, sp(begin), sp(node), sp(seg), sp(frac)};
  fracture_flow::junction_conductance(Cpu{}, j, sp(T), sp(ap), sp(cond), sp(V), mu, sp(G));
  const double kj = 2 / (1 / k0 + 1 / k1);
  EXPECT_NEAR(G[0], 2 * k0 * kj / (mu * (k0 + kj)), 1e-12 * G[0]);
  EXPECT_NEAR(G[3], 2 * k1 * kj / (mu * (k1 + kj)), 1e-12 * G[3]);
  // A dormant branch (conductive, no room) takes no part; an impervious one closes the junction.
  std::vector<real> V2 = V;
  V2[3] = 0;
  std::vector<real> T2 = T;
  T2[3] = 0;
  fracture_flow::junction_conductance(Cpu{}, j, sp(T2), sp(ap), sp(cond), sp(V2), mu, sp(G));
  EXPECT_NEAR(G[0], 2 * k0 * kj / (mu * (k0 + kj)), 1e-12 * G[0]);
  EXPECT_EQ(G[3], 0);
  std::vector<std::int8_t> cond2 = cond;
  cond2[2] = cond2[3] = 0;  // fracture 1 impervious
  T2[2] = 0;
  fracture_flow::junction_conductance(Cpu{}, j, sp(T2), sp(ap), sp(cond2), sp(V2), mu, sp(G));
  for (int i = 0; i < 4; ++i) EXPECT_EQ(G[i], 0);

  // Relaxing: fluid conserved to round-off at any step; a huge step equalises the branches.
  fracture_flow::junction_conductance(Cpu{}, j, sp(T), sp(ap), sp(cond), sp(V), mu, sp(G));
  const double K = 2e9;
  for (double dt : {1e-9, 1e-3, 1e6}) {
    std::vector<real> p{5e6, 1e6, 3e6, 0.0}, inflow(4, 0.0), fixed_value(4, 0.0), fluid(4);
    std::vector<std::int8_t> fixed(4, 0);
    std::vector<idx> sb{0, 1, 2, 3, 4}, sg{0, 1, 2, 3};
    fracture_flow::NodeView n{4, sp(p), sp(V), sp(inflow), sp(fixed), sp(fixed_value), sp(sb), sp(sg)};
    double before = 0, after = 0;
    for (int i = 0; i < 4; ++i) before += V[i] * p[i] / K;
    fracture_flow::junction_relax(Cpu{}, j, n, sp(G), K, dt);
    for (int i = 0; i < 4; ++i) after += V[i] * p[i] / K;
    EXPECT_NEAR(after, before, 1e-14 * before) << dt;
    for (int i = 0; i < 4; ++i) EXPECT_TRUE(p[i] >= 0 && p[i] <= 5e6) << dt;  // no overshoot
    if (dt == 1e6)
      for (int i = 1; i < 4; ++i) EXPECT_NEAR(p[i], p[0], 1e-6 * p[0]);
    // The coupled form (fluid held per node) conserves the fluid too.
    std::vector<real> q{5e6, 1e6, 3e6, 0.0};
    for (int i = 0; i < 4; ++i) fluid[i] = V[i] * (1 + q[i] / K);
    fracture_flow::NodeView nq{4, sp(q), sp(V), sp(inflow), sp(fixed), sp(fixed_value), sp(sb), sp(sg)};
    const double f0 = fluid[0] + fluid[1] + fluid[2] + fluid[3];
    fracture_flow::junction_relax(Cpu{}, j, nq, sp(G), K, dt, {}, sp(fluid));
    EXPECT_NEAR(fluid[0] + fluid[1] + fluid[2] + fluid[3], f0, 1e-15 * f0) << dt;
    for (int i = 0; i < 4; ++i) EXPECT_TRUE(q[i] >= 0 && q[i] <= 5e6) << dt << " " << i << ": " << q[i];
    if (dt == 1e6)  // all at the storage-weighted mean, 1.6 MPa (node 3 is full at p = 0: it stores, no dry lag)
      for (int i = 0; i < 4; ++i) EXPECT_NEAR(q[i], 1.6e6, 1e-6 * 1.6e6) << i;
    // Node 3 dry (p = 0): it takes fluid at p = 0 until full, then stores; conserved, bounded. Short of
    // 1e-4 of its room, the others' compressed fluid (8e-8 m^2) fills it; half empty, it cannot.
    for (double missing : {1e-4, 0.5}) {
      std::vector<real> r{5e6, 1e6, 3e6, 0.0};
      for (int i = 0; i < 4; ++i) fluid[i] = V[i] * (1 + r[i] / K);
      fluid[3] = (1 - missing) * V[3];
      fracture_flow::NodeView nr{4, sp(r), sp(V), sp(inflow), sp(fixed), sp(fixed_value), sp(sb), sp(sg)};
      const double g0 = fluid[0] + fluid[1] + fluid[2] + fluid[3];
      fracture_flow::junction_relax(Cpu{}, j, nr, sp(G), K, dt, {}, sp(fluid));
      EXPECT_NEAR(fluid[0] + fluid[1] + fluid[2] + fluid[3], g0, 1e-15 * g0) << dt;
      for (int i = 0; i < 4; ++i) EXPECT_TRUE(r[i] >= 0 && r[i] <= 5e6) << dt << " " << i << ": " << r[i];
      if (dt != 1e6) continue;
      // Filled: one common pressure holding all the fluid. Not: every node near empty pressure.
      const double p_eq = std::fmax(0.0, K * (g0 - (V[0] + V[1] + V[2] + V[3])) / (V[0] + V[1] + V[2] + V[3]));
      for (int i = 0; i < 4; ++i) EXPECT_NEAR(r[i], p_eq, 1e-6 * 1.6e6) << missing << " " << i;
    }
  }
}

TEST(FractureFlow, SingleFractureInImpermeableMatrixIsTheCubicLaw) {
  const double a = 1e-4, mu = 1e-3, T = a * a * a / (12 * mu);
  for (const char* route : {"direct", "explicit"}) {
    const Model m = test::model_from_scene(scene(
        0.0, false, std::string(kLeftRight) + "[[fracture]]\nfrom = [0.0, 1.0]\nto = [2.0, 1.0]\naperture = 1e-4\n"
                                              "[time]\nend = 1e3\noutput_interval = 1e3\nsteady = true\n"
                                              "steady_tolerance = 1e-9\n"));
    const FlowRun r = solve(m, route);
    ASSERT_TRUE(r.rep.converged) << route;
    double worst = 0;
    for (idx c = 0; c < m.n_fnodes(); ++c) {
      const double x = m.vx[m.fnode_vertex[c]];
      worst = std::fmax(worst, std::fabs(r.frac[c] - 1000 * (1 - x / 2)));  // linear pressure
    }
    EXPECT_LT(worst, 1e-6 * 1000) << route;
    for (idx g = 0; g < m.n_fsegs(); ++g)
      EXPECT_NEAR(std::fabs(seg_flux(r, g, T)), T * 1000 / 2.0, 1e-6 * T * 1000 / 2.0) << route;  // a^3 dp/(12 mu L)
  }
}

TEST(FractureFlow, FluxIsConservedAtAJunctionOfFourBranches) {
  const double a = 2e-4, T = a * a * a / 12e-3;
  const Model m = test::model_from_scene(scene(
      0.0, false,
      "[[boundary]]\nside = \"left\"\npore_pressure = 1000.0\n[[boundary]]\nside = \"right\"\npore_pressure = 0.0\n"
      "[[boundary]]\nside = \"top\"\npore_pressure = 300.0\n[[boundary]]\nside = \"bottom\"\nnormal_inflow = 1e-6\n"
      "[[fracture]]\nfrom = [0.0, 0.8]\nto = [2.0, 0.8]\naperture = 2e-4\nintersection = \"open\"\n"
      "[[fracture]]\nfrom = [1.3, 0.0]\nto = [1.3, 2.0]\naperture = 2e-4\nintersection = \"open\"\n"
      "[time]\nend = 1e3\nsteady = true\n"));
  ASSERT_EQ(m.n_junctions(), 1);
  ASSERT_EQ(m.n_rule_junctions(), 0);  // open: one shared node of 4 branches
  for (const char* route : {"direct", "explicit"}) {
    Model mm = m;
    mm.params.steady_tolerance = 1e-10;
    const FlowRun r = solve(mm, route);
    ASSERT_TRUE(r.rep.converged) << route;
    for (idx c = 0; c < m.n_fnodes(); ++c) {
      const idx deg = m.fnode_seg_begin[c + 1] - m.fnode_seg_begin[c];
      if (deg != 4) continue;
      double net = 0, mag = 0;
      for (idx k = m.fnode_seg_begin[c]; k < m.fnode_seg_begin[c + 1]; ++k) {
        const idx g = m.fnode_seg[k];
        const double q = seg_flux(r, g, T) * (m.fseg_node[2 * g] == c ? -1 : 1);
        net += q;
        mag += std::fabs(q);
      }
      EXPECT_GT(mag, 0);
      EXPECT_LT(std::fabs(net), (std::string(route) == "direct" ? 1e-10 : 1e-5) * mag) << route;
    }
  }
}

namespace {
/// Pore node at vertex v whose corners' triangles lie, on average, towards (dx, dy) from it.
idx pore_node_towards(const Model& m, idx v, double dx, double dy) {
  idx best = -1;
  double best_dot = -1e300;
  for (idx k = 0; k < m.n_pore(); ++k) {
    if (m.pore_vertex[k] != v) continue;
    double cx = 0, cy = 0;
    for (idx i = m.pore_corner_begin[k]; i < m.pore_corner_begin[k + 1]; ++i) {
      const idx e = m.pore_corner[i] / 3;
      for (int c = 0; c < 3; ++c) {
        cx += m.vx[m.tri_vertex[3 * e + c]] - m.vx[v];
        cy += m.vy[m.tri_vertex[3 * e + c]] - m.vy[v];
      }
    }
    const double n = std::hypot(cx, cy), dot = (cx * dx + cy * dy) / (n > 0 ? n : 1);
    if (dot > best_dot) {
      best_dot = dot;
      best = k;
    }
  }
  return best;
}
idx vertex_at(const Model& m, double x, double y) {
  idx best = 0;
  for (idx v = 1; v < m.n_vertices(); ++v)
    if (std::hypot(m.vx[v] - x, m.vy[v] - y) < std::hypot(m.vx[best] - x, m.vy[best] - y)) best = v;
  return best;
}
}  // namespace

TEST(FractureFlow, BlockingFractureCutsAConductiveOneAtTheirCrossing) {
  // A conductive fracture along y = 1 (T = 50x the matrix's) crosses a blocking one along x = 1 (its
  // faces' resistance 100x the matrix's), both boundary to boundary; pressure 1000 left, 0 right. Under
  // the intersection rule (harmonic mean, the default) the crossing keeps the barrier: the pore pressure
  // jumps across x = 1 at the crossing as it does far from it. An open crossing lets the conductive
  // fracture carry the flow across: the jump closes there.
  auto crossing = [](const char* rule) {
    const std::string r = std::string("intersection = \"") + rule + "\"\n";
    return test::model_from_scene(scene(
        1e-12, true,
        std::string(kLeftRight) + "[[fracture]]\nfrom = [0.0, 1.0]\nto = [2.0, 1.0]\naperture = 1e-4\npermeability = 1e-6\n" + r +
            "[[fracture]]\nfrom = [1.0, 0.0]\nto = [1.0, 2.0]\naperture = 1e-4\npermeability = 1e-18\n"
            "normal_permeability = 1e-18\n" + r + "[time]\nend = 1e6\nsteady = true\nsteady_tolerance = 1e-9\n"));
  };
  double jump_open = 0;
  for (const char* rule : {"harmonic", "open"}) {
    const Model m = crossing(rule);
    ASSERT_EQ(m.n_rule_junctions(), std::string(rule) == "open" ? 0 : 1);
    const idx vj = vertex_at(m, 1.0, 1.0), vf = vertex_at(m, 1.0, 1.75);
    for (const char* route : {"direct", "explicit"}) {
      if (std::string(rule) == "open" && std::string(route) == "explicit") continue;
      const FlowRun r = solve(m, route);
      ASSERT_TRUE(r.rep.converged) << rule << " " << route;
      const double at = r.pore[pore_node_towards(m, vj, -1, 1)] - r.pore[pore_node_towards(m, vj, 1, 1)];
      const double far = r.pore[pore_node_towards(m, vf, -1, 0)] - r.pore[pore_node_towards(m, vf, 1, 0)];
      ASSERT_GT(far, 100.0) << rule;  // the barrier holds away from the crossing
      if (std::string(rule) == "harmonic") EXPECT_GT(at, 0.9 * far) << route << ": at " << at << ", far " << far;
      else jump_open = at / far;
    }
  }
  EXPECT_LT(jump_open, 0.1);
}

TEST(FractureFlow, WideFractureMouthTakesTheBoundaryPotentialAveragedOverItsWidth) {
  // A 0.2 m wide vertical fracture ends in the kink of a V-shaped top (slopes 0.1) held at p = 0 with
  // gravity: its mouth spans 0.1 * sqrt(1.01) of each slope, mean elevation 0.005 m above the kink, so the
  // fracture node is fixed at rho g 0.005 (head = the mouth's mean elevation). On a straight top: 0.
  auto fixed_at_top = [](const std::string& domain, double y_top) {
    const Model m = test::model_from_scene(
        domain + "[mesh]\nsize = 0.1\n[physics]\npore_flow = true\nfracture_flow = true\ngravity = true\n"
                 "[rock]\npermeability = 1e-12\n[[fracture]]\nfrom = [1.0, " + num(y_top) + "]\nto = [1.0, 0.2]\n"
                 "aperture = 0.2\n[[boundary]]\nside = \"top\"\npore_pressure = 0.0\n[time]\nsteady = true\n");
    const FractureSetup fs = make_fracture_setup(m, true);
    double value = NAN;
    for (idx c = 0; c < m.n_fnodes(); ++c)
      if (fs.fixed[c]) value = fs.fixed_value[c];
    return value;
  };
  EXPECT_NEAR(fixed_at_top("[domain]\npolygon = [[0.0, 1.1], [1.0, 1.0], [2.0, 1.1], [2.0, 0.0], [0.0, 0.0]]\n", 1.0),
              1000 * 9.81 * 0.005, 1e-9);
  EXPECT_NEAR(fixed_at_top("[domain]\nrectangle = [0.0, 0.0, 2.0, 1.0]\n", 1.0), 0.0, 1e-9);
}

TEST(FractureFlow, CuttingFractureCarriesItsTransmissivityShare) {
  // Full contact, left-right pressure: the exact solution is linear everywhere, so the fracture carries
  // T dp / L and the matrix (k / mu) H dp / L.
  const double a = 1e-4, mu = 1e-3, T = a * a * a / (12 * mu), k = 1e-12;
  const Model m = test::model_from_scene(scene(
      k, true, std::string(kLeftRight) + "[[fracture]]\nfrom = [0.0, 0.7]\nto = [2.0, 0.7]\naperture = 1e-4\n"
                                         "[time]\nend = 1.0\nsteady = true\n"));
  const FlowRun r = solve(m);
  for (idx g = 0; g < m.n_fsegs(); ++g) EXPECT_NEAR(std::fabs(seg_flux(r, g, T)), T * 500, 1e-6 * T * 500);
  double worst = 0;
  for (idx p = 0; p < m.n_pore(); ++p) worst = std::fmax(worst, std::fabs(r.pore[p] - 1000 * (1 - m.vx[m.pore_vertex[p]] / 2)));
  EXPECT_LT(worst, 1e-6);
  // Share of the total flow carried by the fracture: T / (T + k H / mu).
  const double share = T * 500 / (T * 500 + k / mu * 2.0 * 500);
  EXPECT_GT(share, 0.0);
  EXPECT_LT(share, 1.0);
}

TEST(FractureFlow, FractureInContactWithABlockRelaxesAtTheTwoNodeRate) {
  // Impermeable matrix, no flow along the fracture (k_f tiny): each fracture node of a one-segment
  // fracture exchanges only with the shared tip
  // pore node at its end, through both faces: d(pc - pk)/dt = -h L (K_w / V_c + M / V_k) (pc - pk).
  const char* sc =
      "[domain]\nrectangle = [0.0, 0.0, 1.0, 1.0]\n[mesh]\nsize = 0.1\n[physics]\npore_flow = true\n"
      "fracture_flow = true\n[rock]\npermeability = 0.0\nporosity = 0.2\n"
      "[[fracture]]\nfrom = [0.5, 0.4]\nto = [0.5, 0.5]\naperture = 1e-5\npermeability = 1e-30\nexchange_coefficient = 1e-9\n"
      "[time]\nend = 1.0\n";
  Model m = test::grid_model(sc, 10, 10, 5, 4, 5);
  m.params.initial_pore_pressure = 0;
  ASSERT_EQ(m.n_fsegs(), 1);
  Setups su;
  State<Cpu> st = make_state<Cpu>(m, &su);
  auto& fr = *st.fracture;
  auto& pr = *st.pore;
  fr.pressure.upload({1000.0, 1000.0});
  const real dtc = fracture_flow::critical_dt(Cpu{}, fr.nodes(), fr.segments(), fr.bulk_modulus, fr.dt_node.span());
  const real dt = 0.01 * dtc;
  const idx c = 0, k = m.fseg_face_pore[0];
  ASSERT_EQ(m.fseg_face_pore[0], m.fseg_face_pore[2]);  // the tip is one pore node on both faces
  const real hL = 2 * su.fracture.exchange[0];
  const real lambda = hL * (m.params.fluid_bulk_modulus / su.fracture.volume[c] + su.pore.biot_modulus[k] / su.pore.volume[k]);
  const int n = static_cast<int>(std::ceil(1.0 / (lambda * dt)));  // relax over one e-folding
  for (int i = 0; i < n; ++i) {
    coupled_step(pr, fr, dt);
  }
  const double diff = fr.pressure.download()[c] - pr.pressure.download()[k];
  const double expect = 1000 * std::pow(1 - lambda * dt, n);  // explicit two-node recurrence
  EXPECT_NEAR(diff, expect, 1e-9 * 1000);
  EXPECT_NEAR(diff, 1000 * std::exp(-lambda * n * dt), 0.01 * 1000 * std::exp(-1.0));  // the continuous rate
}

TEST(FractureFlow, HugeExchangeAndTinyApertureStayStableAtTheReportedStep) {
  const Model m = test::model_from_scene(scene(
      1e-12, true, std::string(kLeftRight) +
                       "[[fracture]]\nfrom = [0.3, 0.3]\nto = [1.7, 1.6]\naperture = 1e-7\nexchange_coefficient = 1e3\n"
                       "[[fracture]]\nfrom = [0.2, 1.5]\nto = [1.8, 0.4]\naperture = 1e-6\n"));
  Setups su;
  State<Cpu> st = make_state<Cpu>(m, &su);
  auto& fr = *st.fracture;
  auto& pr = *st.pore;
  const real dt = 0.9 * coupled_critical_dt(pr, fr);
  std::vector<real> start(m.n_fnodes());
  for (idx c = 0; c < m.n_fnodes(); ++c) start[c] = c % 2 ? 1000.0 : 0.0;
  fr.pressure.upload(start);
  for (int i = 0; i < 3000; ++i) {
    coupled_step(pr, fr, dt);
  }
  for (real v : fr.pressure.download()) {
    ASSERT_TRUE(std::isfinite(v));
    EXPECT_GE(v, -1e-6);
    EXPECT_LE(v, 1000 + 1e-6);
  }
  for (real v : pr.pressure.download()) {
    EXPECT_GE(v, -1e-6);
    EXPECT_LE(v, 1000 + 1e-6);
  }
}

TEST(FractureFlow, ExplicitAndSteadyRoutesAgree) {
  // Exchange comparable to the matrix conductance: the explicit (damped Jacobi) route converges in
  // seconds. With full contact it needs ~1e3 times more iterations (docs/numerics.md).
  const Model m = test::model_from_scene(scene(
      1e-12, true, std::string(kLeftRight) +
                       "[[fracture]]\nfrom = [0.2, 0.5]\nto = [1.8, 0.5]\naperture = 1e-4\nexchange_coefficient = 1e-8\n"
                       "[[fracture]]\nfrom = [0.4, 0.2]\nto = [1.3, 1.8]\naperture = 1e-4\nexchange_coefficient = 2e-8\n"
                       "[[fracture]]\nfrom = [1.0, 1.2]\nto = [1.6, 1.9]\nflow = \"impervious\"\n"
                       "[time]\nend = 1e6\noutput_interval = 1e6\nsteady = true\nsteady_tolerance = 1e-10\n"));
  const FlowRun d = solve(m, "direct"), e = solve(m, "explicit");
  ASSERT_TRUE(e.rep.converged);
  double worst = 0;
  for (std::size_t k = 0; k < d.pore.size(); ++k) worst = std::fmax(worst, std::fabs(d.pore[k] - e.pore[k]) / 1000);
  for (std::size_t c = 0; c < d.frac.size(); ++c) worst = std::fmax(worst, std::fabs(d.frac[c] - e.frac[c]) / 1000);
  EXPECT_LT(worst, 1e-6);
}

TEST(FractureFlow, CoupledUpdateConservesFluidToRoundOff) {
  const Model m = test::model_from_scene(scene(
      1e-12, true,
      "[[fracture]]\nfrom = [0.2, 0.5]\nto = [1.8, 0.5]\naperture = 1e-4\nexchange_coefficient = 1e-7\n"
      "[[fracture]]\nfrom = [0.4, 0.2]\nto = [1.3, 1.8]\naperture = 1e-4\n"));
  Setups su;
  State<Cpu> st = make_state<Cpu>(m, &su);
  auto& fr = *st.fracture;
  auto& pr = *st.pore;
  std::mt19937 g(9);
  std::uniform_real_distribution<real> u(0, 1e4);
  std::vector<real> pp(m.n_pore()), pf(m.n_fnodes());
  for (auto& x : pp) x = u(g);
  for (auto& x : pf) x = u(g);
  pr.pressure.upload(pp);
  fr.pressure.upload(pf);
  const real dt = 0.9 * coupled_critical_dt(pr, fr);
  auto total = [&] {
    return pore_flow::stored_fluid(Cpu{}, pr.nodes()) + fracture_flow::stored_fluid(Cpu{}, fr.nodes(), fr.bulk_modulus);
  };
  const real before = total();
  for (int i = 0; i < 400; ++i) {
    coupled_step(pr, fr, dt);
  }
  EXPECT_NEAR(total(), before, 1e-12 * before);
  EXPECT_NE(fr.pressure.download(), pf);  // it did move
}

TEST(FractureFlow, ImperviousFractureHasNoFlowAndNoExchange) {
  const Model m = test::model_from_scene(scene(
      1e-12, true, std::string(kLeftRight) + "[[fracture]]\nfrom = [1.0, 0.5]\nto = [1.0, 1.5]\nflow = \"impervious\"\n"));
  Setups su;
  State<Cpu> st = make_state<Cpu>(m, &su);
  for (real t : su.fracture.transmissivity) EXPECT_EQ(t, 0.0);
  for (real h : su.fracture.exchange) EXPECT_EQ(h, 0.0);
  for (real v : su.fracture.volume) EXPECT_EQ(v, 0.0);
}

TEST(FractureFlow, InjectionOffTheNetworkIsRejectedByName) {
  try {
    test::model_from_scene(scene(1e-12, true, std::string(kLeftRight) +
                                                  "[[fracture]]\nfrom = [0.5, 1.0]\nto = [1.5, 1.0]\n"
                                                  "[[injection]]\nat = [1.0, 1.6]\nrate = 1e-4\n"));
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("injection[0].at"), std::string::npos) << e.what();
  }
  const Model m = test::model_from_scene(scene(1e-12, true, std::string(kLeftRight) +
                                                                "[[fracture]]\nfrom = [0.5, 1.0]\nto = [1.5, 1.0]\n"
                                                                "[[injection]]\nat = [1.02, 1.01]\nrate = 1e-4\n"));
  ASSERT_EQ(m.inj_node.size(), 1u);
  const idx v = m.fnode_vertex[m.inj_node[0]];
  EXPECT_NEAR(m.vy[v], 1.0, 1e-12);
  EXPECT_LT(std::fabs(m.vx[v] - 1.02), 0.25);
}

TEST(FractureFlow, ParameterMappingOfTransmissivityAndExchange) {
  const Model m = test::model_from_scene(scene(
      1e-12, true, std::string(kLeftRight) +
                       "[[fracture]]\nfrom = [0.5, 0.5]\nto = [1.5, 0.5]\naperture = 1e-3\n"
                       "[[fracture]]\nfrom = [0.5, 1.0]\nto = [1.5, 1.0]\naperture = 1e-3\npermeability = 1e-8\n"
                       "normal_permeability = 1e-14\n"
                       "[[fracture]]\nfrom = [0.5, 1.5]\nto = [1.5, 1.5]\naperture = 1e-3\nexchange_coefficient = 7e-9\n"));
  const FractureSetup fs = make_fracture_setup(m, true);
  for (idx g = 0; g < m.n_fsegs(); ++g) {
    const idx f = m.fseg_fracture[g];
    const double L = fs.length[g];
    if (f == 0) {
      EXPECT_DOUBLE_EQ(fs.transmissivity[g], 1e-9 / 12e-3);                       // a^3 / (12 mu)
      EXPECT_DOUBLE_EQ(fs.exchange[g], 0.5 * fracture_flow::kFullContact * 1e-9 / L * L);  // full contact
    } else if (f == 1) {
      EXPECT_DOUBLE_EQ(fs.transmissivity[g], 1e-8 * 1e-3 / 1e-3);                 // k_f a / mu
      EXPECT_DOUBLE_EQ(fs.exchange[g], 0.5 * (2 * 1e-14 / (1e-3 * 1e-3)) * L);    // h = 2 k_n / (mu a)
    } else {
      EXPECT_DOUBLE_EQ(fs.exchange[g], 0.5 * 7e-9 * L);
    }
  }
}

TEST(FractureFlow, SteadyWithoutAPressureBoundaryIsRejectedNamingANode) {
  const Model m = test::model_from_scene(scene(
      1e-12, true, "[[boundary]]\nside = \"left\"\nnormal_inflow = 1e-6\n[[fracture]]\nfrom = [0.5, 1.0]\nto = [1.5, 1.0]\n"
                   "[time]\nend = 1.0\nsteady = true\n"));
  try {
    solve(m);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("reaches no pressure boundary"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(" node "), std::string::npos) << e.what();
  }
}

TEST(FractureFlow, IsolatedNodesKeepTheirPressureInTheSteadySolve) {
  // Impermeable matrix: the pore nodes are uncoupled and keep their initial pressure; the fracture,
  // which cuts the domain, carries the flow.
  const Model m = test::model_from_scene(scene(
      0.0, true, std::string(kLeftRight) + "[[fracture]]\nfrom = [0.0, 1.0]\nto = [2.0, 1.0]\nexchange_coefficient = 0.0\n"
                                           "[time]\nend = 1.0\nsteady = true\n"));
  const FlowRun r = solve(m);
  for (idx c = 0; c < m.n_fnodes(); ++c)
    EXPECT_NEAR(r.frac[c], 1000 * (1 - m.vx[m.fnode_vertex[c]] / 2), 1e-6);
  for (idx k = 0; k < m.n_pore(); ++k) {
    const double x = m.vx[m.pore_vertex[k]];
    if (x > 1e-9 && x < 2 - 1e-9) EXPECT_EQ(r.pore[k], 0.0);  // initial, off the pressure sides
  }
}

TEST(FractureFlow, InjectionOnAPressureSideIsRejected) {
  const Model m = test::model_from_scene(scene(
      1e-12, true, std::string(kLeftRight) + "[[fracture]]\nfrom = [0.0, 1.0]\nto = [1.0, 1.0]\n"
                                             "[[injection]]\nat = [0.0, 1.0]\nrate = 1e-4\n"));
  EXPECT_THROW(make_fracture_setup(m, true), Error);
}

TEST(FractureFlow, FracturePressureIsSampledAlongTheFracture) {
  const Model m = test::model_from_scene(scene(
      0.0, false, std::string(kLeftRight) + "[[fracture]]\nfrom = [0.0, 1.0]\nto = [2.0, 1.0]\n"
                                            "[time]\nend = 1.0\nsteady = true\n"));
  const FlowRun r = solve(m);
  const post::Sampler smp(m);
  EXPECT_NEAR(smp.at("fracture_pressure", r.frac, 0.5, 1.0), 750.0, 1e-6);
  EXPECT_NEAR(smp.at("fracture_pressure", r.frac, 1.37, 1.0), 1000 * (1 - 1.37 / 2), 1e-6);
  EXPECT_TRUE(std::isnan(smp.at("fracture_pressure", r.frac, 0.5, 1.2)));  // off the fracture
}

TEST(FractureFlow, InflowIntoAnImpermeableMatrixHasNoSteadyStateOnEitherRoute) {
  const Model m = test::model_from_scene(scene(
      0.0, true, "[[boundary]]\nside = \"left\"\nnormal_inflow = 1e-6\n[[boundary]]\nside = \"right\"\n"
                 "pore_pressure = 0.0\n[time]\nend = 1.0\nsteady = true\n"));
  for (const char* route : {"direct", "explicit"}) {
    try {
      solve(m, route);
      FAIL() << route;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("takes an inflow but is coupled to nothing"), std::string::npos)
          << route << ": " << e.what();
    }
  }
}
