// Results reader, field table and point sampler (uniform grid over triangle bounding boxes).
#include "results.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "h5file.hpp"
#include "schema.hpp"

namespace hfdem::post {

const std::vector<FieldInfo>& known_fields() {
  using namespace schema;
  static const std::vector<FieldInfo> k = {
      {kPorePressure, Location::PoreNode, "Pa"},     {kFracturePressure, Location::FractureNode, "Pa"},
      {kApertureField, Location::FractureSegment, "m"}, {kFractureFluid, Location::FractureNode, "m^2"},
      {kDisplacementX, Location::Corner, "m"},       {kDisplacementY, Location::Corner, "m"},
      {kVelocityX, Location::Corner, "m/s"},         {kVelocityY, Location::Corner, "m/s"},
      {kStressXX, Location::Triangle, "Pa"},         {kStressYY, Location::Triangle, "Pa"},
      {kStressXY, Location::Triangle, "Pa"},         {kDamage, Location::Joint, "-"},
      {kBreakTime, Location::Joint, "s"},            {kBreakMode, Location::Joint, "-"},
      {kSlip, Location::JointPair, "m"},             {kJointWork, Location::Joint, "J/m"},
      {kBoundaryForce, Location::BoundaryEntry, "N/m"},
      {kJointShift, Location::JointQuad, "m"},       {kQuasiStatic, Location::RunState, "-"},
  };
  return k;
}

const FieldInfo* find_field(const std::string& name) {
  for (const FieldInfo& f : known_fields())
    if (name == f.name) return &f;
  return nullptr;
}

std::size_t field_length(const Model& m, Location loc) {
  switch (loc) {
    case Location::PoreNode: return static_cast<std::size_t>(m.n_pore());
    case Location::FractureNode: return static_cast<std::size_t>(m.n_fnodes());
    case Location::FractureSegment: return static_cast<std::size_t>(m.n_fsegs());
    case Location::Corner: return 3 * static_cast<std::size_t>(m.n_triangles());
    case Location::Triangle: return static_cast<std::size_t>(m.n_triangles());
    case Location::Joint: return static_cast<std::size_t>(m.n_joints());
    case Location::JointPair: return 2 * static_cast<std::size_t>(m.n_joints());
    case Location::BoundaryEntry: return 2 * static_cast<std::size_t>(m.n_mech_bc());
    case Location::JointQuad: return 4 * static_cast<std::size_t>(m.n_joints());
    case Location::RunState: return 5;
  }
  return 0;
}

bool sampleable(Location loc) {
  return loc != Location::JointPair && loc != Location::BoundaryEntry && loc != Location::JointQuad &&
         loc != Location::RunState;
}

const char* location_name(Location loc) {
  switch (loc) {
    case Location::PoreNode: return "per pore node";
    case Location::FractureNode: return "per fracture node";
    case Location::FractureSegment: return "per fracture segment";
    case Location::Corner: return "per triangle corner";
    case Location::Triangle: return "per triangle";
    case Location::Joint: return "per joint";
    case Location::JointPair: return "2 per joint";
    case Location::BoundaryEntry: return "2 per boundary entry";
    case Location::JointQuad: return "4 per joint";
    case Location::RunState: return "5 per output";
  }
  return "";
}

Results open_results(const std::string& path) {
  using namespace schema;
  Results r;
  r.path = path;
  h5::Handle f = h5::open_read(path);
  const hid_t root = f.id();
  check_kind(root, path, kResultsKind, kResultsVersion, "results");
  r.model = read_results_model(root, path);
  h5::Handle s = h5::open_group(root, kSeries, path);
  const long long n = h5::get_int(s.id(), "count", path + ": /series");  // outputs completely written
  for (long long i = 0; i < n; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d", static_cast<int>(i));
    h5::Handle g = h5::open_group(s.id(), name, path + ": /series");
    r.times.push_back(h5::get_double(g.id(), "time", path + ": /series/" + name));
    if (i == 0)
      for (const FieldInfo& fld : known_fields())
        if (h5::exists(g.id(), fld.name)) r.fields.push_back(fld.name);
  }
  if (r.times.empty()) throw Error(path + ": no outputs in /series");
  return r;
}

bool Results::has(const std::string& name) const {
  return std::find(fields.begin(), fields.end(), name) != fields.end();
}

bool Results::mechanics() const { return has(schema::kDisplacementX); }

void Results::require(const std::string& name, bool for_sampling) const {
  auto list = [&](bool only_sampleable) {
    std::string have;
    for (const auto& f : fields)
      if (!only_sampleable || sampleable(find_field(f)->location)) have += (have.empty() ? "" : ", ") + f;
    return have.empty() ? std::string("none") : have;
  };
  const FieldInfo* info = find_field(name);
  if (!info) throw Error(path + ": unknown field '" + name + "' (fields in this file: " + list(false) + ")");
  if (!has(name)) throw Error(path + ": field '" + name + "' is not in these results (fields in this file: " + list(false) + ")");
  if (for_sampling && !sampleable(info->location))
    throw Error(path + ": field '" + name + "' (" + location_name(info->location) +
                ") cannot be sampled at a point (sampleable fields in this file: " + list(true) + ")");
}

std::vector<double> Results::field(std::size_t i, const std::string& name) const {
  require(name);
  h5::Handle f = h5::open_read(path);
  char g[64];
  std::snprintf(g, sizeof g, "%s/%06d", schema::kSeries, static_cast<int>(i));
  h5::Handle grp = h5::open_group(f.id(), g, path);
  auto v = h5::read<double>(grp.id(), name, path + ": /" + g);
  const std::size_t want = field_length(model, find_field(name)->location);
  if (v.size() != want)
    throw Error(path + ": /" + std::string(g) + "/" + name + " has " + std::to_string(v.size()) + " values, expected " +
                std::to_string(want) + " (" + location_name(find_field(name)->location) + ")");
  return v;
}

std::size_t Results::index_for(const std::string& arg) const {
  if (arg.empty() || arg == "last") return times.size() - 1;
  char* end = nullptr;
  const double t = std::strtod(arg.c_str(), &end);
  if (!end || *end || !std::isfinite(t)) throw Error("--time: expected a number or 'last' (got \"" + arg + "\")");
  std::size_t best = 0;
  for (std::size_t i = 1; i < times.size(); ++i)
    if (std::fabs(times[i] - t) < std::fabs(times[best] - t)) best = i;
  std::fprintf(stderr, "hfdem-post: --time %s: using output %zu at t = %.6g s\n", arg.c_str(), best, times[best]);
  return best;
}

Sampler::Sampler(const Model& m) : m_(m) {
  const int ne = m.n_triangles();
  double x1 = -1e300, y1 = -1e300;
  x0_ = y0_ = 1e300;
  for (int v = 0; v < m.n_vertices(); ++v) {
    x0_ = std::fmin(x0_, m.vx[v]);
    y0_ = std::fmin(y0_, m.vy[v]);
    x1 = std::fmax(x1, m.vx[v]);
    y1 = std::fmax(y1, m.vy[v]);
  }
  tol_ = 1e-6 * std::hypot(x1 - x0_, y1 - y0_);  // the mesher's snapping tolerance
  const int cells = std::max(1, static_cast<int>(std::sqrt(static_cast<double>(ne))));
  cell_ = std::fmax(x1 - x0_, y1 - y0_) / cells * (1 + 1e-9) + 1e-300;
  nx_ = static_cast<int>((x1 - x0_) / cell_) + 1;
  ny_ = static_cast<int>((y1 - y0_) / cell_) + 1;
  std::vector<std::vector<int>> bins(static_cast<std::size_t>(nx_) * ny_);
  for (int e = 0; e < ne; ++e) {
    double bx0 = 1e300, by0 = 1e300, bx1 = -1e300, by1 = -1e300;
    for (int k = 0; k < 3; ++k) {
      const int v = m.tri_vertex[3 * e + k];
      bx0 = std::fmin(bx0, m.vx[v]);
      by0 = std::fmin(by0, m.vy[v]);
      bx1 = std::fmax(bx1, m.vx[v]);
      by1 = std::fmax(by1, m.vy[v]);
    }
    const int i0 = static_cast<int>((bx0 - x0_) / cell_), i1 = std::min(nx_ - 1, static_cast<int>((bx1 - x0_) / cell_));
    const int j0 = static_cast<int>((by0 - y0_) / cell_), j1 = std::min(ny_ - 1, static_cast<int>((by1 - y0_) / cell_));
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) bins[static_cast<std::size_t>(j) * nx_ + i].push_back(e);
  }
  begin_.push_back(0);
  for (const auto& b : bins) {
    items_.insert(items_.end(), b.begin(), b.end());
    begin_.push_back(static_cast<int>(items_.size()));
  }
  tri_joint_.assign(3 * static_cast<std::size_t>(ne), -1);
  for (int j = 0; j < m.n_joints(); ++j)
    for (int side = 0; side < 2; ++side) tri_joint_[3 * m.joint_tri[2 * j + side] + m.joint_edge[2 * j + side]] = j;
}

int Sampler::locate(double x, double y, double w[3]) const {
  const int i = static_cast<int>(std::floor((x - x0_) / cell_)), j = static_cast<int>(std::floor((y - y0_) / cell_));
  if (i < 0 || j < 0 || i >= nx_ || j >= ny_) return -1;
  const std::size_t b = static_cast<std::size_t>(j) * nx_ + i;
  int best = -1;
  double best_min = -std::numeric_limits<double>::infinity();
  for (int s = begin_[b]; s < begin_[b + 1]; ++s) {
    const int e = items_[s];
    const int* v = &m_.tri_vertex[3 * e];
    const double xa = m_.vx[v[0]], ya = m_.vy[v[0]], xb = m_.vx[v[1]], yb = m_.vy[v[1]], xc = m_.vx[v[2]],
                 yc = m_.vy[v[2]];
    const double det = (xb - xa) * (yc - ya) - (xc - xa) * (yb - ya);
    const double l1 = ((xb - x) * (yc - y) - (xc - x) * (yb - y)) / det;
    const double l2 = ((xc - x) * (ya - y) - (xa - x) * (yc - y)) / det;
    const double l3 = 1 - l1 - l2;
    const double mn = std::fmin(l1, std::fmin(l2, l3));
    if (mn > best_min) {  // the most inside triangle (robust on edges)
      best_min = mn;
      best = e;
      w[0] = l1;
      w[1] = l2;
      w[2] = l3;
    }
  }
  return best_min >= -1e-9 ? best : -1;
}

double Sampler::on_fracture(const std::vector<double>& fv, double x, double y, bool per_segment) const {
  double best = std::numeric_limits<double>::infinity(), value = std::numeric_limits<double>::quiet_NaN();
  for (int g = 0; g < m_.n_fsegs(); ++g) {
    const int c0 = m_.fseg_node[2 * g], c1 = m_.fseg_node[2 * g + 1];
    const int a = m_.fnode_vertex[c0], b = m_.fnode_vertex[c1];
    const double dx = m_.vx[b] - m_.vx[a], dy = m_.vy[b] - m_.vy[a], l2 = dx * dx + dy * dy;
    double t = l2 > 0 ? ((x - m_.vx[a]) * dx + (y - m_.vy[a]) * dy) / l2 : 0;
    t = std::fmax(0.0, std::fmin(1.0, t));
    const double d = std::hypot(m_.vx[a] + t * dx - x, m_.vy[a] + t * dy - y);
    if (d < best) {
      best = d;
      value = per_segment ? fv[g] : (1 - t) * fv[c0] + t * fv[c1];
    }
  }
  return best <= tol_ ? value : std::numeric_limits<double>::quiet_NaN();
}

double Sampler::on_joint(const std::vector<double>& jv, double x, double y) const {
  // Any triangle with an edge within tol of the point has its bounding box within tol of it, so it is
  // binned in one of the cells that the box [x +- tol] x [y +- tol] touches.
  const int i0 = std::max(0, static_cast<int>(std::floor((x - tol_ - x0_) / cell_)));
  const int i1 = std::min(nx_ - 1, static_cast<int>(std::floor((x + tol_ - x0_) / cell_)));
  const int j0 = std::max(0, static_cast<int>(std::floor((y - tol_ - y0_) / cell_)));
  const int j1 = std::min(ny_ - 1, static_cast<int>(std::floor((y + tol_ - y0_) / cell_)));
  double value = std::numeric_limits<double>::quiet_NaN();
  for (int bj = j0; bj <= j1; ++bj)
    for (int bi = i0; bi <= i1; ++bi) {
      const std::size_t b = static_cast<std::size_t>(bj) * nx_ + bi;
      for (int s = begin_[b]; s < begin_[b + 1]; ++s) {
        const int e = items_[s];
        for (int k = 0; k < 3; ++k) {
          const int j = tri_joint_[3 * e + k];
          if (j < 0) continue;
          const int a = m_.tri_vertex[3 * e + k], c = m_.tri_vertex[3 * e + (k + 1) % 3];
          const double dx = m_.vx[c] - m_.vx[a], dy = m_.vy[c] - m_.vy[a], l2 = dx * dx + dy * dy;
          double t = l2 > 0 ? ((x - m_.vx[a]) * dx + (y - m_.vy[a]) * dy) / l2 : 0;
          t = std::fmax(0.0, std::fmin(1.0, t));
          if (std::hypot(m_.vx[a] + t * dx - x, m_.vy[a] + t * dy - y) > tol_) continue;
          if (std::isnan(value) || jv[j] > value) value = jv[j];  // at a vertex: the largest
        }
      }
    }
  return value;
}

double Sampler::at(const std::string& field, const std::vector<double>& v, double x, double y) const {
  const FieldInfo* info = find_field(field);
  if (!info || !sampleable(info->location))
    throw Error("field '" + field + "' cannot be sampled at a point");
  if (v.size() != field_length(m_, info->location))
    throw Error("field '" + field + "': " + std::to_string(v.size()) + " values, expected " +
                std::to_string(field_length(m_, info->location)));
  if (info->location == Location::FractureNode) return on_fracture(v, x, y);
  if (info->location == Location::FractureSegment) return on_fracture(v, x, y, true);
  if (info->location == Location::Joint) return on_joint(v, x, y);
  double w[3];
  const int e = locate(x, y, w);
  if (e < 0) return std::numeric_limits<double>::quiet_NaN();
  if (info->location == Location::Triangle) return v[e];
  double s = 0;
  for (int k = 0; k < 3; ++k) {
    const std::size_t slot = 3 * static_cast<std::size_t>(e) + k;
    s += w[k] * (info->location == Location::Corner ? v[slot] : v[m_.tri_pore[slot]]);
  }
  return s;
}

}  // namespace hfdem::post
