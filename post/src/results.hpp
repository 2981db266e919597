// Reading hfdem results files: the model copy, output times and fields, and sampling fields at points.
#pragma once
#include <string>
#include <vector>

#include "model.hpp"

namespace hfdem::post {

/// Where the values of a field live (docs/formats.md, "Results file").
enum class Location {
  PoreNode,       // one per pore node
  FractureNode,   // one per fracture node
  FractureSegment,  // one per fracture segment
  Corner,         // one per triangle corner slot 3e+m
  Triangle,       // one per triangle
  Joint,          // one per joint
  JointPair,      // two per joint
  BoundaryEntry,  // two (x, y) per mechanical [[boundary]] entry index
  JointQuad,      // four per joint
  RunState,       // five values for the whole run (quasi_static_state)
};

/// Hydraulic aperture per fracture segment [m] (coupled fracture flow + mechanics runs). Named here until
/// model/src/schema.hpp carries it; the name is SPEC §2's.
inline constexpr const char* kApertureField = "aperture";

/// A results field hfdem-post knows: its schema name, location and unit.
struct FieldInfo {
  const char* name;
  Location location;
  const char* unit;
};

/// Every field of the results schema, in schema order.
const std::vector<FieldInfo>& known_fields();
/// The known field called `name`, or nullptr.
const FieldInfo* find_field(const std::string& name);
/// Number of values a field at `loc` has for model `m`.
std::size_t field_length(const Model& m, Location loc);
/// Whether line/probe can evaluate a field at `loc` at a point (one value per entity).
bool sampleable(Location loc);
/// "pore node", "triangle corner", ... for messages.
const char* location_name(Location loc);

struct Results {
  std::string path;
  Model model;
  std::vector<double> times;
  std::vector<std::string> fields;  // present in the outputs, in schema order
  /// Field values of output `i`, of length field_length(model, its location); throws via require().
  std::vector<double> field(std::size_t i, const std::string& name) const;
  bool has(const std::string& name) const;
  /// Whether the outputs hold the mechanics fields (displacement_x present).
  bool mechanics() const;
  /// Throws one line naming `name` and listing the fields present, unless `name` is present (and, with
  /// `for_sampling`, can be sampled at a point).
  void require(const std::string& name, bool for_sampling = false) const;
  /// Output index for "--time T" (nearest; says which on stderr) or "last".
  std::size_t index_for(const std::string& time_arg) const;
};

/// Opens and checks a results file (kind, schema version, model, series).
Results open_results(const std::string& path);

/// Values of a field at points, by the field's location:
/// - pore nodes: linear over the containing triangle, through its own corner pore nodes;
/// - corner slots (displacement_*, velocity_*): linear over the containing triangle, from its own corners;
/// - triangles (stress_*): the containing triangle's value;
/// - fracture nodes (fracture_pressure): linear along a fracture segment passing within the geometric
///   tolerance of the point;
/// - fracture segments (aperture): the value of the segment nearest the point, within the tolerance;
/// - joints (damage, break_time, break_mode, joint_work): the joint whose edge passes within the
///   tolerance (the largest value where several do, at a vertex).
/// NaN where the field is not defined (outside the mesh, off fractures or joints).
class Sampler {
 public:
  /// `m` must outlive the sampler.
  explicit Sampler(const Model& m);
  /// Throws for a field that is unknown or not sampleable at a point.
  double at(const std::string& field, const std::vector<double>& values, double x, double y) const;
  /// Triangle containing (x, y) and its barycentric weights; -1 if none.
  int locate(double x, double y, double w[3]) const;
  /// Geometric tolerance [m]: 1e-6 of the domain diagonal (the mesher's snapping tolerance).
  double tolerance() const { return tol_; }

 private:
  /// Along the nearest fracture segment within the tolerance: interpolated node values, or the segment's
  /// own value with `per_segment`.
  double on_fracture(const std::vector<double>& values, double x, double y, bool per_segment = false) const;
  double on_joint(const std::vector<double>& joint_values, double x, double y) const;
  const Model& m_;
  double x0_, y0_, cell_, tol_;
  int nx_, ny_;
  std::vector<int> begin_, items_;
  std::vector<int> tri_joint_;  // joint of local edge m of triangle e at 3e+m, -1 on the boundary
};

}  // namespace hfdem::post
