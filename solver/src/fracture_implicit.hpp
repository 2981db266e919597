// Backward-Euler fracture flow for coupled runs (time.fracture_flow = "implicit"; docs/numerics.md).
// One sparse solve per mechanics step on the host, for either backend: the fracture network is small
// next to the solid, and the explicit scheme's step 12 mu L^2 / (K a^2) collapses as apertures grow.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "backend/array.hpp"
#include "model.hpp"
#include "state.hpp"

namespace hfdem {

class ImplicitFractureFlow {
 public:
  ImplicitFractureFlow(const Model& m, const FractureSetup& fs, real bulk_modulus);
  /// Advances the fluid held per node over h with the segments' transmissivity T and the nodes' room V
  /// (eq 1-3, integrated). Nodes whose room exceeds their fluid cavitate at p = 0 (an active set, settled
  /// by repeated solves). Updates `fluid` and `pressure` in place; returns the number of solves.
  /// With pore flow: the segments' exchange h L / 2 per face end and the pore pressures (held over the
  /// step); `ex` gets the exchange fluxes into the pore nodes, 4 per segment as fracture_flow::segment_fluxes.
  int step(real h, const std::vector<real>& transmissivity, const std::vector<real>& volume,
           std::vector<real>& fluid, std::vector<real>& pressure, const std::vector<real>& exchange = {},
           const std::vector<real>& pore_pressure = {}, std::vector<real>* ex = nullptr);
  long long solves() const { return solves_; }

 private:
  std::vector<idx> node_, face_pore_;  // 2 and 4 per segment
  std::vector<real> length_, head_drop_, inflow_, fixed_value_;
  std::vector<std::int8_t> fixed_;
  std::vector<std::int8_t> cavitated_;
  real bulk_modulus_;
  long long solves_ = 0;
};

}  // namespace hfdem
