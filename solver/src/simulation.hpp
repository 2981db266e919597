// One run of hfdem-solve on a backend: builds the modules the scene asks for and advances them.
#pragma once
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "model.hpp"

namespace hfdem {

struct RunOptions {
  std::string model_path, results_path;
  int threads = 0;
  bool progress = false;  // a progress bar on stderr
  bool quiet = false;
  /// Steady flow-only scenes: "direct" assembles and solves the steady equations (default),
  /// "explicit" marches the explicit update in time until the steady criterion holds.
  std::string steady_route = "direct";
  /// Stop (as if interrupted) after this many steps in total; 0 = no limit.
  long long max_steps = 0;
  /// Write only these fields per output (empty: all). Such results cannot be restarted from.
  std::vector<std::string> fields;
  /// Continue a stopped run: its results file (the new file starts as a copy of it) and its last state.
  std::string restart_path;
  double restart_time = 0, restart_next_output = 0;
  long long restart_step = 0;
  std::map<std::string, std::vector<double>> restart_fields;
};

struct RunReport {
  long long steps = 0;
  double time = 0;
  bool converged = false;  // steady runs
  bool interrupted = false;
  std::string status = "completed";
  std::map<std::string, double> module_seconds;  // wall time per physics module
  std::map<std::string, double> critical_dt;     // per module
  double dt = 0;
  int outputs = 0;
  std::string route;  // "explicit" or the steady solver's method
  double energy_balance_error = NAN;  // mechanics: the solid's energy balance at the end (docs/numerics.md)
};

/// Runs the model on one backend (the switch at the top; templates below, in run.hpp).
/// Throws hfdem::Error on bad input or a numerical failure, naming the entity and the time.
RunReport run_cpu(const Model& m, const RunOptions& o);
RunReport run_cuda(const Model& m, const RunOptions& o);  // throws in a build without CUDA

/// Reads a stopped run's results for --restart: model, last output time, step and fields; throws when
/// the file is not an hfdem results file or the run has nothing left to do.
Model read_restart(const std::string& results_path, RunOptions& o);

/// Set by SIGINT/SIGTERM: the run stops at the next step with its outputs finalized.
void install_stop_handler();
bool stop_requested();

}  // namespace hfdem
