// How the hydraulic fracture met each natural fracture (hfdem-post interaction): contact point and time,
// re-initiation on the far side, mode crossed | arrested | dilated | none. Definitions in
// docs/formats.md, "interaction".
#pragma once
#include <string>
#include <vector>

#include "results.hpp"

namespace hfdem::post {

/// One joint as the classification sees it (the last output).
struct InteractionJoint {
  int a, b;             // end vertices (ids into InteractionInput::x, y; equal ids = equal positions)
  int fracture;         // [[fracture]] index of a natural-fracture joint, -1 for a rock joint
  bool broken;          // rock joints: damage >= 1 (natural-fracture joints: ignored)
  double break_time;    // [s], rock joints that are broken
  double pressure;      // natural-fracture joints: fracture pressure [Pa], nan unknown
};

struct InteractionInput {
  std::vector<double> x, y;                // vertex positions [m]
  std::vector<InteractionJoint> joints;
  std::vector<int> injection_vertices;     // the [[injection]] points' vertices
  int n_fractures = 0;                     // [[fracture]] entries (rows of the output)
  double in_situ_x = 0, in_situ_y = 0, in_situ_xy = 0;  // compressive in-situ stress [Pa]
  double tolerance = 1e-9;                 // on-line distance [m]
};

enum class InteractionMode { Crossed, Arrested, Dilated, None };
const char* mode_name(InteractionMode m);

struct InteractionRow {
  int fracture;
  InteractionMode mode = InteractionMode::None;
  double offset;                   // along the fracture from contact to re-initiation [m]; nan without one
  double contact_time;             // [s]; nan for none
  double contact_x, contact_y;     // [m]; nan for none
  int branch = 0;                  // +1 / -1: re-initiation towards the fracture's + / - end; 0 none or at X
  double h = 0;                    // edge length used in the crossing tolerance [m]; 0 for none
  double pressurised_fraction = 0; // larger of the two branches' pressurised length fractions
};

/// Normal stress [Pa, compressive] of in-situ stress (sx, sy, sxy compressive) on a line of unit
/// direction (ux, uy): n.S.n with n = (-uy, ux).
double resolved_normal_stress(double sx, double sy, double sxy, double ux, double uy);

/// One row per natural fracture 0 .. n_fractures-1 (pure; definitions in docs/formats.md).
std::vector<InteractionRow> classify_interactions(const InteractionInput& in);

/// The classification input of the last output of `r`. Throws one line naming the file when `r` has no
/// damage field, was not run with fracturing, has no [[fracture]] or no [[injection]].
InteractionInput interaction_input(const Results& r);
inline std::vector<InteractionRow> interaction_rows(const Results& r) {
  return classify_interactions(interaction_input(r));
}

}  // namespace hfdem::post
