// Mechanics step throughput through the real run loop: triangle-steps per second per backend and size.
// usage: hfdem-bench-mech [--backend cpu|cuda] [--threads N] [--sizes 1e4,1e5,1e6] [--steps N]
//                         [--intact implicit|explicit]  (mechanics.intact_joints; default implicit)
// Prints one markdown table row per size (the header first).
#include "bench_common.hpp"

using namespace hfdem;

namespace {
// A clamped block under in-situ stress and an end traction, with fracturing on (joints evaluate their
// softening criteria every step but stay intact).
const char* kScene =
    "[domain]\nrectangle = [0.0, 0.0, 2.0, 2.0]\n[mesh]\nsize = 0.1\n[physics]\nmechanics = true\nfracturing = true\n"
    "[rock]\nyoung_modulus = 10e9\ntensile_strength = 1e8\ncohesion = 1e8\nfracture_energy_I = 1e4\n"
    "fracture_energy_II = 1e6\n[in_situ_stress]\nx = 8e6\ny = 3e6\n"
    "[[boundary]]\nside = \"left\"\nfix_x = true\nfix_y = true\n[[boundary]]\nside = \"right\"\ntraction = [1e6, 0.0]\n"
    "[time]\nend = 1e3\noutput_interval = 1e3\n";

// Bytes per triangle-step, each array touched once (no cache reuse):
// triangle kernel: corners x, y, vx, vy read (96) and written (96), dm_inv (32), mass (8), edge_joint (12),
// bc (4), three gathered joint-side forces (96) = 344;
// joint kernel, about 1.5 joints per triangle: corner ids (16), positions and velocities of 4 corners (128),
// length (8), material (1), damage r/w (16), work r/w (16), forces written (64) = 249, x 1.5 = 373.5.
constexpr double kBytesPerTriangleStep = 344 + 373.5;
}  // namespace

bool g_explicit = false;  // --intact explicit

// A fixed number of steps (the run stops as interrupted at --max-steps).
RunReport run_steps(Model& m, RunOptions& o, bool cuda, long steps) {
  o.max_steps = steps;
  if (g_explicit) m.params.intact_penalty = 0;
  write_model(o.model_path, m);
  return cuda ? run_cuda(m, o) : run_cpu(m, o);
}

int main(int argc, char** argv) {
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--intact" && i + 1 < argc) {
      const std::string v = argv[++i];
      if (v != "implicit" && v != "explicit") {
        std::fprintf(stderr, "hfdem-bench-mech: --intact: expected implicit or explicit (got %s)\n", v.c_str());
        return 2;
      }
      g_explicit = v == "explicit";
      continue;
    }
    args.push_back(argv[i]);
  }
  argc = static_cast<int>(args.size());
  argv = args.data();
  return bench::main({"hfdem-bench-mech", kScene, "mechanics", kBytesPerTriangleStep, 100, true, run_steps}, argc, argv);
}
