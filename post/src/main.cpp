// hfdem-post: results (HDF5) -> CSV (line, probe, loads, fractures, interaction, quasi-static), ParaView
// series (vtk), the XDMF companion (xdmf) and a summary (info).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>

#include "error.hpp"
#include "fractures.hpp"
#include "h5file.hpp"
#include "interaction.hpp"
#include "loads.hpp"
#include "results.hpp"
#include "schema.hpp"
#include "vtk_series.hpp"
#include "xdmf.hpp"

using namespace hfdem;
using namespace hfdem::post;

namespace {
const char* kUsage =
    "usage: hfdem-post SUBCOMMAND RESULTS.h5 [options]\n"
    "  line  --from X,Y --to X,Y --field F [--time T|last] [--samples N] [-o FILE]  -> s,x,y,value\n"
    "  probe --at X,Y --field F [-o FILE]                                          -> time,value\n"
    "  loads [-o FILE]                  -> time,boundary,fx,fy (reaction per mechanical [[boundary]])\n"
    "  fractures [-o FILE]              -> time,hf_half_length,injection_aperture,injection_pressure,\n"
    "                                      broken_length,wing_a,wing_b,max_aperture (hydraulic fracture\n"
    "                                      per output)\n"
    "  interaction [-o FILE]            -> fracture,mode,offset,contact_time,contact_x,contact_y,branch\n"
    "                                      (crossed|arrested|dilated|none per [[fracture]], last output)\n"
    "  vtk   -o DIR                                      -> DIR/results.pvd + one .vtu per output\n"
    "  xdmf  [-o FILE.xdmf]             -> XDMF over the results' datasets for ParaView/VisIt (default:\n"
    "                                      RESULTS.xdmf beside RESULTS.h5)\n"
    "  quasi-static [-o FILE]           -> time,mass_damping,omega1,unbalanced_force_ratio,\n"
    "                                      kinetic_energy_ratio (quasi-static mechanics, per output)\n"
    "  info                                              -> what the file holds\n"
    "Fields for line/probe: pore_pressure, fracture_pressure, fracture_fluid, aperture,\n"
    "  displacement_x, displacement_y, velocity_x, velocity_y, stress_xx, stress_yy, stress_xy, damage,\n"
    "  break_time, break_mode, joint_work (those in the file; see info). CSV goes to -o FILE, else stdout.\n";

struct Args {
  std::string sub, file;
  std::map<std::string, std::string> opt;
  std::string get(const std::string& k, const std::string& def = "") const {
    auto it = opt.find(k);
    return it == opt.end() ? def : it->second;
  }
  std::string need(const std::string& k) const {
    auto it = opt.find(k);
    if (it == opt.end()) throw Error(sub + ": " + k + " is required (see --help)");
    return it->second;
  }
};

void point_arg(const std::string& flag, const std::string& v, double& x, double& y) {
  char* end = nullptr;
  x = std::strtod(v.c_str(), &end);
  if (!end || *end != ',') throw Error(flag + ": expected X,Y (got \"" + v + "\")");
  const char* s = end + 1;
  y = std::strtod(s, &end);
  if (end == s || *end || !std::isfinite(x) || !std::isfinite(y)) throw Error(flag + ": expected X,Y (got \"" + v + "\")");
}

/// CSV to -o FILE through a temporary file, or to stdout.
void emit(const Args& a, const std::string& text) {
  const std::string out = a.get("-o");
  if (out.empty()) {
    std::fputs(text.c_str(), stdout);
    return;
  }
  const std::string tmp = out + ".tmp";
  FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw Error(out + ": cannot write");
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  if (std::fclose(f) != 0 || !ok) {
    std::remove(tmp.c_str());
    throw Error(out + ": cannot write");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, out, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw Error(out + ": cannot write (" + ec.message() + ")");
  }
}

std::string num(double v) {
  if (std::isnan(v)) return "nan";
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

int cmd_line(const Args& a) {
  double x0, y0, x1, y1;
  point_arg("--from", a.need("--from"), x0, y0);
  point_arg("--to", a.need("--to"), x1, y1);
  const std::string field = a.need("--field");
  const std::string ns = a.get("--samples", "201");
  char* end = nullptr;
  const long n = std::strtol(ns.c_str(), &end, 10);
  if (!end || *end || n < 2) throw Error("--samples: expected an integer >= 2 (got \"" + ns + "\")");
  const Results r = open_results(a.file);
  r.require(field, true);
  const std::size_t i = r.index_for(a.get("--time", "last"));
  const std::vector<double> v = r.field(i, field);
  Sampler smp(r.model);
  std::ostringstream o;
  o << "s,x,y,value\n";
  const double len = std::hypot(x1 - x0, y1 - y0);
  for (long k = 0; k < n; ++k) {
    const double f = static_cast<double>(k) / (n - 1);
    const double x = x0 + f * (x1 - x0), y = y0 + f * (y1 - y0);
    o << num(f * len) << "," << num(x) << "," << num(y) << "," << num(smp.at(field, v, x, y)) << "\n";
  }
  emit(a, o.str());
  return 0;
}

int cmd_probe(const Args& a) {
  double x, y;
  point_arg("--at", a.need("--at"), x, y);
  const std::string field = a.need("--field");
  const Results r = open_results(a.file);
  r.require(field, true);
  Sampler smp(r.model);
  double w[3];
  if (smp.locate(x, y, w) < 0) throw Error("--at: point (" + num(x) + ", " + num(y) + ") is outside the mesh");
  std::ostringstream o;
  o << "time,value\n";
  for (std::size_t i = 0; i < r.times.size(); ++i) o << num(r.times[i]) << "," << num(smp.at(field, r.field(i, field), x, y)) << "\n";
  emit(a, o.str());
  return 0;
}

int cmd_vtk(const Args& a) {
  const std::string dir = a.need("-o");
  const Results r = open_results(a.file);
  const int n = write_vtk_series(r, dir);
  std::fprintf(stderr, "hfdem-post: wrote %s/results.pvd (%d outputs)\n", dir.c_str(), n);
  return 0;
}

/// The XDMF companion: light XML naming the results' datasets (model/src/xdmf.hpp).
int cmd_xdmf(const Args& a) {
  open_results(a.file);  // kind, version, model and series checked with post's messages
  const std::string out = a.get("-o", xdmf::default_path(a.file));
  const int n = xdmf::write_companion(a.file, out);
  std::fprintf(stderr, "hfdem-post: wrote %s (%d outputs)\n", out.c_str(), n);
  return 0;
}

int cmd_loads(const Args& a) {
  const Results r = open_results(a.file);
  std::ostringstream o;
  o << "time,boundary,fx,fy\n";
  for (const LoadRow& l : boundary_loads(r))
    o << num(l.time) << "," << l.boundary << "," << num(l.fx) << "," << num(l.fy) << "\n";
  emit(a, o.str());
  return 0;
}

int cmd_fractures(const Args& a) {
  const Results r = open_results(a.file);
  std::ostringstream o;
  o << "time,hf_half_length,injection_aperture,injection_pressure,broken_length,wing_a,wing_b,max_aperture\n";
  for (const FractureRow& f : fracture_rows(r))
    o << num(f.time) << "," << num(f.hf_half_length) << "," << num(f.injection_aperture) << ","
      << num(f.injection_pressure) << "," << num(f.broken_length) << "," << num(f.wing_a) << "," << num(f.wing_b)
      << "," << num(f.max_aperture) << "\n";
  emit(a, o.str());
  return 0;
}

/// One row per [[fracture]]: how the hydraulic fracture met it. Empty cells where a value does not apply.
int cmd_interaction(const Args& a) {
  const Results r = open_results(a.file);
  auto cell = [](double v) { return std::isnan(v) ? std::string() : num(v); };
  std::ostringstream o;
  o << "fracture,mode,offset,contact_time,contact_x,contact_y,branch\n";
  for (const InteractionRow& x : interaction_rows(r))
    o << x.fracture << "," << mode_name(x.mode) << "," << cell(x.offset) << "," << cell(x.contact_time) << ","
      << cell(x.contact_x) << "," << cell(x.contact_y) << "," << (x.branch > 0 ? "+" : x.branch < 0 ? "-" : "") << "\n";
  emit(a, o.str());
  return 0;
}

/// The quasi-static regime's state per output (schema kQuasiStatic): damping, omega_1, unbalanced-force
/// ratio, kinetic over strain energy.
int cmd_quasi_static(const Args& a) {
  const Results r = open_results(a.file);
  if (!r.has(schema::kQuasiStatic))
    throw Error(r.path + ": no " + std::string(schema::kQuasiStatic) +
                " in these results (written with mechanics in the quasi-static regime without a scene mass_damping)");
  std::ostringstream o;
  o << "time,mass_damping,omega1,unbalanced_force_ratio,kinetic_energy_ratio\n";
  for (std::size_t i = 0; i < r.times.size(); ++i) {
    const std::vector<double> q = r.field(i, schema::kQuasiStatic);
    o << num(r.times[i]) << "," << num(q[0]) << "," << num(q[1]) << "," << num(q[2]) << "," << num(q[3]) << "\n";
  }
  emit(a, o.str());
  return 0;
}

int cmd_info(const Args& a) {
  const Results r = open_results(a.file);
  const Model& m = r.model;
  std::printf("%s: %s\n  triangles %d, joints %d, pore nodes %d, fracture segments %d\n  outputs %zu, t = %g .. %g s\n  fields:",
              a.file.c_str(), m.title.c_str(), m.n_triangles(), m.n_joints(), m.n_pore(), m.n_fsegs(), r.times.size(),
              r.times.front(), r.times.back());
  for (const auto& f : r.fields) std::printf(" %s", f.c_str());
  std::printf("\n");
  {  // the run's summary numbers that say whether a quasi-static run was quasi-static
    h5::Handle file = h5::open_read(a.file);
    if (h5::exists(file.id(), schema::kSummary)) {
      h5::Handle s = h5::open_group(file.id(), schema::kSummary, a.file);
      std::string line;
      for (const char* k : {"steps", "kinetic_energy_ratio", "unbalanced_force_ratio", "mass_damping", "mass_scaling"})
        if (h5::has_attr(s.id(), k)) line += std::string(" ") + k + " " + num(h5::get_double(s.id(), k, a.file));
      if (h5::has_attr(s.id(), "status")) line = " status \"" + h5::get_string(s.id(), "status", a.file) + "\"" + line;
      if (!line.empty()) std::printf("  summary:%s\n", line.c_str());
    }
  }
  if (!r.mechanics()) return 0;
  std::printf("  mechanics fields:");
  for (const auto& f : r.fields) {
    const Location loc = find_field(f)->location;
    if (loc != Location::PoreNode && loc != Location::FractureNode)
      std::printf(" %s (%s, %s)", f.c_str(), location_name(loc), find_field(f)->unit);
  }
  std::printf("\n");
  if (r.has(schema::kDamage)) {
    const std::vector<double> d = r.field(r.times.size() - 1, schema::kDamage);
    int broken = 0, fracture = 0;
    for (std::size_t j = 0; j < d.size(); ++j) {
      if (d[j] < 1) continue;
      if (m.joint_kind[j] == static_cast<std::int8_t>(JointKind::Fracture)) ++fracture;
      else ++broken;
    }
    std::printf("  broken joints at the last output (t = %g s): %d of %d (plus %d pre-existing fracture joints)\n",
                r.times.back(), broken, m.n_joints(), fracture);
  }
  std::printf("  mechanical boundary entries:");
  const std::vector<int> entries = load_entries(m);
  if (entries.empty()) std::printf(" none");
  for (const int b : entries) std::printf(" %d", b);
  std::printf("\n");
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc >= 2 && (std::string(argv[1]) == "-h" || std::string(argv[1]) == "--help")) {
      std::fputs(kUsage, stdout);
      return 0;
    }
    if (argc < 3) {
      std::fputs(kUsage, stderr);
      return 2;
    }
    Args a;
    a.sub = argv[1];
    static const std::map<std::string, std::vector<std::string>> allowed = {
        {"line", {"--from", "--to", "--field", "--time", "--samples", "-o"}},
        {"probe", {"--at", "--field", "-o"}},
        {"loads", {"-o"}},
        {"fractures", {"-o"}},
        {"interaction", {"-o"}},
        {"vtk", {"-o"}},
        {"xdmf", {"-o"}},
        {"quasi-static", {"-o"}},
        {"info", {}}};
    auto it = allowed.find(a.sub);
    if (it == allowed.end()) throw Error(a.sub + ": unknown subcommand (line, probe, loads, fractures, interaction, vtk, xdmf, quasi-static, info)");
    for (int i = 2; i < argc; ++i) {
      const std::string s = argv[i];
      if (!s.empty() && s[0] == '-') {
        if (std::find(it->second.begin(), it->second.end(), s) == it->second.end())
          throw Error(a.sub + ": unknown option " + s + " (see --help)");
        if (i + 1 >= argc) throw Error(a.sub + ": " + s + " expects a value");
        a.opt[s] = argv[++i];
      } else if (a.file.empty()) {
        a.file = s;
      } else {
        throw Error(a.sub + ": unexpected argument " + s);
      }
    }
    if (a.file.empty()) throw Error(a.sub + ": RESULTS.h5 is required");
    if (a.sub == "line") return cmd_line(a);
    if (a.sub == "probe") return cmd_probe(a);
    if (a.sub == "loads") return cmd_loads(a);
    if (a.sub == "fractures") return cmd_fractures(a);
    if (a.sub == "interaction") return cmd_interaction(a);
    if (a.sub == "vtk") return cmd_vtk(a);
    if (a.sub == "xdmf") return cmd_xdmf(a);
    if (a.sub == "quasi-static") return cmd_quasi_static(a);
    return cmd_info(a);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hfdem-post: error: %s\n", e.what());
    return 1;
  }
}
