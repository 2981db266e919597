// Scene reader: TOML -> Scene, with every key checked by name, type and range (SPEC §3, docs/scene.md).
#include "scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "dfn.hpp"
#include "error.hpp"

namespace hfdem::mesher {

double Scene::extent() const {
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (const Point& p : domain) {
    x0 = std::fmin(x0, p.x);
    y0 = std::fmin(y0, p.y);
    x1 = std::fmax(x1, p.x);
    y1 = std::fmax(y1, p.y);
  }
  return std::hypot(x1 - x0, y1 - y0);
}

namespace {
/// A TOML number as a double. An integer beyond 2^53 has no exact double (value<double>() would be
/// empty): it takes the nearest.
double as_double(const toml::node& n) {
  return n.is_integer() ? static_cast<double>(n.as_integer()->get()) : n.as_floating_point()->get();
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> d(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) d[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t prev = d[0];
    d[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cur = d[j];
      d[j] = std::min({d[j] + 1, d[j - 1] + 1, prev + (a[i - 1] == b[j - 1] ? 0 : 1)});
      prev = cur;
    }
  }
  return d[b.size()];
}

std::string fmt(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

/// Reads one table: every accessed key is recorded, the rest are reported as unknown.
class Table {
 public:
  Table(const toml::table* t, std::string path, const std::string& file) : t_(t), path_(std::move(path)), file_(file) {}

  [[noreturn]] void fail(const std::string& key, const std::string& msg) const {
    throw Error(file_ + ": " + name(key) + ": " + msg);
  }
  std::string name(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  bool has(const std::string& key) {
    known_.insert(key);
    return t_ && t_->contains(key);
  }
  const toml::node* node(const std::string& key) {
    known_.insert(key);
    return t_ ? t_->get(key) : nullptr;
  }

  double number(const std::string& key, double def) {
    const toml::node* n = node(key);
    if (!n) return def;
    if (!n->is_number()) fail(key, "expected a number");
    const double v = as_double(*n);
    if (!std::isfinite(v)) fail(key, "must be finite (got " + fmt(v) + ")");
    return v;
  }
  double positive(const std::string& key, double def) {
    const double v = number(key, def);
    if (has(key) && !(v > 0)) fail(key, "must be > 0 (got " + fmt(v) + ")");
    return v;
  }
  double non_negative(const std::string& key, double def) {
    const double v = number(key, def);
    if (has(key) && v < 0) fail(key, "must be >= 0 (got " + fmt(v) + ")");
    return v;
  }
  double in_range(const std::string& key, double def, double lo, double hi, bool open_lo, bool open_hi) {
    const double v = number(key, def);
    const bool ok = (open_lo ? v > lo : v >= lo) && (open_hi ? v < hi : v <= hi);
    if (has(key) && !ok)
      fail(key, std::string("must be in ") + (open_lo ? "(" : "[") + fmt(lo) + ", " + fmt(hi) +
                    (open_hi ? ")" : "]") + " (got " + fmt(v) + ")");
    return v;
  }
  bool boolean(const std::string& key, bool def) {
    const toml::node* n = node(key);
    if (!n) return def;
    if (!n->is_boolean()) fail(key, "expected true or false");
    return n->value<bool>().value();
  }
  std::string string(const std::string& key, const std::string& def) {
    const toml::node* n = node(key);
    if (!n) return def;
    if (!n->is_string()) fail(key, "expected a string");
    return n->value<std::string>().value();
  }
  std::vector<double> numbers(const std::string& key, std::size_t count) {
    const toml::node* n = node(key);
    if (!n) fail(key, "is required");
    const toml::array* a = n->as_array();
    if (!a || (count && a->size() != count))
      fail(key, "expected an array of " + std::to_string(count) + " numbers");
    std::vector<double> v;
    for (const toml::node& e : *a) {
      if (!e.is_number()) fail(key, "expected an array of numbers");
      const double x = as_double(e);
      if (!std::isfinite(x)) fail(key, "must be finite");
      v.push_back(x);
    }
    return v;
  }
  Point point(const std::string& key) {
    const auto v = numbers(key, 2);
    return {v[0], v[1]};
  }
  /// Reports the first key not read, with the nearest known key suggested.
  void finish() const {
    if (!t_) return;
    for (const auto& [k, v] : *t_) {
      const std::string key(k.str());
      if (known_.count(key)) continue;
      std::string best;
      std::size_t bd = std::numeric_limits<std::size_t>::max();
      for (const std::string& c : known_) {
        const std::size_t d = edit_distance(key, c);
        if (d < bd) {
          bd = d;
          best = c;
        }
      }
      std::string msg = "unknown key";
      if (!best.empty() && bd <= std::max<std::size_t>(2, key.size() / 3)) msg += " (did you mean '" + best + "'?)";
      throw Error(file_ + ": " + name(key) + ": " + msg);
    }
  }

 private:
  const toml::table* t_;
  std::string path_;
  const std::string& file_;
  std::set<std::string> known_;
};

const toml::table* sub_table(Table& root, const std::string& key) {
  const toml::node* n = root.node(key);
  if (!n) return nullptr;
  if (!n->is_table()) root.fail(key, "expected a table [" + key + "]");
  return n->as_table();
}

std::vector<const toml::table*> table_array(Table& root, const std::string& key) {
  std::vector<const toml::table*> out;
  const toml::node* n = root.node(key);
  if (!n) return out;
  const toml::array* a = n->as_array();
  if (!a) root.fail(key, "expected an array of tables [[" + key + "]]");
  for (const toml::node& e : *a) {
    if (!e.is_table()) root.fail(key, "expected an array of tables [[" + key + "]]");
    out.push_back(e.as_table());
  }
  return out;
}

double signed_area(const std::vector<Point>& p) {
  double a = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Point& u = p[i];
    const Point& v = p[(i + 1) % p.size()];
    a += u.x * v.y - v.x * u.y;
  }
  return 0.5 * a;
}

/// True when segments ab and cd share a point (crossing or touching).
bool segments_meet(Point a, Point b, Point c, Point d) {
  auto orient = [](Point p, Point q, Point r) { return (q.x - p.x) * (r.y - p.y) - (q.y - p.y) * (r.x - p.x); };
  auto on = [](Point p, Point q, Point r) {  // r on segment pq, given collinear
    return std::fmin(p.x, q.x) <= r.x && r.x <= std::fmax(p.x, q.x) && std::fmin(p.y, q.y) <= r.y &&
           r.y <= std::fmax(p.y, q.y);
  };
  const double d1 = orient(a, b, c), d2 = orient(a, b, d), d3 = orient(c, d, a), d4 = orient(c, d, b);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return true;
  return (d1 == 0 && on(a, b, c)) || (d2 == 0 && on(a, b, d)) || (d3 == 0 && on(c, d, a)) || (d4 == 0 && on(c, d, b));
}

void read_domain(Table& root, Scene& s) {
  Table d(sub_table(root, "domain"), "domain", s.file);
  if (!root.has("domain")) root.fail("domain", "is required");
  const bool rect = d.has("rectangle"), poly = d.has("polygon");
  if (rect == poly) d.fail("rectangle", "give exactly one of domain.rectangle or domain.polygon");
  if (rect) {
    const auto r = d.numbers("rectangle", 4);
    if (!(r[2] > r[0]) || !(r[3] > r[1]))
      d.fail("rectangle", "must be [x0, y0, x1, y1] with x1 > x0 and y1 > y0 (got [" + fmt(r[0]) + ", " +
                              fmt(r[1]) + ", " + fmt(r[2]) + ", " + fmt(r[3]) + "])");
    s.domain = {{r[0], r[1]}, {r[2], r[1]}, {r[2], r[3]}, {r[0], r[3]}};
    s.is_rectangle = true;
  } else {
    const toml::array* a = d.node("polygon")->as_array();
    if (!a || a->size() < 3) d.fail("polygon", "expected at least 3 points [[x, y], ...]");
    for (std::size_t i = 0; i < a->size(); ++i) {
      const toml::array* p = (*a)[i].as_array();
      if (!p || p->size() != 2 || !(*p)[0].is_number() || !(*p)[1].is_number())
        d.fail("polygon", "point " + std::to_string(i) + " must be [x, y]");
      s.domain.push_back({as_double((*p)[0]), as_double((*p)[1])});
      if (!std::isfinite(s.domain.back().x) || !std::isfinite(s.domain.back().y))
        d.fail("polygon", "point " + std::to_string(i) + " must be finite");
    }
    const std::size_t n = s.domain.size();
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j) {
        if (j == i + 1 || (i == 0 && j == n - 1)) continue;
        if (segments_meet(s.domain[i], s.domain[(i + 1) % n], s.domain[j], s.domain[(j + 1) % n]))
          d.fail("polygon", "intersects itself (edges " + std::to_string(i) + " and " + std::to_string(j) + " cross or touch)");
      }
    const double area = signed_area(s.domain);
    if (std::fabs(area) <= 0) d.fail("polygon", "has zero area");
    if (area < 0) std::reverse(s.domain.begin(), s.domain.end());
  }
  d.finish();
}

/// The [[fracture]] keys besides from/to (also a [[fracture_set]]'s defaults and a DFN file's columns).
void read_fracture_properties(Table& t, FractureSpec& f, const Params& p) {
  const std::string flow = t.string("flow", f.flow == FractureFlow::Impervious ? "impervious" : "conductive");
  if (flow == "impervious") f.flow = FractureFlow::Impervious;
  else if (flow == "conductive") f.flow = FractureFlow::Conductive;
  else t.fail("flow", "must be \"impervious\" or \"conductive\" (got \"" + flow + "\")");
  f.aperture = t.positive("aperture", f.aperture);
  f.permeability = t.positive("permeability", f.permeability);
  f.normal_permeability = t.positive("normal_permeability", f.normal_permeability);
  f.exchange_coefficient = t.non_negative("exchange_coefficient", f.exchange_coefficient);
  f.friction_angle = t.in_range("friction_angle", f.friction_angle < 0 ? p.friction_angle : f.friction_angle, 0, 90,
                                false, true);
  if (f.normal_permeability > 0 && f.exchange_coefficient >= 0)
    t.fail(t.has("exchange_coefficient") ? "exchange_coefficient" : "normal_permeability",
           "give normal_permeability or exchange_coefficient, not both");
  const std::string rule = t.string("intersection", f.open_crossing ? "open" : "harmonic");
  if (rule == "open") f.open_crossing = true;
  else if (rule == "harmonic") f.open_crossing = false;
  else t.fail("intersection", "must be \"harmonic\" or \"open\" (got \"" + rule + "\")");
}

RandomDfn read_random_dfn(Table& t, const Scene& s) {
  RandomDfn r;
  const double seed = t.non_negative("seed", 1);
  if (seed != std::floor(seed) || seed >= 9.2e18) t.fail("seed", "must be a whole number in [0, 2^63)");
  r.seed = static_cast<std::uint64_t>(seed);
  const bool hc = t.has("count"), hp = t.has("p21");
  if (hc == hp) t.fail("count", "give exactly one of count (fractures) or p21 (total length per area, 1/m)");
  if (hc) {
    const double c = t.positive("count", 0);
    if (c != std::floor(c) || c > kMaxRandomFractures)
      t.fail("count", "must be a whole number in [1, " + std::to_string(kMaxRandomFractures) + "]");
    r.count = static_cast<long>(c);
  } else {
    r.p21 = t.positive("p21", 0);
  }
  const std::string dist = t.string("length_distribution", "fixed");
  auto need = [&](const char* key) {
    if (!t.has(key)) t.fail(key, "is required with length_distribution = \"" + dist + "\"");
    return t.positive(key, 0);
  };
  if (dist == "fixed") {
    r.length = RandomDfn::Length::Fixed;
    r.length_value = need("length");
  } else if (dist == "power-law") {
    r.length = RandomDfn::Length::PowerLaw;
    r.length_min = need("length_min");
    r.length_max = need("length_max");
    r.length_exponent = t.positive("length_exponent", r.length_exponent);
  } else if (dist == "log-normal") {
    r.length = RandomDfn::Length::LogNormal;
    r.length_mean = need("length_mean");
    r.length_std = need("length_std");
    r.length_min = t.non_negative("length_min", 0);
    r.length_max = t.positive("length_max", 0);
  } else {
    t.fail("length_distribution", "must be \"fixed\", \"power-law\" or \"log-normal\" (got \"" + dist + "\")");
  }
  if (r.length_max > 0 && !(r.length_max > r.length_min)) t.fail("length_max", "must be > length_min");
  r.orientation = t.number("orientation", 0);
  r.kappa = t.in_range("orientation_kappa", 0, 0, 1e6, false, false);
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (const Point& q : s.domain) {
    x0 = std::fmin(x0, q.x), y0 = std::fmin(y0, q.y), x1 = std::fmax(x1, q.x), y1 = std::fmax(y1, q.y);
  }
  r.region = {x0, y0, x1, y1};
  if (t.has("region")) {
    const auto g = t.numbers("region", 4);
    if (!(g[2] > g[0] && g[3] > g[1])) t.fail("region", "must be [x0, y0, x1, y1] with x1 > x0 and y1 > y0");
    r.region = {g[0], g[1], g[2], g[3]};
  }
  if (r.p21 > 0 && r.length == RandomDfn::Length::Fixed) {
    const double n = r.p21 * (r.region[2] - r.region[0]) * (r.region[3] - r.region[1]) / r.length_value;
    if (n > kMaxRandomFractures)
      t.fail("p21", "makes about " + fmt(n) + " fractures, above " + std::to_string(kMaxRandomFractures));
  }
  t.finish();
  return r;
}

/// [[fracture_set]] i: its fractures appended to s.fractures, the set's keys as their defaults.
void read_fracture_set(const toml::table* tbl, int i, Scene& s) {
  const std::string name = "fracture_set[" + std::to_string(i) + "]";
  Table t(tbl, name, s.file);
  FractureSpec def;
  read_fracture_properties(t, def, s.params);
  const bool hf = t.has("file"), hr = t.has("random");
  if (hf == hr) t.fail("file", "give exactly one of file = \"dfn.csv\" or random = {...}");
  const std::string rel = t.string("file", "");
  const toml::node* rn = t.node("random");
  t.finish();  // the set's own keys before its rows
  FractureSet set;
  set.first = s.fractures.size();
  if (hf) {
    if (rel.empty()) t.fail("file", "is empty");
    std::filesystem::path path(rel);
    if (path.is_relative()) path = std::filesystem::path(s.file).parent_path() / path;
    set.source = path.string();
    const std::vector<DfnRow> rows = read_dfn_csv(set.source);
    if (rows.empty()) t.fail("file", set.source + " holds no fracture");
    toml::table base = *tbl;
    base.erase("file");
    std::ostringstream kept;
    kept.precision(17);
    kept << "\n# hfdem-mesh " << name << ": " << rows.size() << " fractures from " << set.source;
    for (const DfnRow& r : rows) {
      toml::table row = base;
      kept << "\n#   " << r.line << ": " << r.from.x << "," << r.from.y << "," << r.to.x << "," << r.to.y;
      for (const auto& [k, v] : r.props) {
        double x;
        char* end = nullptr;
        x = std::strtod(v.c_str(), &end);
        if (k != "flow" && k != "intersection" && end && *end == 0) row.insert_or_assign(k, x);
        else row.insert_or_assign(k, v);
        kept << "," << k << "=" << v;
      }
      const std::string at = set.source + ":" + std::to_string(r.line);
      Table rt(&row, "", at);
      FractureSpec f = def;
      f.from = r.from;
      f.to = r.to;
      if (std::hypot(f.to.x - f.from.x, f.to.y - f.from.y) <= 1e-12 * s.extent())
        throw Error(at + ": zero-length fracture (x0,y0 == x1,y1)");
      read_fracture_properties(rt, f, s.params);
      s.fractures.push_back(f);
    }
    s.text += kept.str();  // the model keeps the network it was meshed from
  } else {
    if (!rn->is_table()) t.fail("random", "expected a table: random = { seed = 1, count = 20, length = 0.1 }");
    Table rt(rn->as_table(), name + ".random", s.file);
    const RandomDfn r = read_random_dfn(rt, s);
    set.random = true;
    set.segments = generate_dfn(r, s.file + ": " + name + ".random");
    for (const auto& [a, b] : set.segments) {
      FractureSpec f = def;
      f.from = a;
      f.to = b;
      s.fractures.push_back(f);
    }
  }
  set.count = s.fractures.size() - set.first;
  s.fracture_sets.push_back(std::move(set));
}

}  // namespace

namespace {
/// Sets KEY (dotted; `name[i]` picks entry i of an array of tables) to VALUE, a TOML value or else a bare
/// string, creating tables on the way.
void apply_override(toml::table& root, const std::string& key, const std::string& value, const std::string& file) {
  const std::string where = file + ": --set " + key;
  toml::table* t = &root;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = key.find('.', start);
    std::string part = key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    long index = -1;
    const std::size_t br = part.find('[');
    if (br != std::string::npos) {
      char* end = nullptr;
      index = std::strtol(part.c_str() + br + 1, &end, 10);
      if (part.back() != ']' || !end || *end != ']' || index < 0) throw Error(where + ": expected NAME[INDEX] in \"" + part + "\"");
      part = part.substr(0, br);
    }
    if (part.empty()) throw Error(where + ": empty key");
    if (dot == std::string::npos) {
      if (index >= 0) throw Error(where + ": the last part must be a key, not an entry");
      toml::table parsed;
      try {
        parsed = toml::parse("v = " + value);
      } catch (const toml::parse_error&) {
        parsed.insert("v", value);  // a bare word: a string
      }
      t->insert_or_assign(part, *parsed.get("v"));
      return;
    }
    if (index >= 0) {
      toml::array* a = t->get_as<toml::array>(part);
      if (!a || static_cast<std::size_t>(index) >= a->size() || !a->get(static_cast<std::size_t>(index))->is_table())
        throw Error(where + ": the scene has " + std::to_string(a ? a->size() : 0) + " [[" + part + "]] entries");
      t = a->get(static_cast<std::size_t>(index))->as_table();
    } else {
      if (!t->contains(part)) t->insert(part, toml::table{});
      t = t->get_as<toml::table>(part);
      if (!t) throw Error(where + ": " + part + " is not a table");
    }
    start = dot + 1;
  }
}
}  // namespace

Scene parse_scene(const std::string& text, const std::string& file, const Overrides& set) {
  Scene s;
  s.file = file;
  s.text = text;
  toml::table tbl;
  try {
    tbl = toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw Error(file + ":" + std::to_string(b.line) + ":" + std::to_string(b.column) + ": " +
                std::string(e.description()));
  }
  for (const auto& [k, v] : set) {
    apply_override(tbl, k, v, file);
    s.text += "\n# hfdem-mesh --set " + k + "=" + v;  // the model keeps what was run
  }
  Table root(&tbl, "", file);
  s.title = root.string("title", "");
  read_domain(root, s);
  Params& p = s.params;

  {
    Table t(sub_table(root, "mesh"), "mesh", file);
    if (!root.has("mesh") || !t.has("size")) t.fail("size", "is required");
    s.mesh_size = t.positive("size", 0);
    s.fracture_size = t.positive("fracture_size", s.mesh_size);
    s.max_triangles = t.positive("max_triangles", s.max_triangles);
    // The default follows mechanics.growth, read below: MeshAdapt for cracks grown anywhere (0 until then)
    const std::string alg = t.string("algorithm", "");
    if (alg.empty()) s.mesh_algorithm = 0;
    else if (alg == "frontal-delaunay") s.mesh_algorithm = 6;
    else if (alg == "delaunay") s.mesh_algorithm = 5;
    else if (alg == "meshadapt") s.mesh_algorithm = 1;
    else t.fail("algorithm", "expected \"frontal-delaunay\", \"delaunay\" or \"meshadapt\" (got \"" + alg + "\")");
    s.mesh_jitter = t.number("jitter", 0.0);
    if (!(s.mesh_jitter >= 0 && s.mesh_jitter <= 0.3)) t.fail("jitter", "must be in [0, 0.3]");
    const auto boxes = table_array(t, "refine");
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      Table r(boxes[i], "mesh.refine[" + std::to_string(i) + "]", file);
      const auto b = r.numbers("box", 4);
      if (!(b[2] > b[0] && b[3] > b[1])) r.fail("box", "must be [x0, y0, x1, y1] with x1 > x0 and y1 > y0");
      if (!r.has("size")) r.fail("size", "is required");
      s.refine.push_back({b[0], b[1], b[2], b[3], r.positive("size", 0)});
      r.finish();
    }
    t.finish();
  }
  {
    Table t(sub_table(root, "physics"), "physics", file);
    p.physics.pore_flow = t.boolean("pore_flow", false);
    p.physics.fracture_flow = t.boolean("fracture_flow", false);
    p.physics.mechanics = t.boolean("mechanics", false);
    p.physics.fracturing = t.boolean("fracturing", false);
    p.physics.gravity = t.boolean("gravity", false);
    t.finish();
    if (p.physics.fracturing && !p.physics.mechanics) t.fail("fracturing", "needs physics.mechanics = true");
  }
  {
    Table t(sub_table(root, "fluid"), "fluid", file);
    p.fluid_density = t.positive("density", p.fluid_density);
    p.viscosity = t.positive("viscosity", p.viscosity);
    p.fluid_bulk_modulus = t.positive("bulk_modulus", p.fluid_bulk_modulus);
    t.finish();
  }
  {
    Table t(sub_table(root, "rock"), "rock", file);
    p.permeability = t.non_negative("permeability", p.permeability);
    p.porosity = t.in_range("porosity", p.porosity, 0, 1, true, false);
    p.biot_coefficient = t.in_range("biot_coefficient", p.biot_coefficient, 0, 1, true, false);
    p.biot_modulus = t.positive("biot_modulus", 0);
    p.rock_density = t.positive("density", p.rock_density);
    p.young_modulus = t.positive("young_modulus", p.young_modulus);
    p.poisson_ratio = t.in_range("poisson_ratio", p.poisson_ratio, -1, 0.5, true, true);
    p.tensile_strength = t.non_negative("tensile_strength", p.tensile_strength);
    p.cohesion = t.non_negative("cohesion", p.cohesion);
    p.friction_angle = t.in_range("friction_angle", p.friction_angle, 0, 90, false, true);
    p.fracture_energy_I = t.positive("fracture_energy_I", p.fracture_energy_I);
    p.fracture_energy_II = t.positive("fracture_energy_II", p.fracture_energy_II);
    p.initial_pore_pressure = t.number("initial_pore_pressure", 0);
    p.permeability_beta = t.non_negative("permeability_beta", 0);
    p.permeability_modulus = t.positive("permeability_modulus", 0);
    if (p.permeability_beta > 0) {
      if (!(p.physics.pore_flow && p.physics.mechanics))
        t.fail("permeability_beta", "stress-dependent permeability (eq 27) needs physics.pore_flow and physics.mechanics");
      if (!(p.permeability_modulus > 0)) t.fail("permeability_modulus", "required with permeability_beta (H of eq 27)");
    }
    t.finish();
  }
  {
    Table t(sub_table(root, "time"), "time", file);
    p.t_end = t.positive("end", p.t_end);
    p.output_interval = t.positive("output_interval", p.t_end / 10);
    p.max_outputs = t.positive("max_outputs", p.max_outputs);
    if (p.max_outputs < 1) t.fail("max_outputs", "must be >= 1");
    p.steady = t.boolean("steady", false);
    p.steady_tolerance = t.positive("steady_tolerance", p.steady_tolerance);
    p.dt_safety = t.in_range("dt_safety", p.dt_safety, 0, 1, true, false);
    const std::string scheme = t.string("fracture_flow", "explicit");
    if (scheme != "explicit" && scheme != "implicit")
      t.fail("fracture_flow", "expected \"explicit\" or \"implicit\" (got \"" + scheme + "\")");
    p.fracture_implicit = scheme == "implicit";
    if (p.fracture_implicit && !(p.physics.fracture_flow && p.physics.mechanics))
      t.fail("fracture_flow", "\"implicit\" is for fracture_flow coupled to mechanics");
    t.finish();
  }
  {
    Table t(sub_table(root, "mechanics"), "mechanics", file);
    p.damping = t.non_negative("damping", -1);
    p.mass_damping = t.non_negative("mass_damping", -1);
    p.mass_scaling = t.positive("mass_scaling", 1);
    if (p.mass_scaling < 1) t.fail("mass_scaling", "must be >= 1 (it scales the inertia up)");
    const std::string regime = t.string("regime", "quasi-static");
    if (regime != "quasi-static" && regime != "dynamic")
      t.fail("regime", "expected \"quasi-static\" or \"dynamic\" (got \"" + regime + "\")");
    p.quasi_static = regime == "quasi-static";
    p.joint_penalty = t.positive("joint_penalty", p.joint_penalty);
    const std::string intact = t.string("intact_joints", "implicit");
    if (intact != "implicit" && intact != "explicit")
      t.fail("intact_joints", "expected \"implicit\" or \"explicit\" (got \"" + intact + "\")");
    p.intact_penalty = t.positive("intact_penalty", p.intact_penalty);
    if (intact == "explicit") {
      if (t.has("intact_penalty")) t.fail("intact_penalty", "is for intact_joints = \"implicit\"");
      p.intact_penalty = 0;
    }
    // "auto" (default): implicit walls where they apply (fracture flow, implicit intact joints)
    const std::string wall = t.string("fluid_wall", "auto");
    if (wall != "explicit" && wall != "implicit" && wall != "auto")
      t.fail("fluid_wall", "expected \"auto\", \"explicit\" or \"implicit\" (got \"" + wall + "\")");
    p.fluid_wall_implicit = wall == "implicit" || (wall == "auto" && p.physics.fracture_flow && p.intact_penalty != 0);
    if (p.fluid_wall_implicit && !p.physics.fracture_flow)
      t.fail("fluid_wall", "\"implicit\" is for fracture_flow coupled to mechanics");
    if (p.fluid_wall_implicit && p.intact_penalty == 0)
      t.fail("fluid_wall", "\"implicit\" needs intact_joints = \"implicit\" (it moves the vertex solve's fans)");
    p.physics.contact = t.boolean("contact", true);
    const std::string growth = t.string("growth", "paths");
    if (growth != "paths" && growth != "anywhere")
      t.fail("growth", "expected \"paths\" or \"anywhere\" (got \"" + growth + "\")");
    s.growth_anywhere = growth == "anywhere";
    if (s.growth_anywhere && !(p.physics.fracture_flow && p.physics.fracturing))
      t.fail("growth", "\"anywhere\" is fluid-driven growth: it needs physics.fracture_flow and physics.fracturing");
    s.growth_aperture = t.positive("growth_aperture", s.growth_aperture);
    // mesh.algorithm's default: the Frontal-Delaunay rows steer a crack grown anywhere 4 deg off sigma_H and
    // 4.3h off its line, MeshAdapt keeps it within 1.2h (cases/hfnf/README.md, docs/accuracy.md hf-nf-90)
    if (s.mesh_algorithm == 0) s.mesh_algorithm = s.growth_anywhere ? 1 : 6;
    if (t.has("growth_aperture") && !s.growth_anywhere) t.fail("growth_aperture", "is for growth = \"anywhere\"");
    t.finish();
    if (root.has("mechanics") && !p.physics.mechanics) root.fail("mechanics", "needs physics.mechanics = true");
  }
  {
    Table t(sub_table(root, "in_situ_stress"), "in_situ_stress", file);
    p.in_situ_x = t.number("x", 0);
    p.in_situ_y = t.number("y", 0);
    p.in_situ_xy = t.number("xy", 0);
    t.finish();
    if (root.has("in_situ_stress") && !p.physics.mechanics)
      root.fail("in_situ_stress", "needs physics.mechanics = true");
  }

  const auto fr = table_array(root, "fracture");
  for (std::size_t i = 0; i < fr.size(); ++i) {
    Table t(fr[i], "fracture[" + std::to_string(i) + "]", file);
    FractureSpec f;
    f.from = t.point("from");
    f.to = t.point("to");
    if (std::hypot(f.to.x - f.from.x, f.to.y - f.from.y) <= 1e-12 * s.extent())
      t.fail("to", "zero-length fracture (from == to)");
    read_fracture_properties(t, f, p);
    t.finish();
    s.fractures.push_back(f);
  }
  const auto fs = table_array(root, "fracture_set");
  for (std::size_t i = 0; i < fs.size(); ++i) read_fracture_set(fs[i], static_cast<int>(i), s);
  const auto fp = table_array(root, "fracture_path");
  for (std::size_t i = 0; i < fp.size(); ++i) {
    Table t(fp[i], "fracture_path[" + std::to_string(i) + "]", file);
    PathSpec f;
    f.from = t.point("from");
    f.to = t.point("to");
    if (std::hypot(f.to.x - f.from.x, f.to.y - f.from.y) <= 1e-12 * s.extent())
      t.fail("to", "zero-length fracture path (from == to)");
    f.tensile_strength = t.non_negative("tensile_strength", -1);
    f.fracture_energy_I = t.positive("fracture_energy_I", -1);
    f.fracture_energy_II = t.positive("fracture_energy_II", -1);
    f.cohesion = t.non_negative("cohesion", -1);
    f.friction_angle = t.in_range("friction_angle", -1, 0, 90, false, true);
    f.aperture = t.positive("aperture", f.aperture);
    t.finish();
    s.paths.push_back(f);
  }
  const auto rz = table_array(root, "rock_zone");
  for (std::size_t i = 0; i < rz.size(); ++i) {
    Table t(rz[i], "rock_zone[" + std::to_string(i) + "]", file);
    RockZoneSpec z;
    if (!t.has("box")) t.fail("box", "is required ([x0, y0, x1, y1])");
    const auto b = t.numbers("box", 4);
    if (!(b[2] > b[0] && b[3] > b[1])) t.fail("box", "must be [x0, y0, x1, y1] with x1 > x0 and y1 > y0");
    z.box = {b[0], b[1], b[2], b[3]};
    z.young_modulus = t.positive("young_modulus", -1);
    z.poisson_ratio = t.has("poisson_ratio") ? t.in_range("poisson_ratio", 0, -1, 0.5, true, true) : -2;
    z.density = t.positive("density", -1);
    z.tensile_strength = t.non_negative("tensile_strength", -1);
    z.cohesion = t.non_negative("cohesion", -1);
    z.friction_angle = t.in_range("friction_angle", -1, 0, 90, false, true);
    z.fracture_energy_I = t.positive("fracture_energy_I", -1);
    z.fracture_energy_II = t.positive("fracture_energy_II", -1);
    z.permeability = t.non_negative("permeability", -1);
    z.porosity = t.has("porosity") ? t.in_range("porosity", 0, 0, 1, true, false) : -1;
    t.finish();
    if (!p.physics.mechanics && !p.physics.pore_flow)
      t.fail("box", "a rock zone sets the solid's or the pores' rock: it needs physics.mechanics or pore_flow");
    s.zones.push_back(z);
  }
  if (s.zones.size() > 126) throw Error(file + ": rock_zone: more than 126 entries");
  const auto bd = table_array(root, "boundary");
  std::set<int> pore_sides;
  for (std::size_t i = 0; i < bd.size(); ++i) {
    Table t(bd[i], "boundary[" + std::to_string(i) + "]", file);
    BoundarySpec b;
    if (!t.has("side") && !t.has("box")) t.fail("side", "is required (or box = [x0, y0, x1, y1])");
    if (t.has("side") && t.has("box")) t.fail("box", "give side or box, not both");
    const std::string side = t.string("side", "");
    b.side = -1;
    if (t.has("box")) {
      const auto bx = t.numbers("box", 4);
      if (!(bx[2] > bx[0] && bx[3] > bx[1])) t.fail("box", "needs x1 > x0 and y1 > y0");
      b.box = {bx[0], bx[1], bx[2], bx[3]};
    } else {
      for (int k = 0; k < kSides; ++k)
        if (side == kSideNames[k]) b.side = k;
      if (b.side < 0) t.fail("side", "must be left, right, bottom or top (got \"" + side + "\")");
    }
    const bool hp = t.has("pore_pressure"), hq = t.has("normal_inflow");
    if (hp && hq) t.fail("normal_inflow", "give pore_pressure or normal_inflow, not both");
    if (hp) {
      b.pore = PoreBc::Pressure;
      b.value = t.number("pore_pressure", 0);
    } else if (hq) {
      b.pore = PoreBc::Inflow;
      b.value = t.number("normal_inflow", 0);
    }
    if (b.pore != PoreBc::None && b.side < 0)
      t.fail(hp ? "pore_pressure" : "normal_inflow", "pore boundary conditions take a side, not a box");
    if (b.pore != PoreBc::None) {
      if (pore_sides.count(b.side)) t.fail("side", "side \"" + side + "\" already has a pore boundary condition");
      pore_sides.insert(b.side);
      p.pore_bc[b.side] = b.pore;
      p.pore_bc_value[b.side] = b.value;
    }
    b.fix_x = t.boolean("fix_x", false);
    b.fix_y = t.boolean("fix_y", false);
    if (t.has("traction")) {
      const auto tr = t.numbers("traction", 2);
      b.traction = {tr[0], tr[1]};
    }
    b.ramp = t.non_negative("ramp", 0);
    if (b.ramp > 0 && !t.has("traction")) t.fail("ramp", "ramps the traction: give traction too");
    if (t.has("velocity")) {
      const auto v = t.numbers("velocity", 2);
      b.velocity = {v[0], v[1]};
      b.has_velocity = true;
      if (b.fix_x || b.fix_y) t.fail("velocity", "prescribes both components; drop fix_x and fix_y");
    }
    if (b.mechanical() && !p.physics.mechanics)
      t.fail(t.has("velocity") ? "velocity" : (t.has("traction") ? "traction" : (b.fix_x ? "fix_x" : "fix_y")),
             "mechanical boundary conditions need physics.mechanics = true");
    t.finish();
    s.boundaries.push_back(b);
  }
  const auto inj = table_array(root, "injection");
  for (std::size_t i = 0; i < inj.size(); ++i) {
    Table t(inj[i], "injection[" + std::to_string(i) + "]", file);
    InjectionSpec q;
    q.at = t.point("at");
    if (!t.has("rate")) t.fail("rate", "is required");
    q.rate = t.number("rate", 0);
    t.finish();
    s.injections.push_back(q);
  }
  root.finish();
  for (std::size_t i = 0; i < s.fractures.size(); ++i)
    if (s.fractures[i].flow == FractureFlow::Conductive && !p.physics.fracture_flow)
      throw Error(file + ": fracture[" + std::to_string(i) +
                  "].flow: \"conductive\" (the default) needs physics.fracture_flow = true; "
                  "set flow = \"impervious\" for a barrier");
  if (!p.physics.pore_flow && !p.physics.fracture_flow && !p.physics.mechanics)
    root.fail("physics", "no effect is switched on (set pore_flow, fracture_flow or mechanics = true)");
  return s;
}

Scene read_scene(const std::string& path, const Overrides& set) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open scene file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_scene(ss.str(), path, set);
}

}  // namespace hfdem::mesher
