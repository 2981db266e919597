// The module interface of the run loop (docs/numerics.md §modules): host-side drivers over the state.
// Kernels (kernels/*.hpp) hold the physics; a module calls them in its phases; run.hpp orders the modules.
#pragma once
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "backend/forall.hpp"
#include "error.hpp"

namespace hfdem {

/// One step of the run as the modules see it.
struct StepInfo {
  double t;        // time at the start of the step [s]
  real h;          // the step [s]
  real factor;     // what the flow updates advance by: h, or (steady, local steps) the fraction of each node's own step
  long long step;  // steps done before this one
};

/// A module's stable step (its own criterion times time.dt_safety), and whether it subcycles inside the
/// run's step; the default asks for nothing.
struct StepWish {
  real dt = 1e300;
  bool subcycled = true;
};

/// A numerical failure found by a module while stepping: the loop finalizes the results with it and stops.
struct Failure : Error {
  using Error::Error;
};

/// Fields of one output, by schema name (schema.hpp).
using Fields = std::map<std::string, std::vector<double>>;

/// The last output of a stopped run, for --restart.
struct RestartFields {
  const Fields& fields;
  const std::string& path;
  /// The field `name` with `n` values, or the error that the results cannot restart.
  const std::vector<double>& get(const char* name, std::size_t n) const {
    auto it = fields.find(name);
    if (it == fields.end() || it->second.size() != n)
      throw Error(path + ": last output has no usable " + name + " to restart from");
    return it->second;
  }
};

/// The phases every module has, called by the run loop in the order of its module list. Virtual on the
/// host only: each phase calls `forall` kernels, which never make virtual calls.
template <class B>
struct Module {
  virtual ~Module() = default;
  /// Key of its timer (wall_NAME) and of its critical step (critical_dt_NAME) in the summary.
  virtual const char* name() const = 0;
  /// Restart: loads its fields of the last output (before sync).
  virtual void read(const RestartFields&) {}
  /// Derives what follows from the primary fields, at the start and after a restart's read.
  virtual void sync() {}
  /// Its stable step, from the state the run starts from.
  virtual StepWish stable_step() { return {}; }
  /// Its critical step without the safety factor (smallest so far), NaN for none.
  virtual real critical_dt() const { return NAN; }
  /// The run's step is `dt`: a subcycled module picks its substeps (or refuses, throwing Error).
  virtual void set_step(real /*dt*/) {}
  /// Rates from the state at the step's start, before any module advances (only if `begins`).
  virtual void begin_step(const StepInfo&) {}
  bool begins = false;
  /// Advances its state over the step (throws Failure on a numerical failure).
  virtual void advance(const StepInfo& s) = 0;
  /// Every 64 steps, at outputs and at the end (t after the step): NaN, blow-up, inverted elements,
  /// re-derived steps and searches; throws Failure naming the entity, where and when.
  virtual void check(double /*t*/, long long /*step*/, real /*pressure_scale*/) {}
  /// Steady runs: largest relative change per unit (pseudo-)time since the last call.
  virtual real steady_change(real /*scale*/, real /*local_span*/) { return 0; }
  /// Pressure scale of a flow module [Pa] (for the blow-up limit and the steady criterion), 0 otherwise.
  virtual real pressure_scale() const { return 0; }
  /// Its fields of one output (transfer: output time).
  virtual void write(Fields&) {}
  /// Its numbers in the run summary.
  virtual void summary(std::map<std::string, double>&) const {}
  /// One line for the start of the run ("" for none).
  virtual std::string describe() const { return {}; }
  double seconds = 0;  // wall time of its phases in the run loop
};

/// The message of a flow module whose pressure blew up or is not finite at node `i`.
inline std::string blow_up_message(const char* module, const char* entity, idx i, double x, double y, real v,
                                   double t, long long step) {
  char msg[320];
  std::snprintf(msg, sizeof msg, "%s: %s %d at (%.6g, %.6g): pressure %.6g %s at t = %.6g s (step %lld)", module,
                entity, i, x, y, v, is_finite(v) ? "blew up" : "is not finite", t, step);
  return msg;
}

template <class B>
using Modules = std::vector<std::unique_ptr<Module<B>>>;

}  // namespace hfdem
