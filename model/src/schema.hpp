// HDF5 schema shared by hfdem-mesh (writes), hfdem-solve (reads model, writes results) and hfdem-post.
// docs/formats.md documents every name here.
#pragma once

namespace hfdem::schema {
constexpr long long kModelVersion = 6;    // 2: /injection; 3: mechanics, paths, boundary mechanics; 4: fracture_implicit, eq 27; 5: junctions; 6: rock zones
constexpr long long kModelOldest = 4;     // still read (no junction datasets: open junctions)
constexpr long long kResultsVersion = 3;  // 2: fracture_pressure, next_output; 3: mechanics fields
constexpr const char* kModelKind = "hfdem-model";
constexpr const char* kResultsKind = "hfdem-results";

// Root attributes.
constexpr const char* kAttrKind = "kind";
constexpr const char* kAttrVersion = "schema_version";
constexpr const char* kAttrTitle = "title";
constexpr const char* kAttrScene = "scene_toml";

// Groups of a model file (a results file holds a copy under /model).
constexpr const char* kParams = "parameters";
constexpr const char* kVertices = "vertices";
constexpr const char* kTriangles = "triangles";
constexpr const char* kJoints = "joints";
constexpr const char* kBoundary = "boundary_edges";
constexpr const char* kPore = "pore_nodes";
constexpr const char* kFractures = "fractures";
constexpr const char* kPaths = "fracture_paths";
constexpr const char* kFracNodes = "fracture_nodes";
constexpr const char* kFracSegments = "fracture_segments";
constexpr const char* kInjection = "injection";
constexpr const char* kZones = "rock_zones";
constexpr const char* kResultsModel = "model";
constexpr const char* kSeries = "series";
constexpr const char* kSummary = "summary";

// Field names (SPEC §2), verbatim in HDF5, views and the post CLI.
constexpr const char* kPorePressure = "pore_pressure";
constexpr const char* kFracturePressure = "fracture_pressure";
constexpr const char* kDisplacementX = "displacement_x";  // per corner slot 3e+m
constexpr const char* kDisplacementY = "displacement_y";
constexpr const char* kVelocityX = "velocity_x";          // per corner slot (for restarts)
constexpr const char* kVelocityY = "velocity_y";
constexpr const char* kStressXX = "stress_xx";            // per triangle, tension positive [Pa]
constexpr const char* kStressYY = "stress_yy";
constexpr const char* kStressXY = "stress_xy";
constexpr const char* kDamage = "damage";                 // per joint, 0..1 (1: broken)
constexpr const char* kBreakTime = "break_time";          // per joint [s], -1 while intact
constexpr const char* kBreakMode = "break_mode";          // per joint: 0 intact, 1 I, 2 II, 3 mixed, 4 pre-existing
constexpr const char* kSlip = "joint_slip";               // 2 per joint (for restarts)
constexpr const char* kJointWork = "joint_work";          // per joint: traction work [J/m]
constexpr const char* kJointShift = "joint_shift";        // 4 per joint, implicit intact joints: release offsets [m]
constexpr const char* kAperture = "aperture";            // per fracture segment, coupled runs [m]
constexpr const char* kFractureFluid = "fracture_fluid";  // per fracture node, coupled runs: fluid held [m^2]
constexpr const char* kBoundaryForce = "boundary_force";  // 2 per mechanical [[boundary]] entry: reaction [N/m]
// Quasi-static mechanics with adaptive damping: mass damping c [1/s], omega_1 estimate [1/s],
// unbalanced-force ratio, kinetic / strain energy, 1 if the next step measures the ratio (5 values; -1 or
// NaN where not measured yet).
constexpr const char* kQuasiStatic = "quasi_static_state";
constexpr const char* kEnergyState = "energy_state";          // mechanics: the energy balance's sums (10)
constexpr const char* kEnergyTriangles = "energy_triangles";  // per triangle, boundary row (, triangle): sums not yet reduced
constexpr const char* kEnergyJoints = "energy_joints";        // 2 per joint: sums not yet reduced
}  // namespace hfdem::schema
