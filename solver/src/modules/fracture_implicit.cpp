// Backward-Euler fracture flow (see fracture_implicit.hpp).
#include "modules/fracture_implicit.hpp"

#include <Eigen/SparseCholesky>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "error.hpp"
#include "kernels/fracture_flow.hpp"

namespace hfdem {

struct ImplicitFractureFlow::Factor {
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt;
  std::vector<int> outer, inner;  // the pattern ldlt was analysed for
  Eigen::Index n = -1;
};

ImplicitFractureFlow::ImplicitFractureFlow(const Model& m, const FractureSetup& fs, real bulk_modulus)
    : node_(m.fseg_node.begin(), m.fseg_node.end()),
      face_pore_(m.fseg_face_pore.begin(), m.fseg_face_pore.end()),
      j_begin_(m.fjunc_begin.begin(), m.fjunc_begin.end()),
      j_node_(m.fjunc_node.begin(), m.fjunc_node.end()),
      length_(fs.length),
      head_drop_(fs.head_drop),
      inflow_(fs.inflow),
      fixed_value_(fs.fixed_value),
      fixed_(fs.fixed),
      cavitated_(fs.volume.size(), 0),
      bulk_modulus_(bulk_modulus) {}

int ImplicitFractureFlow::step(real h, const std::vector<real>& T, const std::vector<real>& V,
                               std::vector<real>& fluid, std::vector<real>& p, const std::vector<real>& X,
                               const std::vector<real>& pp, std::vector<real>* ex, const std::vector<real>& G) {
  const bool with_ex = !X.empty();
  // Junctions: branch i to branch k through the centre (no storage), G_i G_k / sum G (junction_relax).
  auto for_junction_pairs = [&](auto f) { fracture_flow::for_junction_pairs(j_begin_, j_node_, G, f); };
  // Cavitated (known, p = 0) nodes do not lose fluid to pore suction (fracture_flow::exchange_partner).
  auto partner = [&](idx c, idx slot) {
    return fracture_flow::exchange_partner(p[c], pp[face_pore_[slot]], cavitated_[c] != 0);
  };
  const idx nc = static_cast<idx>(V.size()), ns = static_cast<idx>(length_.size());
  const real K = bulk_modulus_;
  std::vector<real> fluid_new(fluid);
  std::vector<int> uid(nc);
  for (int pass = 1; pass <= 50; ++pass) {
    // Unknowns: free active nodes not cavitated. Known: fixed (their value), cavitated (0).
    int n = 0;
    for (idx c = 0; c < nc; ++c) {
      if (!fixed_[c] && V[c] > 0 && !cavitated_[c]) uid[c] = n++;
      else uid[c] = -1;
      if (fixed_[c]) p[c] = fixed_value_[c];
      else if (cavitated_[c] && V[c] > 0) p[c] = 0;
    }
    // Row i: (V_i/K) p_i + h sum_g T_g/L_g (p_i - p_j) = fluid_i - V_i + h (Q_i + gravity terms)  (eq 1-3)
    std::vector<Eigen::Triplet<double>> tr;
    tr.reserve(static_cast<std::size_t>(n + 4 * ns));
    Eigen::VectorXd rhs(n);
    for (idx c = 0; c < nc; ++c)
      if (uid[c] >= 0) {
        tr.emplace_back(uid[c], uid[c], V[c] / K);
        rhs[uid[c]] = fluid[c] - V[c] + h * inflow_[c];
      }
    // Exchange (eq 14-17): h L / 2 (p_c - p_face) from each segment end into each face's pore node.
    if (with_ex)
      for (idx g = 0; g < ns; ++g) {
        if (!(X[g] > 0)) continue;
        for (int end = 0; end < 2; ++end) {
          const int u = uid[node_[2 * g + end]];
          if (u < 0) continue;
          for (int f = 0; f < 2; ++f) {
            tr.emplace_back(u, u, h * X[g]);
            rhs[u] += h * X[g] * pp[face_pore_[4 * g + 2 * f + end]];
          }
        }
      }
    for (idx g = 0; g < ns; ++g) {
      if (!(T[g] > 0)) continue;
      const real cg = h * T[g] / length_[g];
      const idx a = node_[2 * g], b = node_[2 * g + 1];
      const int ua = uid[a], ub = uid[b];
      // flux a -> b: T (p_a - p_b + head_drop) / L
      if (ua >= 0) {
        tr.emplace_back(ua, ua, cg);
        rhs[ua] -= cg * head_drop_[g];
        if (ub >= 0) tr.emplace_back(ua, ub, -cg);
        else rhs[ua] += cg * p[b];
      }
      if (ub >= 0) {
        tr.emplace_back(ub, ub, cg);
        rhs[ub] += cg * head_drop_[g];
        if (ua >= 0) tr.emplace_back(ub, ua, -cg);
        else rhs[ub] += cg * p[a];
      }
    }
    for_junction_pairs([&](idx a, idx b, real c) {  // inflow into a: c (p_b - p_a)
      const int ua = uid[a], ub = uid[b];
      if (ua < 0) return;
      tr.emplace_back(ua, ua, h * c);
      if (ub >= 0) tr.emplace_back(ua, ub, -h * c);
      else rhs[ua] += h * c * p[b];
    });
    if (n > 0) {
      Eigen::SparseMatrix<double> A(n, n);
      A.setFromTriplets(tr.begin(), tr.end());
      // The ordering and symbolic factorization are kept while the pattern is unchanged (most steps).
      if (!factor_) factor_ = std::make_shared<Factor>();
      Factor& f = *factor_;
      const bool same = A.rows() == f.n &&
                        std::equal(A.outerIndexPtr(), A.outerIndexPtr() + n + 1, f.outer.begin(), f.outer.end()) &&
                        std::equal(A.innerIndexPtr(), A.innerIndexPtr() + A.nonZeros(), f.inner.begin(), f.inner.end());
      if (!same) {
        f.ldlt.analyzePattern(A);
        f.outer.assign(A.outerIndexPtr(), A.outerIndexPtr() + n + 1);
        f.inner.assign(A.innerIndexPtr(), A.innerIndexPtr() + A.nonZeros());
        f.n = A.rows();
        ++analyses_;
      }
      f.ldlt.factorize(A);
      if (f.ldlt.info() != Eigen::Success) throw Error("fracture_flow (implicit): the system could not be factorized");
      const Eigen::VectorXd x = f.ldlt.solve(rhs);
      for (idx c = 0; c < nc; ++c)
        if (uid[c] >= 0) p[c] = x[uid[c]];
    }
    ++solves_;
    // Fluid of the known nodes from the fluxes; the active set changes where a sign is wrong.
    for (idx c = 0; c < nc; ++c) fluid_new[c] = (uid[c] < 0 && !fixed_[c] && V[c] > 0) ? fluid[c] + h * inflow_[c] : 0;
    for (idx g = 0; g < ns; ++g) {
      if (!(T[g] > 0)) continue;
      const idx a = node_[2 * g], b = node_[2 * g + 1];
      const real q = h * T[g] * (p[a] - p[b] + head_drop_[g]) / length_[g];
      fluid_new[a] -= q;
      fluid_new[b] += q;
    }
    if (with_ex)
      for (idx g = 0; g < ns; ++g)
        for (int end = 0; end < 2; ++end) {
          const idx c = node_[2 * g + end];
          if (!(X[g] > 0) || !(V[c] > 0)) continue;
          for (int f = 0; f < 2; ++f) fluid_new[c] -= h * X[g] * (p[c] - partner(c, 4 * g + 2 * f + end));
        }
    for_junction_pairs([&](idx a, idx b, real c) { fluid_new[a] += h * c * (p[b] - p[a]); });
    bool changed = false;
    for (idx c = 0; c < nc; ++c) {
      if (fixed_[c] || !(V[c] > 0)) continue;
      if (uid[c] >= 0 && p[c] < 0) {
        cavitated_[c] = 1;
        changed = true;
      } else if (uid[c] < 0 && fluid_new[c] > V[c]) {
        cavitated_[c] = 0;
        changed = true;
      }
    }
    if (!changed) {
      for (idx c = 0; c < nc; ++c) {
        if (fixed_[c]) fluid[c] = V[c] * (1 + fixed_value_[c] / K);
        else if (!(V[c] > 0)) continue;
        else if (uid[c] >= 0) fluid[c] = V[c] * (1 + p[c] / K);
        else fluid[c] = fluid_new[c];
      }
      if (ex) {  // the exchange fluxes the pore nodes take, slot 4g + 2f + end (segment_fluxes' layout)
        ex->assign(4 * static_cast<std::size_t>(ns), 0.0);
        if (with_ex)
          for (idx g = 0; g < ns; ++g)
            for (int end = 0; end < 2; ++end) {
              const idx c = node_[2 * g + end];
              if (!(X[g] > 0) || !(V[c] > 0)) continue;
              for (int f = 0; f < 2; ++f)
                (*ex)[4 * g + 2 * f + end] = X[g] * (p[c] - partner(c, 4 * g + 2 * f + end));
            }
      }
      return pass;
    }
  }
  throw Error("fracture_flow (implicit): the set of cavitated nodes did not settle in 50 solves");
}

}  // namespace hfdem
