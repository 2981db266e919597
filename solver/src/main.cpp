// hfdem-solve: model (HDF5) -> results (HDF5 time series), on the CPU or on CUDA.
#include <sys/resource.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <algorithm>
#include <cstdlib>
#include <string>

#include "backend/array.hpp"
#include "error.hpp"
#include "model.hpp"
#include "schema.hpp"
#include "simulation.hpp"

using namespace hfdem;

namespace {
const char* kUsage =
    "usage: hfdem-solve MODEL.h5 -o RESULTS.h5 [--backend cpu|cuda] [--threads N] [--steady direct|explicit]\n"
    "                   [--max-steps N] [--fields F1,F2,...] [--no-progress] [--quiet]\n"
    "       hfdem-solve --restart RESULTS.h5 [-o RESULTS.h5] [--backend ...] [--threads N]\n"
    "       hfdem-solve --version\n"
    "  Runs the physics modules the model's scene switches on and writes an HDF5 time series.\n"
    "  --steady direct    a steady flow-only scene is solved as one sparse system (default)\n"
    "  --steady explicit  it is marched in time until the steady criterion holds\n"
    "  --max-steps N      stop after N steps in total, as if interrupted (outputs finalized)\n"
    "  --fields LIST      write only these fields per output (smaller files; no restart from them)\n"
    "  --restart FILE     continue an interrupted run (or a killed run's FILE.tmp) from its last output;\n"
    "                     the results go to -o (default: FILE, without .tmp)\n"
    "  Ctrl-C / SIGTERM   stop at the next step with the outputs so far finalized (exit 130)\n";

bool built_with_cuda();

bool known_field(const std::string& f) {
  using namespace schema;
  for (const char* k : {kPorePressure, kFracturePressure, kDisplacementX, kDisplacementY, kVelocityX, kVelocityY,
                        kStressXX, kStressYY, kStressXY, kDamage, kBreakTime, kBreakMode, kSlip, kJointWork, kJointShift,
                        kAperture, kFractureFluid, kBoundaryForce, kQuasiStatic, kEnergyState})
    if (f == k) return true;
  return false;
}
}  // namespace

int main(int argc, char** argv) {
  RunOptions o;
  std::string backend = "cpu";
  bool no_progress = false;
  std::string restart;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      auto next = [&]() -> std::string {
        if (i + 1 >= argc) throw Error(a + ": expected a value");
        return argv[++i];
      };
      if (a == "-h" || a == "--help") {
        std::fputs(kUsage, stdout);
        return 0;
      } else if (a == "--version") {
        std::printf("hfdem-solve 0.1.0\nbackends: cpu (OpenMP)%s\n", built_with_cuda() ? ", cuda" : "");
        return 0;
      } else if (a == "-o") o.results_path = next();
      else if (a == "--backend") {
        backend = next();
        if (backend != "cpu" && backend != "cuda") throw Error("--backend: expected cpu or cuda (got \"" + backend + "\")");
      } else if (a == "--threads") {
        const std::string v = next();
        char* end = nullptr;
        const long n = std::strtol(v.c_str(), &end, 10);
        if (!end || *end || n < 1) throw Error("--threads: expected a positive integer (got \"" + v + "\")");
        o.threads = static_cast<int>(n);
      } else if (a == "--steady") {
        o.steady_route = next();
        if (o.steady_route != "direct" && o.steady_route != "explicit")
          throw Error("--steady: expected direct or explicit (got \"" + o.steady_route + "\")");
      } else if (a == "--max-steps") {
        const std::string v = next();
        char* end = nullptr;
        const long long n = std::strtoll(v.c_str(), &end, 10);
        if (!end || *end || n < 1) throw Error("--max-steps: expected a positive integer (got \"" + v + "\")");
        o.max_steps = n;
      } else if (a == "--fields") {
        const std::string v = next();
        std::size_t b = 0;
        while (b <= v.size()) {
          const std::size_t e = std::min(v.find(',', b), v.size());
          const std::string f = v.substr(b, e - b);
          if (!known_field(f)) throw Error("--fields: unknown field \"" + f + "\" (see docs/formats.md)");
          o.fields.push_back(f);
          b = e + 1;
        }
      } else if (a == "--restart") restart = next();
      else if (a == "--no-progress") no_progress = true;
      else if (a == "--quiet") o.quiet = true;
      else if (!a.empty() && a[0] == '-') throw Error(a + ": unknown option (see --help)");
      else if (o.model_path.empty()) o.model_path = a;
      else throw Error(a + ": unexpected argument (one model file only)");
    }
    if (!restart.empty()) {
      if (!o.model_path.empty()) throw Error(o.model_path + ": give either MODEL.h5 or --restart, not both");
      if (o.results_path.empty()) {
        o.results_path = restart;
        const std::string tmp = ".tmp";
        if (o.results_path.size() > tmp.size() && o.results_path.compare(o.results_path.size() - tmp.size(), tmp.size(), tmp) == 0)
          o.results_path.resize(o.results_path.size() - tmp.size());
      }
    } else if (o.model_path.empty() || o.results_path.empty()) {
      std::fputs(kUsage, stderr);
      return 2;
    }
    o.progress = !no_progress && !o.quiet && isatty(STDERR_FILENO);
    const Model m = restart.empty() ? read_model_file(o.model_path) : read_restart(restart, o);
    if (!restart.empty() && !o.quiet)
      std::fprintf(stderr, "hfdem-solve: restarting %s from t = %.6g s (step %lld)\n", restart.c_str(), o.restart_time,
                   o.restart_step);
    set_cpu_threads(o.threads);
    install_stop_handler();
    RunReport r;
    if (backend == "cuda") {
      if (!built_with_cuda()) throw Error("--backend cuda: this hfdem-solve was built without CUDA");
      if (!cuda_available()) throw Error("--backend cuda: no CUDA device found");
      r = run_cuda(m, o);
    } else {
      r = run_cpu(m, o);
    }
    if (!o.quiet) {
      std::fprintf(stderr, "hfdem-solve: %s (%s): %lld steps to t = %.6g s, %d outputs -> %s\n", r.status.c_str(),
                   r.route.c_str(), r.steps, r.time, r.outputs, o.results_path.c_str());
      if (!std::isnan(r.energy_balance_error))
        std::fprintf(stderr, "hfdem-solve: energy balance: work in and energy held, moving or dissipated differ by %.3g %%\n",
                     100 * r.energy_balance_error);
      std::fprintf(stderr, "hfdem-solve: wall time per module:");
      for (const auto& [k, v] : r.module_seconds) std::fprintf(stderr, " %s %.3f s;", k.c_str(), v);
      struct rusage ru {};
      getrusage(RUSAGE_SELF, &ru);
      std::fprintf(stderr, "\nhfdem-solve: peak memory: host %.1f MiB (resident), device %.1f MiB (%s)\n",
                   ru.ru_maxrss / 1024.0, MemoryLedger::peak_device_bytes() / 1048576.0,
                   backend == "cuda" ? cuda_device_name() : "none");
    }
    // A killed run's partial file, now continued into the final results, is no longer needed.
    if (!restart.empty() && restart != o.results_path && restart == o.results_path + ".tmp") std::remove(restart.c_str());
    if (r.interrupted) return 130;
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hfdem-solve: error: %s\n", e.what());
    return 1;
  }
}

namespace {
bool built_with_cuda() {
#ifdef HFDEM_HAVE_CUDA
  return true;
#else
  return false;
#endif
}
}  // namespace
