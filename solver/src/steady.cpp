// Steady solver (see steady.hpp): assembly through the explicit kernels' pointwise functions.
#include "steady.hpp"

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCholesky>

#include <cmath>
#include <string>

#include "error.hpp"

namespace hfdem {

namespace {
using Triplets = std::vector<Eigen::Triplet<double>>;
constexpr int kDirectLimit = 400000;  // unknowns; above: conjugate gradients

/// The steady system in assembly: net inflow R_i(p) = sum_j A_ij p_j + b_i, solved as -A p = b for the
/// unknowns, with the components of its coupling graph (each must reach a fixed pressure).
struct Assembly {
  idx np, nc;
  std::vector<int> uid;  // free pore nodes, then free active fracture nodes; -1 = known (fixed) or inactive
  std::vector<double> known;
  Triplets t;
  Eigen::VectorXd b;
  std::vector<int> parent;
  std::vector<char> anchored, coupled;
  double flow_scale = 0;
  int n = 0;

  Assembly(const Model& m, const PoreSetup* ps, const FractureSetup* fs)
      : np(ps ? m.n_pore() : 0), nc(fs ? m.n_fnodes() : 0), uid(static_cast<std::size_t>(np + nc), -1),
        known(static_cast<std::size_t>(np + nc), 0.0) {
    for (idx k = 0; k < np; ++k)
      if (!ps->fixed[k]) uid[k] = n++;
    for (idx c = 0; c < nc; ++c)
      if (!fs->fixed[c] && fs->volume[c] > 0) uid[np + c] = n++;
    for (idx k = 0; k < np; ++k) known[k] = ps->fixed[k] ? ps->fixed_value[k] : 0;
    for (idx c = 0; c < nc; ++c) known[np + c] = fs->fixed[c] ? fs->fixed_value[c] : fs->initial[c];
    b = Eigen::VectorXd::Zero(n);
    parent.resize(static_cast<std::size_t>(n));
    anchored.assign(static_cast<std::size_t>(n), 0);
    coupled.assign(static_cast<std::size_t>(n), 0);
    for (int i = 0; i < n; ++i) parent[i] = i;
  }
  int find(int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  }
  /// a * p_col into row's inflow.
  void add(int row, int col_node, double a) {
    if (row < 0) return;
    if (a != 0) coupled[row] = 1;
    if (uid[col_node] >= 0) {
      t.emplace_back(row, uid[col_node], -a);
      if (a != 0) parent[find(row)] = find(uid[col_node]);
    } else {
      b[row] += a * known[col_node];
      if (a != 0) anchored[row] = 1;
    }
  }
};

/// Pore-flow rows: the columns of each triangle's corner-inflow map (linear in psi), its gravity part
/// (psi = p + rho g y), and the boundary inflow.
void assemble_pore(const Model& m, const PoreSetup& ps, double rho_g, Assembly& a) {
  for (idx e = 0; e < m.n_triangles(); ++e) {
    real x[3], y[3];
    for (int c = 0; c < 3; ++c) {
      x[c] = ps.tri_x[3 * e + c];
      y[c] = ps.tri_y[3 * e + c];
    }
    real grav[3], q[3];
    const real yg[3] = {rho_g * y[0], rho_g * y[1], rho_g * y[2]};
    pore_flow::triangle_inflow(x, y, yg, ps.mobility[e], grav);
    for (int j = 0; j < 3; ++j) {
      real unit[3] = {0, 0, 0};
      unit[j] = 1;
      pore_flow::triangle_inflow(x, y, unit, ps.mobility[e], q);
      for (int i = 0; i < 3; ++i) a.add(a.uid[m.tri_pore[3 * e + i]], m.tri_pore[3 * e + j], q[i]);
    }
    for (int i = 0; i < 3; ++i) {
      const int row = a.uid[m.tri_pore[3 * e + i]];
      if (row >= 0) a.b[row] += grav[i];
    }
  }
  for (idx k = 0; k < a.np; ++k) {
    if (a.uid[k] >= 0) a.b[a.uid[k]] += ps.inflow[k];
    a.flow_scale += std::fabs(ps.inflow[k]);
  }
}

/// Fracture-flow rows: segment fluxes, the exchange with the pore nodes (with pore flow), boundary inflow.
void assemble_fracture(const Model& m, const FractureSetup& fs, bool with_pore, Assembly& a) {
  const idx np = a.np;
  for (idx g = 0; g < m.n_fsegs(); ++g) {
    const idx c0 = m.fseg_node[2 * g], c1 = m.fseg_node[2 * g + 1];
    const int r0 = a.uid[np + c0], r1 = a.uid[np + c1];
    const real tr = fs.transmissivity[g], len = fs.length[g];
    if (tr > 0) {
      // q = segment_flux(p0, p1): linear, q = k (p0 - p1) + q_g.
      const real k = fracture_flow::segment_flux(tr, 1, 0, 0, len);
      const real qg = fracture_flow::segment_flux(tr, 0, 0, fs.head_drop[g], len);
      a.add(r0, np + c0, -k);
      a.add(r0, np + c1, k);
      a.add(r1, np + c0, k);
      a.add(r1, np + c1, -k);
      if (r0 >= 0) a.b[r0] -= qg;
      if (r1 >= 0) a.b[r1] += qg;
    }
    if (with_pore && fs.exchange[g] > 0) {
      for (int j = 0; j < 4; ++j) {
        const idx c = j % 2 ? c1 : c0, k = m.fseg_face_pore[4 * g + j];
        // ex = exchange_flux(h L/2, p_c, p_k) leaves node c and enters pore node k (eq 14-17).
        const real h = fracture_flow::exchange_flux(fs.exchange[g], 1, 0);
        a.add(a.uid[np + c], np + c, -h);
        a.add(a.uid[np + c], k, h);
        a.add(a.uid[k], np + c, h);
        a.add(a.uid[k], k, -h);
      }
    }
  }
  // Junctions under the intersection rule: the centre (no storage) eliminated, branch to branch
  // G_i G_k / sum G (fracture_flow::junction_relax at dp/dt = 0).
  fracture_flow::for_junction_pairs(m.fjunc_begin, m.fjunc_node, junction_conductance(m, fs),
                                    [&](idx ci, idx ck, real c) {
                                      a.add(a.uid[np + ci], np + ck, c);
                                      a.add(a.uid[np + ci], np + ci, -c);
                                    });
  for (idx c = 0; c < a.nc; ++c) {
    if (a.uid[np + c] >= 0) a.b[a.uid[np + c]] += fs.inflow[c];
    a.flow_scale += std::fabs(fs.inflow[c]);
  }
}

std::string node_name(const Model& m, idx np, idx k) {
  const bool pore_node = k < np;
  const idx v = pore_node ? m.pore_vertex[k] : m.fnode_vertex[k - np];
  return std::string(pore_node ? "pore node " : "fracture node ") + std::to_string(pore_node ? k : k - np) + " at (" +
         std::to_string(m.vx[v]) + ", " + std::to_string(m.vy[v]) + ")";
}

/// A node with no coupling at all (impermeable, no exchange) keeps its initial pressure, unless something
/// flows into it: then it has no steady state; nor has a component that reaches no fixed pressure.
void anchor(const Model& m, const PoreSetup* ps, const FractureSetup* fs, Assembly& a) {
  const idx np = a.np;
  for (idx k = 0; k < np + a.nc; ++k) {
    const int i = a.uid[k];
    if (i < 0 || a.coupled[i]) continue;
    const real inflow = k < np ? ps->inflow[k] : fs->inflow[k - np];
    if (inflow != 0)
      throw Error("steady: " + node_name(m, np, k) +
                  " takes an inflow but is coupled to nothing (zero permeability?): it has no steady state");
    a.t.emplace_back(i, i, 1.0);
    a.b[i] = k < np ? ps->initial[k] : fs->initial[k - np];
    a.anchored[i] = 1;
  }
  for (int i = 0; i < a.n; ++i)
    if (a.anchored[i]) a.anchored[a.find(i)] = 1;
  for (int i = 0; i < a.n; ++i) {
    if (a.anchored[a.find(i)]) continue;
    for (idx k = 0; k < np + a.nc; ++k)
      if (a.uid[k] == i)
        throw Error("steady: " + node_name(m, np, k) +
                    " is in a part of the domain that reaches no pressure boundary: it has no steady state (add a "
                    "pore_pressure side, or march it with steady = false)");
  }
}

/// Solves -A p = b: sparse LDLT, or conjugate gradients above kDirectLimit unknowns; checks the residual.
Eigen::VectorXd solve_system(Assembly& a, SteadyResult& r) {
  const int n = a.n;
  Eigen::SparseMatrix<double> A(n, n);
  A.setFromTriplets(a.t.begin(), a.t.end());
  Eigen::VectorXd x;
  if (n == 0) return x;
  if (n <= kDirectLimit) {
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(A);
    if (solver.info() != Eigen::Success)
      throw Error("steady: the flow system is singular (part of the domain reaches no pressure boundary?)");
    x = solver.solve(a.b);
    r.method = "direct (sparse LDLT)";
  } else {
    Eigen::ConjugateGradient<Eigen::SparseMatrix<double>, Eigen::Lower | Eigen::Upper,
                             Eigen::IncompleteCholesky<double>>
        cg;
    cg.setTolerance(1e-12);
    cg.setMaxIterations(20000);
    cg.compute(A);
    x = cg.solve(a.b);
    if (cg.info() != Eigen::Success) throw Error("steady: conjugate gradients did not converge");
    r.method = "conjugate gradients + incomplete Cholesky";
  }
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(x[i]))
      throw Error("steady: the flow system is singular (part of the domain reaches no pressure boundary?)");
  const Eigen::VectorXd res = A * x - a.b;
  const double scale = std::fmax(a.flow_scale, a.b.cwiseAbs().maxCoeff()) + 1e-300;
  r.residual = res.cwiseAbs().maxCoeff() / scale;
  if (!(r.residual < 1e-6))
    throw Error("steady: the sparse solve left a relative residual of " + std::to_string(r.residual) +
                " (the system is singular or badly conditioned)");
  return x;
}
}  // namespace

SteadyResult solve_steady(const Model& m, const PoreSetup* ps, const FractureSetup* fs, double rho_g) {
  Assembly a(m, ps, fs);
  if (ps) assemble_pore(m, *ps, rho_g, a);
  if (fs) assemble_fracture(m, *fs, ps != nullptr, a);
  anchor(m, ps, fs, a);
  SteadyResult r;
  r.unknowns = a.n;
  const Eigen::VectorXd x = solve_system(a, r);
  const idx np = a.np, nc = a.nc;
  r.pore.resize(np);
  for (idx k = 0; k < np; ++k) r.pore[k] = a.uid[k] >= 0 ? x[a.uid[k]] : a.known[k];
  r.fracture.resize(nc);
  for (idx c = 0; c < nc; ++c) r.fracture[c] = a.uid[np + c] >= 0 ? x[a.uid[np + c]] : a.known[np + c];
  return r;
}

}  // namespace hfdem
