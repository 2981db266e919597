// hfdem-mesh: scene (TOML) -> model (HDF5).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "dfn.hpp"
#include "error.hpp"
#include "geometry.hpp"
#include "meshing.hpp"
#include "scene.hpp"
#include "topology.hpp"

using namespace hfdem;

namespace {
const char* kUsage =
    "usage: hfdem-mesh SCENE.toml -o MODEL.h5 [--mesh-size H] [--fracture-size H] [--set KEY=VALUE]... [--quiet]\n"
    "  Inserts the scene's fracture network into its domain, meshes it and writes the FDEM model.\n"
    "  --mesh-size H      override mesh.size (and fracture_size when the scene leaves it unset)\n"
    "  --fracture-size H  override mesh.fracture_size\n"
    "  --set KEY=VALUE    set any scene key (rock.permeability=1e-12, fracture[0].aperture=2e-4,\n"
    "                     time.fracture_flow=implicit), validated as in the file; repeatable\n";

double parse_size(const char* flag, const char* v) {
  char* end = nullptr;
  const double x = std::strtod(v, &end);
  if (!end || *end || !(x > 0)) throw Error(std::string(flag) + ": expected a positive number (got \"" + v + "\")");
  return x;
}
}  // namespace

int main(int argc, char** argv) {
  std::string scene_path, out;
  double size = 0, fsize = 0;
  bool quiet = false;
  mesher::Overrides set;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      auto next = [&]() -> const char* {
        if (i + 1 >= argc) throw Error(a + ": expected a value");
        return argv[++i];
      };
      if (a == "-h" || a == "--help") {
        std::fputs(kUsage, stdout);
        return 0;
      } else if (a == "-o") out = next();
      else if (a == "--mesh-size") size = parse_size("--mesh-size", next());
      else if (a == "--fracture-size") fsize = parse_size("--fracture-size", next());
      else if (a == "--quiet") quiet = true;
      else if (a == "--set") {
        const std::string kv = next();
        const std::size_t eq = kv.find('=');
        if (eq == std::string::npos || eq == 0) throw Error("--set: expected KEY=VALUE (got \"" + kv + "\")");
        set.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
      }
      else if (!a.empty() && a[0] == '-') throw Error(a + ": unknown option (see --help)");
      else if (scene_path.empty()) scene_path = a;
      else throw Error(a + ": unexpected argument (one scene file only)");
    }
    if (scene_path.empty() || out.empty()) {
      std::fputs(kUsage, stderr);
      return 2;
    }
    mesher::Scene s = mesher::read_scene(scene_path, set);
    if (size > 0) {
      if (s.fracture_size == s.mesh_size) s.fracture_size = size;
      s.mesh_size = size;
    }
    if (fsize > 0) s.fracture_size = fsize;
    s.fracture_size = std::fmin(s.fracture_size, s.mesh_size);
    const mesher::Pslg g = mesher::build_pslg(s);
    for (const auto& w : g.warnings) std::fprintf(stderr, "hfdem-mesh: warning: %s: %s\n", scene_path.c_str(), w.c_str());
    const double estimate = mesher::estimate_triangles(g, s.mesh_size, s.fracture_size);
    if (estimate > s.max_triangles) {
      char msg[400];
      std::snprintf(msg, sizeof msg,
                    "%s: mesh.size: size %.3g m (fracture_size %.3g m) makes about %.3g triangles, above "
                    "mesh.max_triangles = %.3g (about %.3g GB to mesh): coarsen the mesh or raise mesh.max_triangles",
                    scene_path.c_str(), s.mesh_size, s.fracture_size, estimate, s.max_triangles,
                    estimate * mesher::kMeshBytesPerTriangle / 1e9);
      throw Error(msg);
    }
    const mesher::TriMesh tm = mesher::mesh_pslg(g, s.mesh_size, s.fracture_size);
    const Model m = mesher::build_model(s, tm);
    // A random set's realisation goes beside the model, loadable as a [[fracture_set]] file.
    std::string stem = out;
    if (stem.size() > 3 && stem.compare(stem.size() - 3, 3, ".h5") == 0) stem.resize(stem.size() - 3);
    std::vector<std::string> realisations;
    for (std::size_t i = 0; i < s.fracture_sets.size(); ++i) {
      const mesher::FractureSet& fs = s.fracture_sets[i];
      if (!fs.random) continue;
      const std::string path = stem + ".fracture_set-" + std::to_string(i) + ".csv";
      mesher::write_dfn_csv(path, fs.segments,
                            "hfdem-mesh " + scene_path + ": fracture_set[" + std::to_string(i) + "].random, " +
                                std::to_string(fs.segments.size()) + " fractures (scene fracture[" +
                                std::to_string(fs.first) + "] on)");
      realisations.push_back(path);
    }
    try {
      write_model(out, m);
    } catch (...) {  // no realisation without its model
      for (const std::string& r : realisations) std::remove(r.c_str());
      throw;
    }
    if (!quiet)
      std::printf(
          "hfdem-mesh: %s -> %s\n  triangles %d, joints %d, vertices %d, pore nodes %d (split %d),\n"
          "  fracture segments %d, fracture nodes %d, junctions %d (%d by the intersection rule), boundary edges %zu\n",
          scene_path.c_str(), out.c_str(), m.n_triangles(), m.n_joints(), m.n_vertices(), m.n_pore(),
          m.n_split(), m.n_fsegs(), m.n_fnodes(), m.n_junctions(), m.n_rule_junctions(), m.bedge_tri.size());
    if (!quiet && m.n_zones() > 0) {  // triangles per rock: the [rock], then each [[rock_zone]]
      std::vector<int> count(static_cast<std::size_t>(m.n_zones()) + 1, 0);
      for (std::int8_t z : m.tri_zone) ++count[z];
      std::printf("  rock zones %d: triangles %d in the [rock]", m.n_zones(), count[0]);
      for (std::size_t z = 1; z < count.size(); ++z) std::printf(", %d in rock_zone[%zu]", count[z], z - 1);
      std::printf("\n");
    }
    if (!quiet)
      for (const std::string& r : realisations) std::printf("  random fracture set -> %s\n", r.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hfdem-mesh: error: %s\n", e.what());
    return 1;
  }
}
