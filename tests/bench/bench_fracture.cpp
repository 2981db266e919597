// Host solve of the implicit fracture flow (modules/fracture_implicit): microseconds per step on a
// straight crack of n nodes (KGD-like opening, injection at the centre), alone or inside a network of
// dormant segments (growth anywhere) that set_active leaves out.
// usage: hfdem-bench-fracture [--sizes 100,561,2000] [--steps N] [--dormant K]
// Prints one markdown table row per size (the header first).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "../solver/fracture_chain.hpp"
#include "modules/fracture_implicit.hpp"

using namespace hfdem;

int main(int argc, char** argv) {
  std::string sizes = "100,561,2000";
  long steps = 2000;
  int dormant = 0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--sizes") sizes = v;
    else if (a == "--steps") steps = std::atol(v.c_str());
    else if (a == "--dormant") dormant = std::atoi(v.c_str());
    else {
      std::fprintf(stderr, "hfdem-bench-fracture: unknown option %s\n", a.c_str());
      return 2;
    }
  }
  std::printf("| crack nodes | dormant segments | network | steps | host solve [us/step] |\n| --- | --- | --- | --- | --- |\n");
  std::size_t pos = 0;
  while (pos < sizes.size()) {
    const std::size_t end = sizes.find(',', pos);
    const int n = std::max(3, std::atoi(sizes.substr(pos, end - pos).c_str()));
    pos = end == std::string::npos ? sizes.size() : end + 1;
    for (int narrow = 0; narrow < (dormant > 0 ? 2 : 1); ++narrow) {
      test::Chain c = test::make_chain(n, dormant);
      ImplicitFractureFlow s(c.m, c.fs, 2.2e9);
      if (narrow) {
        std::vector<idx> segs, nodes;
        active_network(c.m.fseg_node, c.T, {}, c.fs.fixed, segs, nodes);
        s.set_active(segs, nodes);
      }
      s.step(1.3e-5, c.T, c.V, c.fluid, c.p);  // the first step orders the system
      const auto t0 = std::chrono::steady_clock::now();
      for (long k = 0; k < steps; ++k) s.step(1.3e-5, c.T, c.V, c.fluid, c.p);
      const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() / steps;
      std::printf("| %d | %d | %s | %ld | %.2f |\n", n, dormant, narrow ? "active only" : "all", steps, us);
      std::fflush(stdout);
    }
  }
  return 0;
}
