// Fracture flow on conductive fractures (eq 1-3) and fracture-matrix exchange (eq 13-18).
#pragma once
#include <cmath>
#include <vector>

#include "backend/array.hpp"
#include "kernels/checks.hpp"

namespace hfdem::fracture_flow {

/// Default exchange coefficient of a conductive fracture in full contact with its faces:
/// h = kFullContact * (k/mu) / L, a contact resistance 1/kFullContact of the matrix over one segment length.
constexpr real kFullContact = 1e3;

/// Fracture segments: end nodes, length, transmissivity, exchange, gravity head and face pore nodes.
struct SegmentView {
  idx count = 0;
  Span<const idx> node;            // 2 per segment
  Span<const real> length;         // L [m]
  Span<const real> transmissivity; // a^3/(12 mu) or k_f a / mu [m^3/(Pa s)]; 0 = impervious
  Span<const real> exchange;       // h L / 2 per face end [m^2/(Pa s)]; 0 = none
  Span<const real> head_drop;      // rho g (y0 - y1) [Pa] (eq 1)
  Span<const idx> face_pore;       // 4 per segment: face 0 (end 0, end 1), face 1 (end 0, end 1)
};

/// Fracture nodes: pressure, volume, boundary data and the node -> segment gather list.
struct NodeView {
  idx count = 0;
  Span<real> pressure;
  Span<const real> volume;  // sum of a L / 2 over conductive segments [m^2]; 0 = inactive
  Span<const real> inflow;  // boundary inflow and injection [m^2/s]
  Span<const std::int8_t> fixed;
  Span<const real> fixed_value;
  Span<const idx> seg_begin, seg;
};

/// Junctions under the intersection rule (docs/theory.md): per junction, its branch nodes (one segment
/// end each), CSR; per branch, its segment and fracture.
struct JunctionView {
  idx count = 0;
  Span<const idx> begin, node, seg, fracture;
};

/// Permeability of a segment as a porous strip of width a: T mu / a (k_f, or a^2/12 under the cubic law).
HFDEM_HD inline real strip_permeability(real transmissivity, real aperture, real viscosity) {
  return transmissivity > 0 && aperture > 0 ? transmissivity * viscosity / aperture : 0.0;
}

/// Conductance from each branch node of junction `jj` to the junction's centre [m^2/(Pa s)]. The centre
/// is a cell of the intersection rule's permeability k_J, the harmonic mean over the meeting fractures
/// of their branches' mean k_b; branch to centre is half a branch cell in series with half the centre's,
/// each a wide and a/2 long: G = 2 k_b k_J / (mu (k_b + k_J)). A conductive branch holding no room (a
/// dormant path) takes no part; an impervious one takes part with k_b = 0 and so closes the junction.
HFDEM_HD inline void junction_conductances(const JunctionView& j, idx jj, Span<const real> T, Span<const real> aperture,
                                           Span<const std::int8_t> conductive, Span<const real> volume,
                                           real viscosity, Span<real> G) {
  const idx i0 = j.begin[jj], i1 = j.begin[jj + 1];
  auto takes_part = [&](idx i) { return !conductive[j.seg[i]] || volume[j.node[i]] > 0; };
  auto k_of = [&](idx i) { return strip_permeability(T[j.seg[i]], aperture[j.seg[i]], viscosity); };
  real inv = 0;
  int fractures = 0;
  bool closed = false;
  for (idx i = i0; i < i1; ++i) {
    if (!takes_part(i)) continue;
    bool seen = false;
    for (idx k = i0; k < i && !seen; ++k) seen = takes_part(k) && j.fracture[k] == j.fracture[i];
    if (seen) continue;
    real sum = 0;
    int n = 0;
    for (idx k = i; k < i1; ++k)
      if (takes_part(k) && j.fracture[k] == j.fracture[i]) {
        sum += k_of(k);
        ++n;
      }
    ++fractures;
    if (sum > 0) inv += n / sum;
    else closed = true;
  }
  const real kj = closed || fractures == 0 ? 0.0 : fractures / inv;
  for (idx i = i0; i < i1; ++i) {
    const real kb = takes_part(i) ? k_of(i) : 0.0;
    G[i] = kb > 0 && kj > 0 ? 2 * kb * kj / (viscosity * (kb + kj)) : 0.0;
  }
}

/// Host assembly: every ordered pair (i, k) of branch nodes of a junction, joined through its centre (no
/// storage) by G_i G_k / sum G: f(node i, node k, conductance) (the steady and implicit solves).
template <class F>
void for_junction_pairs(const std::vector<idx>& begin, const std::vector<idx>& node, const std::vector<real>& G, F f) {
  if (G.empty()) return;
  for (std::size_t jj = 0; jj + 1 < begin.size(); ++jj) {
    real sum = 0;
    for (idx i = begin[jj]; i < begin[jj + 1]; ++i) sum += G[i];
    if (!(sum > 0)) continue;
    for (idx i = begin[jj]; i < begin[jj + 1]; ++i)
      for (idx k = begin[jj]; k < begin[jj + 1]; ++k)
        if (k != i && G[i] > 0 && G[k] > 0) f(node[i], node[k], G[i] * G[k] / sum);
  }
}

template <class B>
void junction_conductance(B b, JunctionView j, Span<const real> T, Span<const real> aperture,
                          Span<const std::int8_t> conductive, Span<const real> volume, real viscosity, Span<real> G) {
  forall(b, j.count, HFDEM_LAMBDA(idx jj) { junction_conductances(j, jj, T, aperture, conductive, volume, viscosity, G); });
}

/// Flux from end 0 to end 1 [m^2/s]: cubic law with gravity (eq 1-2).
HFDEM_HD inline real segment_flux(real transmissivity, real p0, real p1, real head_drop, real length) {
  return transmissivity * (p0 - p1 + head_drop) / length;  // eq 1-2
}

/// Exchange from a fracture node into the pore node on one face at the same end (eq 14-15, 17).
HFDEM_HD inline real exchange_flux(real half_conductance, real p_fracture, real p_pore) {
  return half_conductance * (p_fracture - p_pore);
}

/// Fracture-node pressure update (eq 3 and 18; the mechanical volume change enters with coupling).
HFDEM_HD inline real updated_pressure(real p, real bulk_modulus, real inflow, real volume, real dt) {
  return p + bulk_modulus * inflow * dt / volume;  // eq 3, 18
}

/// Pore pressure a fracture node exchanges against. A dry (cavitated, p = 0) node holds no pressure
/// to lose fluid to a pore node under suction, so suction counts as zero there: it keeps its fluid >= 0.
HFDEM_HD inline real exchange_partner(real p_fracture, real p_pore, bool cavitating) {
  return cavitating && !(p_fracture > 0) && p_pore < 0 ? 0.0 : p_pore;
}

/// Per segment: the flux along it and the four exchange fluxes into its face pore nodes.
/// `pore` may be empty (no pore_flow): then no exchange is computed. `cavitating`: the coupled fluid
/// model (fluid held per node), with `exchange_partner` at dry nodes.
template <class B>
void segment_fluxes(B b, SegmentView s, Span<const real> pf, Span<const real> pore, Span<real> q, Span<real> ex,
                    bool cavitating = false) {
  const bool with_pore = pore.size > 0;
  forall(b, s.count, HFDEM_LAMBDA(idx g) {
    const real p0 = pf[s.node[2 * g]], p1 = pf[s.node[2 * g + 1]];
    q[g] = s.transmissivity[g] > 0 ? segment_flux(s.transmissivity[g], p0, p1, s.head_drop[g], s.length[g]) : 0;
    if (!with_pore) return;
    for (int f = 0; f < 2; ++f) {
      ex[4 * g + 2 * f] = exchange_flux(s.exchange[g], p0, exchange_partner(p0, pore[s.face_pore[4 * g + 2 * f]], cavitating));
      ex[4 * g + 2 * f + 1] =
          exchange_flux(s.exchange[g], p1, exchange_partner(p1, pore[s.face_pore[4 * g + 2 * f + 1]], cavitating));
    }
  });
}

/// Net inflow of fracture node c [m^2/s]: its boundary inflow, the segment fluxes gathered in CSR order
/// (junctions take all branches) and, when `ex` is given, less what leaves into both faces (eq 17).
HFDEM_HD inline real net_inflow(const NodeView& n, const SegmentView& s, Span<const real> q, Span<const real> ex, idx c) {
  real in = n.inflow[c];
  for (idx k = n.seg_begin[c]; k < n.seg_begin[c + 1]; ++k) {
    const idx g = n.seg[k];
    const int end = s.node[2 * g] == c ? 0 : 1;
    in += end == 0 ? -q[g] : q[g];
    if (ex.size > 0) in -= ex[4 * g + end] + ex[4 * g + 2 + end];
  }
  return in;
}

/// Advances free active nodes by dt (eq 3, 18), or by `dt * dt_node[c]` when `dt_node` is given.
template <class B>
void update_pressure(B b, NodeView n, SegmentView s, Span<const real> q, Span<const real> ex, real bulk_modulus,
                     real dt, Span<const real> dt_node = {}) {
  const bool local = dt_node.size > 0;
  forall(b, n.count, HFDEM_LAMBDA(idx c) {
    if (n.fixed[c]) {
      n.pressure[c] = n.fixed_value[c];
      return;
    }
    if (!(n.volume[c] > 0) || (local && !(dt_node[c] < 1e299))) return;
    n.pressure[c] = updated_pressure(n.pressure[c], bulk_modulus, net_inflow(n, s, q, ex, c), n.volume[c],
                                     local ? dt * dt_node[c] : dt);
  });
}

/// Pressure of a node holding fluid volume `fluid` in room `volume` (eq 3 integrated, linear compressibility):
/// K (fluid - volume) / volume while filled; a node with less fluid than room cavitates at zero pressure.
HFDEM_HD inline real fluid_pressure(real fluid, real volume, real bulk_modulus) {
  return fluid > volume ? bulk_modulus * (fluid - volume) / volume : 0.0;
}

/// Coupled update (walls moving): each free active node's fluid volume gains its net inflow over dt and
/// its pressure follows from the current room (eq 3). Mass is conserved exactly; opening faster than the
/// fluid arrives leaves a dry lag at zero pressure instead of unbounded suction.
template <class B>
void update_fluid(B b, NodeView n, SegmentView s, Span<const real> q, Span<const real> ex, real bulk_modulus,
                  real dt, Span<real> fluid) {
  forall(b, n.count, HFDEM_LAMBDA(idx c) {
    if (n.fixed[c]) {
      n.pressure[c] = n.fixed_value[c];
      fluid[c] = n.volume[c] * (1 + n.fixed_value[c] / bulk_modulus);
      return;
    }
    if (!(n.volume[c] > 0)) return;
    fluid[c] += net_inflow(n, s, q, ex, c) * dt;
    n.pressure[c] = fluid_pressure(fluid[c], n.volume[c], bulk_modulus);
  });
}

/// The junctions' fluxes over dt, after the nodes' update (split step): backward Euler through each
/// junction's centre, which holds no fluid. With s_b = V_b / (K dt_b), u_b = G_b s_b / (s_b + G_b) (G_b for
/// a fixed node), the centre is at p_J = sum u p / sum u and branch b takes u_b (p_J - p_b): exact
/// conservation at every junction, and no limit on the step. `fluid` given: the coupled form, fluid held
/// per node, where a node with room to spare is dry (held at p = 0, u_b = G_b) until the inflow fills it;
/// the dry set is settled by repeating the solve (a node's own virtual pressure K (F - V) / V is its
/// start once it fills). `dt_node` given: local pseudo-time steps dt * dt_node[c].
template <class B>
void junction_relax(B b, JunctionView j, NodeView n, Span<const real> G, real bulk_modulus, real dt,
                    Span<const real> dt_node = {}, Span<real> fluid = {}) {
  const bool local = dt_node.size > 0, held = fluid.size > 0;
  forall(b, j.count, HFDEM_LAMBDA(idx jj) {
    const idx i0 = j.begin[jj], i1 = j.begin[jj + 1];
    auto storage = [&](idx c) { return n.volume[c] / (bulk_modulus * dt * (local ? dt_node[c] : 1.0)); };
    auto start = [&](idx c) {  // the pressure the backward-Euler step starts from
      return held && !n.fixed[c] ? bulk_modulus * (fluid[c] - n.volume[c]) / n.volume[c] : n.pressure[c];
    };
    unsigned long long dry = 0;  // bit i - i0 (the first 64 branches): held at p = 0 this pass
    if (held)
      for (idx i = i0; i < i1 && i - i0 < 64; ++i)
        if (G[i] > 0 && !n.fixed[j.node[i]] && fluid[j.node[i]] < n.volume[j.node[i]]) dry |= 1ull << (i - i0);
    auto is_dry = [&](idx i) { return i - i0 < 64 && ((dry >> (i - i0)) & 1ull); };
    auto rate = [&](idx i) {  // u_b
      const idx c = j.node[i];
      if (n.fixed[c] || is_dry(i)) return G[i];
      const real s = storage(c);
      return G[i] * s / (s + G[i]);
    };
    real pj = 0;
    for (int pass = 0; pass <= 2 * (i1 - i0) + 2; ++pass) {
      real su = 0, sp = 0;
      for (idx i = i0; i < i1; ++i) {
        if (!(G[i] > 0)) continue;
        const real u = rate(i);
        su += u;
        sp += u * (is_dry(i) ? 0.0 : start(j.node[i]));
      }
      if (!(su > 0)) return;
      pj = sp / su;
      if (!held) break;
      bool changed = false;
      for (idx i = i0; i < i1 && i - i0 < 64; ++i) {
        const idx c = j.node[i];
        if (!(G[i] > 0) || n.fixed[c]) continue;
        if (is_dry(i) && fluid[c] + G[i] * pj * dt > n.volume[c]) {  // fills: wet from its own start
          dry &= ~(1ull << (i - i0));
          changed = true;
        } else if (!is_dry(i)) {
          const real s = storage(c), p1 = (s * start(c) + G[i] * pj) / (s + G[i]);
          if (p1 < 0) {  // empties below full: dry
            dry |= 1ull << (i - i0);
            changed = true;
          }
        }
      }
      if (!changed) break;
    }
    for (idx i = i0; i < i1; ++i) {
      const idx c = j.node[i];
      if (!(G[i] > 0) || n.fixed[c]) continue;
      const real q = rate(i) * (pj - (is_dry(i) ? 0.0 : start(c)));
      if (held) {
        fluid[c] += q * dt;
        n.pressure[c] = fluid_pressure(fluid[c], n.volume[c], bulk_modulus);
      } else {
        const real s = storage(c);
        if (s > 0) n.pressure[c] += q / s;
      }
    }
  });
}

/// The step's mean exchange fluxes over its substeps: acc = (first ? 0 : acc) + w ex, w = h_sub / h.
template <class B>
void add_exchange(B b, Span<const real> ex, real w, bool first, Span<real> acc) {
  forall(b, acc.size, HFDEM_LAMBDA(idx k) { acc[k] = (first ? 0.0 : acc[k]) + w * ex[k]; });
}

/// Fluid volume of every node at its current pressure and room, V (1 + p / K) (start and restart).
template <class B>
void fluid_from_pressure(B b, NodeView n, real bulk_modulus, Span<real> fluid) {
  forall(b, n.count, HFDEM_LAMBDA(idx c) { fluid[c] = n.volume[c] * (1 + n.pressure[c] / bulk_modulus); });
}

/// Pressure of every active node from its fluid volume and current room (after the walls moved).
template <class B>
void pressure_from_fluid(B b, NodeView n, real bulk_modulus, Span<const real> fluid) {
  forall(b, n.count, HFDEM_LAMBDA(idx c) {
    if (!n.fixed[c] && n.volume[c] > 0) n.pressure[c] = fluid_pressure(fluid[c], n.volume[c], bulk_modulus);
  });
}

/// Per-node stable step of the fracture nodes, the cubic-law analogue of eq 12 (Gershgorin form,
/// two-point couplings): V / (K_w sum(T/L + h L)); 1e300 for fixed or inactive nodes.
template <class B>
void node_critical_dt(B b, NodeView n, SegmentView s, real bulk_modulus, Span<real> dt_node) {
  forall(b, n.count, HFDEM_LAMBDA(idx c) {
    real d = 0;
    for (idx k = n.seg_begin[c]; k < n.seg_begin[c + 1]; ++k) {
      const idx g = n.seg[k];
      d += s.transmissivity[g] / s.length[g] + 2 * s.exchange[g];
    }
    dt_node[c] = (!n.fixed[c] && n.volume[c] > 0 && d > 0) ? n.volume[c] / (bulk_modulus * d) : 1e300;
  });
}

/// Critical step of the module: the smallest per-node step.
template <class B>
real critical_dt(B b, NodeView n, SegmentView s, real bulk_modulus, Span<real> dt_node) {
  node_critical_dt(b, n, s, bulk_modulus, dt_node);
  Span<const real> d = dt_node;
  return reduce_min(b, n.count, 1e300, HFDEM_LAMBDA(idx c) { return d[c]; });
}

/// Fluid stored in the fracture nodes, sum V p / K_w.
template <class B>
real stored_fluid(B b, NodeView n, real bulk_modulus) {
  return reduce_sum(b, n.count, HFDEM_LAMBDA(idx c) { return n.volume[c] * n.pressure[c] / bulk_modulus; });
}


/// Largest |p - check| / scale over active nodes, each divided by its own elapsed pseudo-time
/// `span * dt_node[c]`; copies p into check.
template <class B>
real max_relative_change(B b, NodeView n, Span<real> check, real scale, Span<const real> dt_node, real span) {
  const real r = reduce_max(b, n.count, 0.0, HFDEM_LAMBDA(idx c) {
    if (!(n.volume[c] > 0)) return 0.0;
    const real d = fabs(n.pressure[c] - check[c]) / scale;
    return dt_node[c] < 1e299 ? d / (span * dt_node[c]) : 0.0;
  });
  forall(b, n.count, HFDEM_LAMBDA(idx c) { check[c] = n.pressure[c]; });
  return r;
}

}  // namespace hfdem::fracture_flow
