// Backward-Euler fracture flow (see fracture_implicit.hpp).
#include "modules/fracture_implicit.hpp"

#include <Eigen/SparseCholesky>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "error.hpp"
#include "kernels/fracture_flow.hpp"

namespace hfdem {

// The system's factorization, kept with the sequence of entries it was analysed for: while the rows and
// columns the assembly emits repeat (most steps), each entry goes straight to its slot of the permuted
// upper triangle and only the numeric factorization is redone.
struct ImplicitFractureFlow::Factor {
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Upper, Eigen::NaturalOrdering<int>> ldlt;
  Eigen::SparseMatrix<double> a;  // P A P^T, upper triangle, column-major (its pattern fixed)
  std::vector<int> rows, cols;    // the entries' sequence this was built for
  std::vector<int> slot;          // per entry: its place in a's values, -1 for the mirrored half
  std::vector<int> perm;          // unknown u -> row perm[u] of a (fill-reducing, AMD)
  Eigen::VectorXd b, x;
  int n = -1;
  std::vector<Eigen::Triplet<double>> tr;  // this step's entries (kept: no allocation per step)

  bool same(int n_, const std::vector<Eigen::Triplet<double>>& tr) const {
    if (n_ != n || tr.size() != rows.size()) return false;
    for (std::size_t k = 0; k < tr.size(); ++k)
      if (tr[k].row() != rows[k] || tr[k].col() != cols[k]) return false;
    return true;
  }
  void analyse(int n_, const std::vector<Eigen::Triplet<double>>& tr) {
    n = n_;
    rows.resize(tr.size()), cols.resize(tr.size()), slot.assign(tr.size(), -1);
    for (std::size_t k = 0; k < tr.size(); ++k) rows[k] = tr[k].row(), cols[k] = tr[k].col();
    Eigen::SparseMatrix<double> full(n, n);
    full.setFromTriplets(tr.begin(), tr.end());
    Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> pinv;
    Eigen::AMDOrdering<int>()(full, pinv);
    perm.resize(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) perm[static_cast<std::size_t>(pinv.indices()[k])] = k;
    std::vector<Eigen::Triplet<double>> up;
    up.reserve(tr.size());
    for (std::size_t k = 0; k < tr.size(); ++k) {
      const int r = perm[rows[k]], c = perm[cols[k]];
      if (r <= c) up.emplace_back(r, c, 1.0);
    }
    a.resize(n, n);
    a.setFromTriplets(up.begin(), up.end());
    a.makeCompressed();
    for (std::size_t k = 0; k < tr.size(); ++k) {
      const int r = perm[rows[k]], c = perm[cols[k]];
      if (r > c) continue;
      const int* begin = a.innerIndexPtr() + a.outerIndexPtr()[c];
      const int* end = a.innerIndexPtr() + a.outerIndexPtr()[c + 1];
      slot[k] = static_cast<int>(std::lower_bound(begin, end, r) - a.innerIndexPtr());
    }
    ldlt.analyzePattern(a);
    b.resize(n), x.resize(n);
  }
  /// Factorizes the entries' values and solves for rhs into x (unknown order).
  bool solve(const std::vector<Eigen::Triplet<double>>& tr, const Eigen::VectorXd& rhs) {
    double* v = a.valuePtr();
    std::fill(v, v + a.nonZeros(), 0.0);
    for (std::size_t k = 0; k < tr.size(); ++k)
      if (slot[k] >= 0) v[slot[k]] += tr[k].value();
    ldlt.factorize(a);
    if (ldlt.info() != Eigen::Success) return false;
    for (int u = 0; u < n; ++u) b[perm[u]] = rhs[u];
    const Eigen::VectorXd y = ldlt.solve(b);
    for (int u = 0; u < n; ++u) x[u] = y[perm[u]];
    return true;
  }
};

ImplicitFractureFlow::ImplicitFractureFlow(const Model& m, const FractureSetup& fs, real bulk_modulus)
    : node_(m.fseg_node.begin(), m.fseg_node.end()),
      j_begin_(m.fjunc_begin.begin(), m.fjunc_begin.end()),
      j_node_(m.fjunc_node.begin(), m.fjunc_node.end()),
      length_(fs.length),
      head_drop_(fs.head_drop),
      inflow_(fs.inflow),
      fixed_value_(fs.fixed_value),
      fixed_(fs.fixed),
      cavitated_(fs.volume.size(), 0),
      bulk_modulus_(bulk_modulus) {}

void active_network(const std::vector<idx>& seg_node, const std::vector<real>& T, const std::vector<real>& X,
                    const std::vector<std::int8_t>& fixed, std::vector<idx>& segments, std::vector<idx>& nodes) {
  std::vector<std::int8_t> on(fixed.size(), 0);
  segments.clear();
  for (std::size_t g = 0; g < T.size(); ++g)
    if (T[g] > 0 || (!X.empty() && X[g] > 0)) {
      segments.push_back(static_cast<idx>(g));
      on[seg_node[2 * g]] = on[seg_node[2 * g + 1]] = 1;
    }
  nodes.clear();
  for (std::size_t c = 0; c < on.size(); ++c)
    if (on[c] || fixed[c]) nodes.push_back(static_cast<idx>(c));
}

void ImplicitFractureFlow::set_active(std::vector<idx> segments, std::vector<idx> nodes) {
  aseg_ = std::move(segments);
  anode_ = std::move(nodes);
  active_set_ = true;
  std::fill(uid_.begin(), uid_.end(), -1);
}

int ImplicitFractureFlow::step(real h, const std::vector<real>& T, const std::vector<real>& V,
                               std::vector<real>& fluid, std::vector<real>& p, const std::vector<real>& X,
                               const std::vector<real>& fpp, std::vector<real>* ex, const std::vector<real>& G) {
  const bool with_ex = !X.empty();
  const idx nc = static_cast<idx>(V.size()), ns = static_cast<idx>(length_.size());
  if (!active_set_) {  // every node and segment (set_active narrows both to the conductive network)
    aseg_.resize(static_cast<std::size_t>(ns));
    anode_.resize(static_cast<std::size_t>(nc));
    for (idx g = 0; g < ns; ++g) aseg_[g] = g;
    for (idx c = 0; c < nc; ++c) anode_[c] = c;
    active_set_ = true;
  }
  uid_.resize(static_cast<std::size_t>(nc), -1);
  fluid_new_.resize(static_cast<std::size_t>(nc), 0.0);
  // Junctions: branch i to branch k through the centre (no storage), G_i G_k / sum G (junction_relax).
  auto for_junction_pairs = [&](auto f) { fracture_flow::for_junction_pairs(j_begin_, j_node_, G, f); };
  // Cavitated (known, p = 0) nodes do not lose fluid to pore suction (fracture_flow::exchange_partner).
  auto partner = [&](idx c, idx slot) {
    return fracture_flow::exchange_partner(p[c], fpp[slot], cavitated_[c] != 0);
  };
  const real K = bulk_modulus_;
  std::vector<int>& uid = uid_;
  std::vector<real>& fluid_new = fluid_new_;
  for (int pass = 1; pass <= 50; ++pass) {
    // Unknowns: free active nodes not cavitated. Known: fixed (their value), cavitated (0).
    int n = 0;
    for (const idx c : anode_) {
      if (!fixed_[c] && V[c] > 0 && !cavitated_[c]) uid[c] = n++;
      else uid[c] = -1;
      if (fixed_[c]) p[c] = fixed_value_[c];
      else if (cavitated_[c] && V[c] > 0) p[c] = 0;
    }
    // Row i: (V_i/K) p_i + h sum_g T_g/L_g (p_i - p_j) = fluid_i - V_i + h (Q_i + gravity terms)  (eq 1-3)
    if (!factor_) factor_ = std::make_shared<Factor>();
    std::vector<Eigen::Triplet<double>>& tr = factor_->tr;
    tr.clear();
    Eigen::VectorXd rhs(n);
    for (const idx c : anode_)
      if (uid[c] >= 0) {
        tr.emplace_back(uid[c], uid[c], V[c] / K);
        rhs[uid[c]] = fluid[c] - V[c] + h * inflow_[c];
      }
    // Exchange (eq 14-17): h L / 2 (p_c - p_face) from each segment end into each face's pore node.
    if (with_ex)
      for (const idx g : aseg_) {
        if (!(X[g] > 0)) continue;
        for (int end = 0; end < 2; ++end) {
          const int u = uid[node_[2 * g + end]];
          if (u < 0) continue;
          for (int f = 0; f < 2; ++f) {
            tr.emplace_back(u, u, h * X[g]);
            rhs[u] += h * X[g] * fpp[4 * g + 2 * f + end];
          }
        }
      }
    for (const idx g : aseg_) {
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
      Factor& f = *factor_;
      if (!f.same(n, tr)) {  // the ordering is kept while the pattern is unchanged (most steps)
        f.analyse(n, tr);
        ++analyses_;
      }
      if (!f.solve(tr, rhs)) throw Error("fracture_flow (implicit): the system could not be factorized");
      for (const idx c : anode_)
        if (uid[c] >= 0) p[c] = f.x[uid[c]];
    }
    ++solves_;
    // Fluid of the known nodes from the fluxes; the active set changes where a sign is wrong.
    for (const idx c : anode_) fluid_new[c] = (uid[c] < 0 && !fixed_[c] && V[c] > 0) ? fluid[c] + h * inflow_[c] : 0;
    for (const idx g : aseg_) {
      if (!(T[g] > 0)) continue;
      const idx a = node_[2 * g], b = node_[2 * g + 1];
      const real q = h * T[g] * (p[a] - p[b] + head_drop_[g]) / length_[g];
      fluid_new[a] -= q;
      fluid_new[b] += q;
    }
    if (with_ex)
      for (const idx g : aseg_)
        for (int end = 0; end < 2; ++end) {
          const idx c = node_[2 * g + end];
          if (!(X[g] > 0) || !(V[c] > 0)) continue;
          for (int f = 0; f < 2; ++f) fluid_new[c] -= h * X[g] * (p[c] - partner(c, 4 * g + 2 * f + end));
        }
    for_junction_pairs([&](idx a, idx b, real c) { fluid_new[a] += h * c * (p[b] - p[a]); });
    bool changed = false;
    for (const idx c : anode_) {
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
      for (const idx c : anode_) {
        if (fixed_[c]) fluid[c] = V[c] * (1 + fixed_value_[c] / K);
        else if (!(V[c] > 0)) continue;
        else if (uid[c] >= 0) fluid[c] = V[c] * (1 + p[c] / K);
        else fluid[c] = fluid_new[c];
      }
      if (ex) {  // the exchange fluxes the pore nodes take, slot 4g + 2f + end (segment_fluxes' layout)
        ex->resize(4 * static_cast<std::size_t>(ns), 0.0);
        for (const idx g : aseg_) std::fill_n(ex->begin() + 4 * g, 4, 0.0);
        if (with_ex)
          for (const idx g : aseg_)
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
