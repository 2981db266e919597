// Fracture sets: DFN CSV files (the layout of the Flemisch benchmarks and PorePy) and seeded random DFNs.
#include "dfn.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "error.hpp"

namespace hfdem::mesher {

namespace {
std::string trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

/// Cells of one line: split on commas, else semicolons, else whitespace.
std::vector<std::string> cells(const std::string& line) {
  std::vector<std::string> out;
  const char sep = line.find(',') != std::string::npos ? ',' : (line.find(';') != std::string::npos ? ';' : 0);
  if (sep) {
    std::size_t start = 0;
    while (true) {
      const std::size_t k = line.find(sep, start);
      out.push_back(trim(line.substr(start, k == std::string::npos ? std::string::npos : k - start)));
      if (k == std::string::npos) break;
      start = k + 1;
    }
  } else {
    std::istringstream in(line);
    std::string w;
    while (in >> w) out.push_back(w);
  }
  return out;
}

bool to_number(const std::string& s, double& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end && *end == 0 && std::isfinite(v);
}

std::string canonical_column(const std::string& name) {
  const std::string n = lower(name);
  if (n == "start_x") return "x0";
  if (n == "start_y") return "y0";
  if (n == "end_x") return "x1";
  if (n == "end_y") return "y1";
  if (n == "fid") return "id";
  return n;
}
}  // namespace

const std::vector<std::string>& dfn_property_columns() {
  static const std::vector<std::string> cols = {"flow", "aperture", "permeability", "normal_permeability",
                                                "exchange_coefficient", "friction_angle", "intersection"};
  return cols;
}

std::vector<DfnRow> read_dfn_csv(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw Error(path + ": cannot open DFN file (no such file)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open DFN file");
  std::vector<std::string> cols;  // canonical names, one per column
  std::vector<DfnRow> rows;
  std::string line;
  int lineno = 0;
  auto fail = [&](const std::string& msg) -> void { throw Error(path + ":" + std::to_string(lineno) + ": " + msg); };
  while (std::getline(in, line)) {
    ++lineno;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    const std::vector<std::string> c = cells(t);
    double v;
    if (cols.empty()) {
      if (!to_number(c[0], v)) {  // a header
        const auto& props = dfn_property_columns();
        for (const std::string& name : c) {
          const std::string k = canonical_column(name);
          const bool known = k == "x0" || k == "y0" || k == "x1" || k == "y1" || k == "id" ||
                             std::find(props.begin(), props.end(), k) != props.end();
          if (!known) {
            std::string list = "x0, y0, x1, y1 (or START_X, START_Y, END_X, END_Y), FID";
            for (const std::string& p : props) list += ", " + p;
            fail("unknown column '" + name + "' (columns: " + list + ")");
          }
          if (std::find(cols.begin(), cols.end(), k) != cols.end()) fail("column '" + name + "' appears twice");
          cols.push_back(k);
        }
        for (const char* need : {"x0", "y0", "x1", "y1"})
          if (std::find(cols.begin(), cols.end(), need) == cols.end())
            fail(std::string("the header has no column ") + need);
        continue;
      }
      if (c.size() == 4) cols = {"x0", "y0", "x1", "y1"};
      else if (c.size() == 5) cols = {"id", "x0", "y0", "x1", "y1"};
      else
        fail("expected 4 columns x0,y0,x1,y1 (or 5: FID,x0,y0,x1,y1) or a header naming them, got " +
             std::to_string(c.size()));
    }
    if (c.size() != cols.size())
      fail("expected " + std::to_string(cols.size()) + " columns, got " + std::to_string(c.size()));
    DfnRow r;
    r.line = lineno;
    for (std::size_t k = 0; k < c.size(); ++k) {
      const std::string& name = cols[k];
      if (name == "x0" || name == "y0" || name == "x1" || name == "y1") {
        if (!to_number(c[k], v)) fail("column " + name + ": expected a finite number (got \"" + c[k] + "\")");
        (name == "x0" ? r.from.x : name == "y0" ? r.from.y : name == "x1" ? r.to.x : r.to.y) = v;
      } else if (name != "id" && !c[k].empty()) {
        r.props.emplace_back(name, c[k]);
      }
    }
    rows.push_back(std::move(r));
  }
  if (in.bad()) throw Error(path + ": read error");
  return rows;
}

namespace {
/// Uniform in (0, 1) from the 53 high bits: the same on every platform.
struct Uniform {
  std::mt19937_64 g;
  explicit Uniform(std::uint64_t seed) : g(seed) {}
  double operator()() { return (static_cast<double>(g() >> 11) + 0.5) * 0x1.0p-53; }
};

double normal(Uniform& u) {  // Box–Muller, one of the pair
  const double r = std::sqrt(-2 * std::log(u())), a = 2 * M_PI * u();
  return r * std::cos(a);
}

/// Von Mises angle about 0 with concentration k (Best & Fisher 1979).
double von_mises(Uniform& u, double k) {
  if (k < 1e-8) return M_PI * (2 * u() - 1);
  const double a = 1 + std::sqrt(1 + 4 * k * k), b = (a - std::sqrt(2 * a)) / (2 * k), r = (1 + b * b) / (2 * b);
  while (true) {
    const double z = std::cos(M_PI * u()), f = (1 + r * z) / (r + z), c = k * (r - f);
    const double u2 = u(), u3 = u();
    if (c * (2 - c) - u2 > 0 || std::log(c / u2) + 1 - c >= 0)
      return (u3 < 0.5 ? -1 : 1) * std::acos(std::fmax(-1.0, std::fmin(1.0, f)));
  }
}

double sample_length(Uniform& u, const RandomDfn& r, const std::string& where) {
  switch (r.length) {
    case RandomDfn::Length::Fixed:
      return r.length_value;
    case RandomDfn::Length::PowerLaw: {  // inverse CDF of n(l) ∝ l^-a on [min, max]
      const double a = r.length_exponent, x = u();
      if (std::fabs(a - 1) < 1e-12) return r.length_min * std::pow(r.length_max / r.length_min, x);
      const double lo = std::pow(r.length_min, 1 - a), hi = std::pow(r.length_max, 1 - a);
      return std::pow(lo + x * (hi - lo), 1 / (1 - a));
    }
    case RandomDfn::Length::LogNormal: {
      const double s2 = std::log1p((r.length_std / r.length_mean) * (r.length_std / r.length_mean));
      const double mu = std::log(r.length_mean) - s2 / 2, s = std::sqrt(s2);
      for (int tries = 0; tries < 10000; ++tries) {
        const double l = std::exp(mu + s * normal(u));
        if (l >= r.length_min && (r.length_max <= 0 || l <= r.length_max)) return l;
      }
      throw Error(where + ": length_min/length_max reject nearly every log-normal length (mean " +
                  std::to_string(r.length_mean) + ", std " + std::to_string(r.length_std) + ")");
    }
  }
  return 0;
}
}  // namespace

std::vector<std::pair<Point, Point>> generate_dfn(const RandomDfn& r, const std::string& where) {
  Uniform u(r.seed);
  const double w = r.region[2] - r.region[0], h = r.region[3] - r.region[1];
  const double target = r.p21 > 0 ? r.p21 * w * h : 0;
  const double theta0 = r.orientation * M_PI / 180;
  std::vector<std::pair<Point, Point>> out;
  double total = 0;
  while (r.count >= 0 ? static_cast<long>(out.size()) < r.count : total < target) {
    if (static_cast<long>(out.size()) >= kMaxRandomFractures)
      throw Error(where + ": more than " + std::to_string(kMaxRandomFractures) +
                  " fractures (lower p21 or raise the lengths)");
    const double cx = r.region[0] + w * u(), cy = r.region[1] + h * u();
    const double l = sample_length(u, r, where);
    const double th = theta0 + 0.5 * von_mises(u, r.kappa);  // axial: the doubled angle is von Mises
    const double dx = 0.5 * l * std::cos(th), dy = 0.5 * l * std::sin(th);
    out.push_back({{cx - dx, cy - dy}, {cx + dx, cy + dy}});
    total += l;
  }
  return out;
}

void write_dfn_csv(const std::string& path, const std::vector<std::pair<Point, Point>>& segs,
                   const std::string& comment) {
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "w");
  if (!f) throw Error(path + ": cannot write DFN file");
  bool ok = std::fprintf(f, "# %s\nx0,y0,x1,y1\n", comment.c_str()) > 0;
  for (const auto& [a, b] : segs) ok = ok && std::fprintf(f, "%.17g,%.17g,%.17g,%.17g\n", a.x, a.y, b.x, b.y) > 0;
  ok = (std::fclose(f) == 0) && ok;
  if (!ok || std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw Error(path + ": cannot write DFN file");
  }
}

}  // namespace hfdem::mesher
