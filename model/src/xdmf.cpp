// XDMF companion of a results file (layout: docs/formats.md, "XDMF companion").
#include "xdmf.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <vector>

#include "h5file.hpp"
#include "schema.hpp"

namespace hfdem::xdmf {
namespace {
namespace fs = std::filesystem;
using namespace schema;

/// Where a field's values live, and so which grid carries it.
enum class Loc { Pore, FNode, FSeg, Corner, Triangle, Joint };

struct Field {
  const char* name;
  Loc loc;
};
// Fields with one value per entity of a mesh; joint_slip, joint_shift, boundary_force and
// quasi_static_state are not on a mesh and stay out.
const Field kFields[] = {{kPorePressure, Loc::Pore},     {kFracturePressure, Loc::FNode}, {kFractureFluid, Loc::FNode},
                         {kAperture, Loc::FSeg},         {kDisplacementX, Loc::Corner},   {kDisplacementY, Loc::Corner},
                         {kVelocityX, Loc::Corner},      {kVelocityY, Loc::Corner},       {kStressXX, Loc::Triangle},
                         {kStressYY, Loc::Triangle},     {kStressXY, Loc::Triangle},      {kDamage, Loc::Joint},
                         {kBreakTime, Loc::Joint},       {kBreakMode, Loc::Joint},        {kJointWork, Loc::Joint}};

long long length(const Model& m, Loc loc) {
  switch (loc) {
    case Loc::Pore: return m.n_pore();
    case Loc::FNode: return m.n_fnodes();
    case Loc::FSeg: return m.n_fsegs();
    case Loc::Corner: return 3LL * m.n_triangles();
    case Loc::Triangle: return m.n_triangles();
    case Loc::Joint: return m.n_joints();
  }
  return 0;
}

/// Shape of dataset `name` under `loc` (empty if it is absent).
std::vector<hsize_t> shape(hid_t loc, const std::string& name) {
  if (!h5::exists(loc, name)) return {};
  h5::Handle ds(H5Dopen2(loc, name.c_str(), H5P_DEFAULT));
  if (!ds.valid()) return {};
  h5::Handle sp(H5Dget_space(ds.id()));
  const int nd = H5Sget_simple_extent_ndims(sp.id());
  if (nd < 1) return {};
  std::vector<hsize_t> d(nd);
  H5Sget_simple_extent_dims(sp.id(), d.data(), nullptr);
  return d;
}

/// Coordinates of the vertices `vertex` as an n x 2 dataset (XDMF GeometryType XY).
void write_xy(hid_t g, const char* name, const Model& m, const std::vector<std::int32_t>& vertex) {
  std::vector<double> xy(2 * vertex.size());
  for (std::size_t i = 0; i < vertex.size(); ++i) {
    xy[2 * i] = m.vx[vertex[i]];
    xy[2 * i + 1] = m.vy[vertex[i]];
  }
  const hsize_t dims[2] = {vertex.size(), 2};
  h5::Handle sp(H5Screate_simple(2, dims, nullptr));
  h5::Handle ds(H5Dcreate2(g, name, H5T_NATIVE_DOUBLE, sp.id(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  if (!ds.valid()) throw Error(std::string("cannot create dataset xdmf/") + name);
  if (!xy.empty() && H5Dwrite(ds.id(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, xy.data()) < 0)
    throw Error(std::string("cannot write dataset xdmf/") + name);
}

std::string esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

/// `file` as the XDMF at `out` names it: relative to the XDMF's folder.
std::string ref(const std::string& file, const std::string& out) {
  const fs::path f = fs::absolute(file).lexically_normal(), dir = fs::absolute(out).lexically_normal().parent_path();
  const fs::path rel = f.lexically_relative(dir);
  return esc((rel.empty() ? f : rel).generic_string());
}

/// One HDF5-backed DataItem.
std::string item(const std::string& file, const std::string& path, long long n, int cols, const char* type, int prec) {
  std::ostringstream o;
  o << "<DataItem Dimensions=\"" << n;
  if (cols > 1) o << " " << cols;
  o << "\" NumberType=\"" << type << "\" Precision=\"" << prec << "\" Format=\"HDF\">" << file << ":" << path
    << "</DataItem>";
  return o.str();
}

struct Output {
  std::string group;  // /series/NNNNNN
  double time = 0;
  std::vector<const Field*> fields;
  bool has(const char* name) const {
    for (const Field* f : fields)
      if (std::string(f->name) == name) return true;
    return false;
  }
};

/// One grid of the companion: its topology and geometry, and which fields it carries.
struct Mesh {
  const char* name;
  const char* topology;  // Triangle or Polyline
  int per;               // nodes per element
  long long elements, points;
  std::string connectivity, geometry;  // DataItems
  std::vector<Loc> node, cell;         // locations carried as point and cell data
  std::string statics;                 // constant attributes (every time)
};

void write_text(const std::string& out, const std::string& text) {
  const std::string tmp = out + ".tmp";
  FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw Error(out + ": cannot write (" + std::strerror(errno) + ")");
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  if (std::fclose(f) != 0 || !ok) {
    std::remove(tmp.c_str());
    throw Error(out + ": cannot write");
  }
  std::error_code ec;
  fs::rename(tmp, out, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw Error(out + ": cannot write (" + ec.message() + ")");
  }
}

/// The sidecar: /xdmf of `m` in its own HDF5 file, through PATH.tmp.
void write_sidecar(const std::string& path, const std::string& results, const Model& m) {
  const std::string tmp = path + ".tmp";
  try {
    h5::Handle f = h5::create(tmp);
    h5::set_attr(f.id(), kAttrKind, std::string(kSidecarKind));
    h5::set_attr(f.id(), "results", fs::path(results).filename().string());
    write_geometry(f.id(), m);
  } catch (const Error& e) {
    std::remove(tmp.c_str());
    throw Error(path + ": cannot write (" + e.what() + ")");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw Error(path + ": cannot write (" + ec.message() + ")");
  }
}

bool same_file(const std::string& a, const std::string& b) {
  return fs::absolute(a).lexically_normal() == fs::absolute(b).lexically_normal();
}
}  // namespace

void write_geometry(long long loc_ll, const Model& m) {
  const hid_t loc = static_cast<hid_t>(loc_ll);
  if (h5::exists(loc, kGroup) && H5Ldelete(loc, kGroup, H5P_DEFAULT) < 0)
    throw Error(std::string("cannot replace group ") + kGroup);
  h5::Handle g = h5::create_group(loc, kGroup);
  if (m.params.physics.pore_flow) write_xy(g.id(), "pore_xy", m, m.pore_vertex);
  if (m.n_fnodes() > 0) write_xy(g.id(), "fracture_node_xy", m, m.fnode_vertex);
  if (!m.params.physics.mechanics) return;
  write_xy(g.id(), "corner_xy", m, m.tri_vertex);
  std::vector<std::int32_t> id(m.tri_vertex.size());
  for (std::size_t i = 0; i < id.size(); ++i) id[i] = static_cast<std::int32_t>(i);
  h5::write(g.id(), "corner_id", id);
  // A joint's line joins its side-0 corners: local edge k of triangle e runs from 3e+k to 3e+(k+1)%3.
  std::vector<std::int32_t> jc(2 * m.joint_kind.size());
  for (std::size_t j = 0; j < m.joint_kind.size(); ++j) {
    const std::int32_t e = m.joint_tri[2 * j], k = m.joint_edge[2 * j];
    jc[2 * j] = 3 * e + k;
    jc[2 * j + 1] = 3 * e + (k + 1) % 3;
  }
  h5::write(g.id(), "joint_corner", jc);
}

std::string default_path(const std::string& results) { return fs::path(results).replace_extension(".xdmf").string(); }

std::string sidecar_path(const std::string& out) {
  return fs::path(out).replace_extension(".geometry.h5").string();
}

int write_companion(const std::string& results, const std::string& out) {
  if (same_file(results, out)) throw Error(out + ": is the results file itself; name another -o FILE.xdmf");
  h5::Handle file = h5::open_read(results);
  const hid_t r = file.id();
  check_kind(r, results, kResultsKind, kResultsVersion, "results");
  const Model m = read_results_model(r, results);
  h5::Handle series = h5::open_group(r, kSeries, results);
  const long long count = h5::get_int(series.id(), "count", results);
  if (count < 1) throw Error(results + ": /series holds no outputs");
  std::vector<Output> outs(count);
  for (long long i = 0; i < count; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "%06lld", i);
    h5::Handle g = h5::open_group(series.id(), name, results + ": /series");
    Output& o = outs[i];
    o.group = std::string("/") + kSeries + "/" + name;
    o.time = h5::get_double(g.id(), "time", results + ": " + o.group);
    for (const Field& f : kFields) {
      const std::vector<hsize_t> d = shape(g.id(), f.name);
      if (d.empty()) continue;
      if (d.size() != 1 || static_cast<long long>(d[0]) != length(m, f.loc))
        throw Error(results + ": dataset " + o.group + "/" + f.name + " has " + std::to_string(d[0]) +
                    " entries, expected " + std::to_string(length(m, f.loc)));
      o.fields.push_back(&f);
    }
  }

  // The static datasets: the results' own /xdmf group when it matches the model, else a sidecar.
  const long long np = m.n_pore(), nc = m.n_fnodes(), ns = m.n_fsegs(), ne = m.n_triangles(), nj = m.n_joints();
  const std::string g = std::string("/") + kGroup;
  const auto fits = [&](const char* ds, long long n, hsize_t cols) {
    const std::vector<hsize_t> d = shape(r, g + "/" + ds);
    if (d.empty() || static_cast<long long>(d[0]) != n) return false;
    return cols == 0 ? d.size() == 1 : d.size() == 2 && d[1] == cols;
  };
  const auto used = [&](Loc a, Loc b) {  // a field at a or b in some output
    for (const Output& o : outs)
      for (const Field* f : o.fields)
        if (f->loc == a || f->loc == b) return true;
    return false;
  };
  const bool corners = fits("corner_xy", 3 * ne, 2);
  const bool own = (!used(Loc::Pore, Loc::Pore) || fits("pore_xy", np, 2)) &&
                   (!used(Loc::FNode, Loc::FSeg) || fits("fracture_node_xy", nc, 2)) &&
                   (!used(Loc::Corner, Loc::Triangle) || (corners && fits("corner_id", 3 * ne, 0))) &&
                   (!used(Loc::Joint, Loc::Joint) || (corners && fits("joint_corner", 2 * nj, 0)));
  std::string geo_file = results;
  if (!own) {
    geo_file = sidecar_path(out);
    if (same_file(geo_file, results)) throw Error(out + ": its sidecar " + geo_file + " would be the results file");
    write_sidecar(geo_file, results, m);
  }
  const std::string res = ref(results, out), geo = ref(geo_file, out);
  const std::string mod = std::string("/") + kResultsModel + "/";

  const std::string zone = m.tri_zone.empty() ? std::string()  // each triangle's rock ([[rock_zone]])
                                               : "<Attribute Name=\"rock_zone\" Center=\"Cell\" AttributeType=\"Scalar\">" +
                                                     item(res, mod + kTriangles + "/zone", ne, 1, "Char", 1) + "</Attribute>";
  std::vector<Mesh> meshes;
  meshes.push_back({"pore", "Triangle", 3, ne, np, item(res, mod + kTriangles + "/pore_node", 3 * ne, 1, "Int", 4),
                    item(geo, g + "/pore_xy", np, 2, "Float", 8), {Loc::Pore}, {}, zone});
  meshes.push_back({"solid", "Triangle", 3, ne, 3 * ne, item(geo, g + "/corner_id", 3 * ne, 1, "Int", 4),
                    item(geo, g + "/corner_xy", 3 * ne, 2, "Float", 8), {Loc::Corner}, {Loc::Triangle}, zone});
  meshes.push_back({"fractures", "Polyline", 2, ns, nc, item(res, mod + kFracSegments + "/node", 2 * ns, 1, "Int", 4),
                    item(geo, g + "/fracture_node_xy", nc, 2, "Float", 8), {Loc::FNode}, {Loc::FSeg},
                    "<Attribute Name=\"fracture\" Center=\"Cell\" AttributeType=\"Scalar\">" +
                        item(res, mod + kFracSegments + "/fracture", ns, 1, "Int", 4) + "</Attribute>"});
  meshes.push_back({"joints", "Polyline", 2, nj, 3 * ne, item(geo, g + "/joint_corner", 2 * nj, 1, "Int", 4),
                    item(geo, g + "/corner_xy", 3 * ne, 2, "Float", 8), {}, {Loc::Joint},
                    "<Attribute Name=\"kind\" Center=\"Cell\" AttributeType=\"Scalar\">" +
                        item(res, mod + kJoints + "/kind", nj, 1, "Char", 1) + "</Attribute>"});

  std::ostringstream x;
  x.precision(17);
  x << "<?xml version=\"1.0\" ?>\n"
    << "<!-- hfdem XDMF companion of " << esc(fs::path(results).filename().string())
    << ": one temporal collection per mesh (docs/formats.md) -->\n"
    << "<Xdmf Version=\"2.0\">\n<Domain>\n";
  for (const Mesh& me : meshes) {
    if (me.elements == 0 || me.points == 0) continue;
    const auto carries = [&](const Field* f, const std::vector<Loc>& locs) {
      for (Loc l : locs)
        if (f->loc == l) return true;
      return false;
    };
    std::ostringstream grids;
    grids.precision(17);
    for (const Output& o : outs) {
      std::ostringstream attrs;
      for (const Field* f : o.fields) {
        const bool node = carries(f, me.node), cell = carries(f, me.cell);
        if (!node && !cell) continue;
        attrs << "    <Attribute Name=\"" << f->name << "\" Center=\"" << (node ? "Node" : "Cell")
              << "\" AttributeType=\"Scalar\">" << item(res, o.group + "/" + f->name, length(m, f->loc), 1, "Float", 8)
              << "</Attribute>\n";
      }
      if (attrs.tellp() == 0) continue;
      // Vectors for Warp By Vector (ParaView's XDMF Reader pads them to 3 components; Xdmf3 skips functions).
      for (const char* v : {"displacement", "velocity"}) {
        const std::string vx = std::string(v) + "_x", vy = std::string(v) + "_y";
        if (me.node.empty() || me.node[0] != Loc::Corner || !o.has(vx.c_str()) || !o.has(vy.c_str())) continue;
        attrs << "    <Attribute Name=\"" << v << "\" Center=\"Node\" AttributeType=\"Vector\">"
              << "<DataItem ItemType=\"Function\" Function=\"JOIN($0, $1)\" Dimensions=\"" << 3 * ne
              << " 2\" NumberType=\"Float\" Precision=\"8\">" << item(res, o.group + "/" + vx, 3 * ne, 1, "Float", 8)
              << item(res, o.group + "/" + vy, 3 * ne, 1, "Float", 8) << "</DataItem></Attribute>\n";
      }
      grids << "  <Grid Name=\"" << me.name << "\" GridType=\"Uniform\">\n"
            << "    <Time Value=\"" << o.time << "\"/>\n"
            << "    <Topology TopologyType=\"" << me.topology << "\" NumberOfElements=\"" << me.elements << "\"";
      if (me.per == 2) grids << " NodesPerElement=\"2\"";
      grids << ">" << me.connectivity << "</Topology>\n"
            << "    <Geometry GeometryType=\"XY\">" << me.geometry << "</Geometry>\n";
      if (!me.statics.empty()) grids << "    " << me.statics << "\n";
      grids << attrs.str() << "  </Grid>\n";
    }
    if (grids.tellp() == 0) continue;
    x << "<Grid Name=\"" << me.name << "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n"
      << grids.str() << "</Grid>\n";
  }
  x << "</Domain>\n</Xdmf>\n";
  write_text(out, x.str());
  return static_cast<int>(count);
}

}  // namespace hfdem::xdmf
