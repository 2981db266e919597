// Instantiates the run on the CPU (OpenMP) backend.
#include "run.hpp"

namespace hfdem {
RunReport run_cpu(const Model& m, const RunOptions& o) { return run(Cpu{}, m, o); }
}  // namespace hfdem
