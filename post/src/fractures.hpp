// The hydraulic fracture of each output (hfdem-post fractures): its wings and half-length along its
// principal axis, the aperture and pressure at the injection node, and the broken joint length.
// Definitions in docs/formats.md, "fractures".
#pragma once
#include <vector>

#include "results.hpp"

namespace hfdem::post {

/// The hydraulic fracture of one output: the fracture segments reached from the first injection node
/// through open segments (joint broken, damage >= 1, or pre-existing, kind 1), breadth-first.
struct HydraulicFracture {
  std::vector<int> segments;  // in the order reached
  std::vector<int> nodes;     // fracture nodes, the injection node first; empty when no segment is open there
  double axis_x = 1, axis_y = 0;  // unit principal axis, oriented towards +x (+y when vertical)
  double wing_a = 0, wing_b = 0;  // largest projection on +axis, on -axis (magnitude) [m]
  double half_length() const { return 0.5 * (wing_a + wing_b); }
};

/// Whether fracture segment `s` is open in an output with joint damage `damage`.
bool segment_open(const Model& m, const std::vector<double>& damage, int s);
/// The hydraulic fracture grown from fracture node `inj` (see HydraulicFracture).
HydraulicFracture hydraulic_fracture(const Model& m, const std::vector<double>& damage, int inj);
/// Total initial length [m] of the joints with damage >= 1 that are not pre-existing (kind != 1).
double broken_length(const Model& m, const std::vector<double>& damage);

struct FractureRow {
  double time;                // [s]
  double hf_half_length;      // (wing_a + wing_b) / 2 [m]
  double injection_aperture;  // mean aperture of the hydraulic fracture's segments at the injection node [m]
  double injection_pressure;  // fracture_pressure at the injection node [Pa]
  double broken_length;       // [m]
  double wing_a, wing_b;      // [m]
  double max_aperture;        // largest aperture over the hydraulic fracture's segments [m]; nan without one
};

/// One row per output. Throws one line when `r` has no damage field (no mechanics) or no injection.
std::vector<FractureRow> fracture_rows(const Results& r);

}  // namespace hfdem::post
