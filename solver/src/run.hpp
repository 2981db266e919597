// The run loop of hfdem-solve (docs/numerics.md §modules and §step order): builds the modules the scene
// switches on, chooses the step, and owns time, outputs, restart, progress and the stop handler.
// Instantiated for each backend in backend/.
#pragma once
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include <sys/statvfs.h>

#include "backend/array.hpp"
#include "error.hpp"
#include "make_state.hpp"
#include "modules/fracture_flow.hpp"
#include "modules/fracture_implicit.hpp"
#include "modules/fracture_solid.hpp"
#include "modules/mechanics.hpp"
#include "modules/module.hpp"
#include "modules/pore_flow.hpp"
#include "modules/pore_solid.hpp"
#include "progress.hpp"
#include "results_io.hpp"
#include "simulation.hpp"
#include "state.hpp"
#include "steady.hpp"

namespace hfdem {

namespace detail {
using Clock = std::chrono::steady_clock;
inline double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}
/// Runs one phase of a module and adds its wall time to the module's timer; with `sync` the device
/// finishes the phase first (without, its kernels' device time falls to the next module that syncs).
template <class B, class F>
void timed(B b, Module<B>& md, bool sync, F&& phase) {
  const auto t0 = Clock::now();
  phase();
  if (sync) fence(b);
  md.seconds += seconds_since(t0);
}
}  // namespace detail

/// The step from t toward `target` (an output time or time.end) at the stable step dt: the whole rest
/// when it is within dt, half of it when within 2 dt, so no step before a full one is shorter than dt / 2
/// (but where the targets themselves are closer). A short step followed by a full one lets the fracture
/// pressure build at walls that barely move and then pushes them with it: a fluid-driven run blew up at
/// outputs 1.01 dt apart (Coupling.FastInjectionIntoAClosedCrack…, tests/solver/test_coupling.cpp).
inline double step_toward(double dt, double t, double target) {
  const double left = target - t;
  if (left <= dt * (1 + 1e-9)) return left;
  return left < 2 * dt ? 0.5 * left : dt;
}

/// The modules the scene switches on, listed in the order each step advances them. Adding a module:
/// build it here and put it in the list.
template <class B>
Modules<B> build_modules(B b, const Model& m, const Setups& su, State<B>& st, bool local) {
  const bool solid = st.mech.has_value();
  std::unique_ptr<MechanicsModule<B>> mech;
  std::unique_ptr<FractureFlowModule<B>> fracture;
  std::unique_ptr<PoreFlowModule<B>> pore;
  std::unique_ptr<Module<B>> fracture_solid, pore_solid, walls;
  if (solid) mech = std::make_unique<MechanicsModule<B>>(b, m, su, *st.mech);
  if (st.fracture) {
    if (solid && m.params.fracture_implicit)
      fracture = std::make_unique<FractureImplicitModule<B>>(b, m, su, *st.fracture, st.pore ? &*st.pore : nullptr);
    else
      fracture = std::make_unique<FractureFlowModule<B>>(
          b, m, su, *st.fracture, st.pore ? st.pore->pressure.cspan() : Span<const real>{}, solid, local);
    if (solid) {
      auto c = std::make_unique<FractureSolidCoupling<B>>(b, m, st, *mech);
      if (c->walls()) walls = std::make_unique<FluidWallModule<B>>(*c);
      fracture_solid = std::move(c);
    }
  }
  if (st.pore) {
    pore = std::make_unique<PoreFlowModule<B>>(b, m, su, *st.pore,
                                               fracture ? fracture->exchange_fluxes() : Span<const real>{},
                                               fracture ? fracture->exchange_allowance() : Span<const real>{}, solid,
                                               local);
    if (solid) pore_solid = std::make_unique<PoreSolidCoupling<B>>(b, m, su, st, *mech, *pore);
  }
  // The paper's order: the solid under the fluid pressures of step n (eq 21-26), the apertures and rooms
  // from its openings (eq 2-3), the fractures (eq 1-3), the implicit walls relaxed to their fluid, the
  // couplings that follow the step's whole motion (eq 11, 27), the pores last (eq 11-12) with the step's
  // exchange and volume change.
  Modules<B> list;
  auto add = [&list](auto&& md) {
    if (md) list.push_back(std::move(md));
  };
  add(std::move(mech));
  add(std::move(fracture_solid));
  add(std::move(fracture));
  add(std::move(walls));
  add(std::move(pore_solid));  // after the walls' move: the step's whole volume change (eq 11)
  add(std::move(pore));
  return list;
}

/// One step: every module takes its rates from the state at the step's start (pore corner inflows,
/// eq 4-10), then each advances in the list's order. Only the modules of the scene are in the list.
template <class B>
void step(B b, Modules<B>& mods, const StepInfo& s) {
  for (auto& md : mods)
    if (md->begins) detail::timed(b, *md, false, [&] { md->begin_step(s); });
  for (auto& md : mods) detail::timed(b, *md, true, [&] { md->advance(s); });
}

/// The run's step: the smallest stable step of the modules that are not subcycled (all of them when
/// every module is); then each subcycled module picks its substeps for it.
template <class B>
real choose_step(Modules<B>& mods, const Params& p, RunReport& rep) {
  real lead = 1e300, any = 1e300;
  bool led = false;
  for (auto& md : mods) {
    const StepWish w = md->stable_step();
    any = std::fmin(any, w.dt);
    if (!w.subcycled) lead = std::fmin(lead, w.dt), led = true;
    if (!std::isnan(md->critical_dt())) rep.critical_dt[md->name()] = md->critical_dt();
  }
  real dt = led ? lead : any;
  if (!(dt < 1e299)) dt = p.output_interval;  // nothing limits the step (e.g. impermeable matrix)
  for (auto& md : mods) md->set_step(dt);
  rep.dt = dt;
  return dt;
}

/// What the loop carries through a run: its modules, results file, step and report.
template <class B>
struct Run {
  B b;
  const Model& m;
  const RunOptions& o;
  Modules<B>& mods;
  ResultsWriter& out;
  RunReport& rep;
  real dt = 0, scale = 0;  // the run's step; the flow modules' pressure scale [Pa]
  bool local = false;      // steady pseudo-time, each node at its own step
  double t_out = 0;        // wall time of the outputs
  std::map<std::string, double> extra;  // route-specific summary numbers

  /// One output of every module's fields; `next_out` (the next regular output time) is stored with it so
  /// that a restart continues with exactly the same steps.
  void write(double t, double next_out) {
    const auto t0 = detail::Clock::now();
    Fields f;
    for (auto& md : mods) md->write(f);  // transfer: output time
    if (!o.fields.empty())
      for (auto it = f.begin(); it != f.end();)
        it = std::find(o.fields.begin(), o.fields.end(), it->first) == o.fields.end() ? f.erase(it) : std::next(it);
    out.write_output(t, rep.steps, next_out, f);
    t_out += detail::seconds_since(t0);
  }
};

/// Steps the modules from the start (or the restart) time to the end, with checks, outputs, progress and
/// the stop handler; a steady scene until its criterion holds.
template <class B>
void march(Run<B>& r) {
  const Params& p = r.m.params;
  RunReport& rep = r.rep;
  const bool restart = !r.o.restart_path.empty();
  rep.route = r.local ? "explicit, local pseudo-time steps" : "explicit";
  if (!r.o.quiet) std::fprintf(stderr, "hfdem-solve: %s, step %.4g s\n", rep.route.c_str(), r.dt);
  const double t_end = p.t_end, eps = 1e-12 * t_end;
  const long long check_every = 64;
  double t = restart ? r.o.restart_time : 0, next_out = restart ? r.o.restart_next_output : p.output_interval;
  double t_check = t, rate = INFINITY;
  real local_span = 0;  // sum of step factors since the last check (local steps)
  Progress bar(r.o.progress, t_end);
  bool wrote_last = true;
  try {
    while (t < t_end - eps) {
      const double h = step_toward(r.dt, t, std::fmin(next_out, t_end));
      const real factor = r.local ? p.dt_safety * h / r.dt : h;  // local: fraction of each node's own step
      local_span += factor;
      step(r.b, r.mods, StepInfo{t, h, factor, rep.steps});
      t += h;
      ++rep.steps;
      wrote_last = false;
      const bool at_output = t >= next_out - eps;
      if (rep.steps % check_every == 0 || at_output || t >= t_end - eps) {
        for (auto& md : r.mods) md->check(t, rep.steps, r.scale);
        if (p.steady && t > t_check) {
          // Largest |dp/dt| / scale: over the elapsed time, or over each node's own pseudo-time.
          real change = 0;
          for (auto& md : r.mods) change = std::fmax(change, md->steady_change(r.scale, local_span));
          rate = change;  // steady scenes march with local steps: change is already per unit pseudo-time
          local_span = 0;
          t_check = t;
          if (rate < p.steady_tolerance) rep.converged = true;
        }
        bar.update(t, rep.steps, p.steady ? rate : -1);
      }
      if (at_output) {
        next_out += p.output_interval;
        r.write(t, next_out);
        wrote_last = true;
      }
      if (rep.converged) break;
      if (stop_requested() || (r.o.max_steps > 0 && rep.steps >= r.o.max_steps)) {
        rep.interrupted = true;
        rep.status = "interrupted";
        break;
      }
    }
  } catch (const Failure& f) {  // the results keep every output so far and say why
    rep.status = std::string("failed: ") + f.what();
    r.out.finish({{"steps", double(rep.steps)}, {"time", t}}, {{"status", rep.status}});
    throw Error(f.what());
  }
  if (!wrote_last) r.write(t, next_out);
  bar.finish();
  rep.time = t;
  for (auto& md : r.mods) rep.module_seconds[md->name()] += md->seconds;
  if (p.steady && !rep.interrupted) rep.status = rep.converged ? "steady" : "not converged";
  r.extra["steady_rate"] = std::isfinite(rate) ? rate : -1.0;
}

/// Steady flow-only scenes by default: the steady equations assembled and solved at once (steady.cpp).
template <class B>
void solve_direct(Run<B>& r, State<B>& st, const Setups& su) {
  const Params& p = r.m.params;
  const auto t0 = detail::Clock::now();
  const real rho_g = p.physics.gravity ? p.fluid_density * pore_flow::kGravity : 0.0;
  const SteadyResult sr = solve_steady(r.m, st.pore ? &su.pore : nullptr, st.fracture ? &su.fracture : nullptr, rho_g);
  if (st.pore) st.pore->pressure.upload(sr.pore);  // transfer: load of the steady solution
  if (st.fracture) st.fracture->pressure.upload(sr.fracture);
  RunReport& rep = r.rep;
  rep.module_seconds["steady_solve"] = detail::seconds_since(t0);
  rep.converged = true;
  rep.route = sr.method;
  rep.time = p.t_end;
  rep.status = "steady";
  r.extra["steady_unknowns"] = sr.unknowns;
  r.extra["steady_residual"] = sr.residual;
  if (!r.o.quiet)
    std::fprintf(stderr, "hfdem-solve: steady state by %s: %d unknowns, residual %.2e, %.3f s\n", sr.method.c_str(),
                 sr.unknowns, sr.residual, rep.module_seconds["steady_solve"]);
  r.write(p.t_end, p.t_end);
}

/// The run summary: the loop's numbers, each module's own, timers and critical steps; closes the results.
template <class B>
void finish(Run<B>& r, detail::Clock::time_point t_start) {
  RunReport& rep = r.rep;
  rep.outputs = r.out.outputs();
  rep.module_seconds["output"] = r.t_out;
  rep.module_seconds["total"] = detail::seconds_since(t_start);
  std::map<std::string, double> nums{{"steps", double(rep.steps)},
                                     {"time", rep.time},
                                     {"dt", r.dt},
                                     {"converged", rep.converged ? 1.0 : 0.0},
                                     {"threads", double(r.o.threads)},
                                     {"peak_host_bytes", double(MemoryLedger::peak_host_bytes())},
                                     {"peak_device_bytes", double(MemoryLedger::peak_device_bytes())}};
  for (auto& md : r.mods) {
    md->summary(nums);
    if (!std::isnan(md->critical_dt())) rep.critical_dt[md->name()] = md->critical_dt();
  }
  nums.insert(r.extra.begin(), r.extra.end());
  if (nums.count("energy_balance_error")) rep.energy_balance_error = nums["energy_balance_error"];
  for (const auto& [k, v] : rep.module_seconds) nums["wall_" + k] = v;
  for (const auto& [k, v] : rep.critical_dt) nums["critical_dt_" + k] = v;
  r.out.finish(nums, {{"status", rep.status}, {"backend", B::name}, {"route", rep.route}});
}

/// Start-up lines: each module's critical step and what it says of itself.
template <class B>
void announce(const Modules<B>& mods, const RunReport& rep, const Params& p) {
  for (const auto& [mod, c] : rep.critical_dt)
    std::fprintf(stderr, "hfdem-solve: %s: critical step %.4g s (safety %.2f)\n", mod.c_str(), c, p.dt_safety);
  for (const auto& md : mods)
    if (!md->describe().empty()) std::fprintf(stderr, "hfdem-solve: %s\n", md->describe().c_str());
}

/// Refuses, before any work, a run that would write more than time.max_outputs outputs or more bytes than
/// the results' file system has free; one output's bytes are measured from the modules' fields.
template <class B>
void check_output_budget(Modules<B>& mods, const Model& m, const RunOptions& o, bool direct) {
  const Params& p = m.params;
  const std::string& who = o.model_path.empty() ? o.restart_path : o.model_path;
  const double t0 = o.restart_path.empty() ? 0 : o.restart_time;
  // A restart copies the stopped run's outputs (about one per interval up to its time) into the new file.
  const double count = direct ? 2 : std::ceil((p.t_end - t0) / p.output_interval - 1e-9) + 1 +
                                        (o.restart_path.empty() ? 0 : std::floor(t0 / p.output_interval + 1e-9));
  char msg[480];
  if (count > p.max_outputs) {
    std::snprintf(msg, sizeof msg,
                  "%s: time.output_interval: %.3g s up to time.end = %.3g s makes %.3g outputs, above "
                  "time.max_outputs = %.3g: raise time.output_interval or time.max_outputs",
                  who.c_str(), p.output_interval, p.t_end, count, p.max_outputs);
    throw Error(msg);
  }
  Fields f;
  for (auto& md : mods) md->write(f);  // transfer: one output's fields, to size them
  double bytes = 4096;                 // group and attributes
  for (const auto& [name, v] : f)
    if (o.fields.empty() || std::find(o.fields.begin(), o.fields.end(), name) != o.fields.end())
      bytes += 8.0 * v.size() + 512;
  std::filesystem::path dir = std::filesystem::path(o.results_path).parent_path();
  if (dir.empty()) dir = ".";
  struct statvfs fs {};
  if (statvfs(dir.c_str(), &fs) != 0) return;  // no such folder: the results writer says so
  const double free_bytes = double(fs.f_bavail) * double(fs.f_frsize);
  if (count * bytes > free_bytes) {
    std::snprintf(msg, sizeof msg,
                  "%s: time.output_interval: %.3g outputs of %.3g MB would take %.3g GB, more than the %.3g GB free "
                  "in %s: raise time.output_interval or write fewer fields (--fields)",
                  who.c_str(), count, bytes / 1e6, count * bytes / 1e9, free_bytes / 1e9, dir.c_str());
    throw Error(msg);
  }
}

/// One run of hfdem-solve: the modules the scene switches on, from the model or a restart, to the end.
template <class B>
RunReport run(B b, const Model& m, const RunOptions& o) {
  const auto t_start = detail::Clock::now();
  const Params& p = m.params;
  RunReport rep;
  Setups su;
  State<B> st = make_state<B>(m, &su);
  const bool restart = !o.restart_path.empty();
  const bool direct = p.steady && o.steady_route == "direct" && !p.physics.mechanics;
  // A steady scene marched explicitly takes local pseudo-time steps (each node dt_safety times its own
  // stable step: a damped Jacobi iteration with the same fixed point); a transient one the global step.
  const bool local = p.steady && !direct;
  Modules<B> mods = build_modules(b, m, su, st, local);
  if (restart) {  // transfer: load of the stopped run's last state
    const RestartFields fields{o.restart_fields, o.restart_path};
    for (auto& md : mods) md->read(fields);
    rep.steps = o.restart_step;
  }
  for (auto& md : mods) md->sync();
  const real dt = choose_step(mods, p, rep);
  check_output_budget(mods, m, o, direct);
  ResultsWriter out(o.results_path, o.model_path, o.restart_path);
  if (!o.quiet) announce(mods, rep, p);
  real scale = 0;
  for (auto& md : mods) scale = std::fmax(scale, md->pressure_scale());
  Run<B> r{b, m, o, mods, out, rep, dt, scale, local, 0.0, {}};
  if (!restart) r.write(0.0, p.output_interval);
  if (direct) solve_direct(r, st, su);
  else march(r);
  finish(r, t_start);
  return rep;
}

}  // namespace hfdem
