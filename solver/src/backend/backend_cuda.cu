// Instantiates the run on the CUDA backend (same kernel source as the CPU).
#include "run.hpp"

namespace hfdem {
RunReport run_cuda(const Model& m, const RunOptions& o) { return run(Cuda{}, m, o); }
}  // namespace hfdem
