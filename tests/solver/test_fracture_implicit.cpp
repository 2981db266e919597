// The implicit fracture solve (modules/fracture_implicit): narrowing it to the active network changes
// nothing, and each step conserves the fluid, on a straight crack and on one with a branch.
#include <gtest/gtest.h>

#include <numeric>

#include "fracture_chain.hpp"
#include "modules/fracture_implicit.hpp"

using namespace hfdem;

namespace {
constexpr real kK = 2.2e9, kH = 1.3e-5;

void narrow(ImplicitFractureFlow& s, const test::Chain& c) {
  std::vector<idx> segs, nodes;
  active_network(c.m.fseg_node, c.T, {}, c.fs.fixed, segs, nodes);
  s.set_active(segs, nodes);
}

real total(const std::vector<real>& v) { return std::accumulate(v.begin(), v.end(), 0.0); }
}  // namespace

TEST(FractureImplicit, ActiveNetworkGivesTheSameStepsBitwise) {
  for (int branch : {0, 3}) {
    test::Chain all = test::make_chain(41, 500, branch), act = all;
    ImplicitFractureFlow sa(all.m, all.fs, kK), sb(act.m, act.fs, kK);
    narrow(sb, act);
    for (int k = 0; k < 200; ++k) {
      sa.step(kH, all.T, all.V, all.fluid, all.p);
      sb.step(kH, act.T, act.V, act.fluid, act.p);
    }
    EXPECT_EQ(all.p, act.p) << "branch " << branch;
    EXPECT_EQ(all.fluid, act.fluid) << "branch " << branch;
    EXPECT_GT(all.p[20], 1e6) << "the injection raised the pressure";
    EXPECT_EQ(sb.analyses(), 1) << "one ordering while the pattern holds";
  }
}

TEST(FractureImplicit, EveryStepConservesTheFluid) {
  for (int branch : {0, 3}) {
    test::Chain c = test::make_chain(101, 0, branch);
    ImplicitFractureFlow s(c.m, c.fs, kK);
    const real q = total(c.fs.inflow);
    for (int k = 0; k < 100; ++k) {
      const real before = total(c.fluid);
      s.step(kH, c.T, c.V, c.fluid, c.p);
      EXPECT_NEAR(total(c.fluid), before + kH * q, 1e-12 * before) << "step " << k << ", branch " << branch;
    }
    // the pressure spreads from the injection: highest there, falling towards the tips
    EXPECT_GT(c.p[50], c.p[25]);
    EXPECT_GT(c.p[25], c.p[0]);
  }
}
