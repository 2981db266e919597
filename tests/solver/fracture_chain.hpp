// A straight crack of n fracture nodes for the implicit fracture solve (tests and hfdem-bench-fracture):
// KGD-like opening, injection at the centre, optionally a branch and dormant segments beside it.
#pragma once
#include <cmath>
#include <vector>

#include "model.hpp"
#include "state.hpp"

namespace hfdem::test {

struct Chain {
  Model m;
  FractureSetup fs;
  std::vector<real> T, V, fluid, p;
};

/// n nodes on a crack of half-length 1 m (segments 0 .. n-2), then `branch` segments from the centre
/// node off the crack (open, as conductive as the crack's centre), then `dormant` segments of no
/// conductance between further nodes. Fluid at 1 MPa in every room.
inline Chain make_chain(int n, int dormant, int branch = 0) {
  Chain c;
  const int crack = n - 1, ns = crack + branch + dormant;
  const int nc = n + branch + (dormant > 0 ? dormant + 1 : 0);
  const real len = 2.0 / (n - 1), mu = 1e-3, K = 2.2e9;
  c.m.fseg_node.resize(2 * static_cast<std::size_t>(ns));
  auto aperture = [&](real x) { return 1e-3 * std::sqrt(std::fmax(1e-4, 1 - x * x)); };
  c.T.assign(ns, 0.0);
  c.V.assign(nc, 0.0);
  for (int g = 0; g < ns; ++g) {
    int a, b;
    real ap = 0;
    if (g < crack) {
      a = g, b = g + 1, ap = aperture(-1 + (g + 0.5) * len);
    } else if (g < crack + branch) {
      a = g == crack ? n / 2 : n + (g - crack) - 1, b = n + (g - crack), ap = aperture(0);
    } else {
      a = n + branch + (g - crack - branch), b = a + 1;
    }
    c.m.fseg_node[2 * g] = a;
    c.m.fseg_node[2 * g + 1] = b;
    if (ap > 0) {
      c.T[g] = ap * ap * ap / (12 * mu);
      c.V[a] += 0.5 * ap * len;
      c.V[b] += 0.5 * ap * len;
    }
  }
  c.fs.length.assign(ns, len);
  c.fs.head_drop.assign(ns, 0.0);
  c.fs.inflow.assign(nc, 0.0);
  c.fs.inflow[n / 2] = 1e-3;
  c.fs.fixed.assign(nc, 0);
  c.fs.fixed_value.assign(nc, 0.0);
  c.fs.volume = c.V;
  c.p.assign(nc, 1e6);
  c.fluid.resize(nc);
  for (int k = 0; k < nc; ++k) c.fluid[k] = c.V[k] * (1 + c.p[k] / K);
  return c;
}

}  // namespace hfdem::test
