// VTK unstructured grids of the results (see vtk_series.hpp; layout in docs/formats.md).
#include "vtk_series.hpp"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "error.hpp"
#include "schema.hpp"

namespace hfdem::post {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void rename_or_throw(const std::string& tmp, const std::string& path) {
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw Error(path + ": cannot write (" + ec.message() + ")");
  }
}

/// A Float64 array of `n` tuples of `comp` components, all NaN.
vtkNew<vtkDoubleArray> nan_array(const char* name, vtkIdType n, int comp = 1) {
  vtkNew<vtkDoubleArray> a;
  a->SetName(name);
  a->SetNumberOfComponents(comp);
  a->SetNumberOfTuples(n);
  for (vtkIdType k = 0; k < n * comp; ++k) a->SetValue(k, kNaN);
  return a;
}

/// Joint fields of one output (empty vectors when absent).
struct JointFields {
  std::vector<double> damage, mode, time, work;
  std::vector<double> aperture;  // per fracture segment
};

/// One grid per output; `corners` selects the mechanics layout (points = triangle corners).
class GridBuilder {
 public:
  explicit GridBuilder(const Results& r) : r_(r), m_(r.model), corners_(r.mechanics()) {
    const int ne = m_.n_triangles(), nc = m_.n_fnodes();
    pts_->SetDataTypeToDouble();
    if (corners_) {
      for (int s = 0; s < 3 * ne; ++s) pts_->InsertNextPoint(m_.vx[m_.tri_vertex[s]], m_.vy[m_.tri_vertex[s]], 0);
      // Corner slots at each fracture node's vertex: its displacement is their mean (mid-opening).
      // (A junction's branch nodes share their vertex.)
      std::vector<std::vector<int>> fnodes_at(static_cast<std::size_t>(m_.n_vertices()));
      for (int c = 0; c < nc; ++c) fnodes_at[m_.fnode_vertex[c]].push_back(c);
      fnode_corners_.resize(nc);
      for (int s = 0; s < 3 * ne; ++s)
        for (int c : fnodes_at[m_.tri_vertex[s]]) fnode_corners_[c].push_back(s);
      frac0_ = 3 * ne;
    } else {
      for (int k = 0; k < m_.n_pore(); ++k)
        pts_->InsertNextPoint(m_.vx[m_.pore_vertex[k]], m_.vy[m_.pore_vertex[k]], 0);
      frac0_ = m_.n_pore();
    }
    for (int c = 0; c < nc; ++c) pts_->InsertNextPoint(m_.vx[m_.fnode_vertex[c]], m_.vy[m_.fnode_vertex[c]], 0);
  }

  /// The grid of output `i`.
  vtkNew<vtkUnstructuredGrid> build(std::size_t i) const {
    vtkNew<vtkUnstructuredGrid> g;
    g->SetPoints(pts_);
    JointFields jf;
    auto get = [&](const char* name, std::vector<double>& v) {
      if (r_.has(name)) v = r_.field(i, name);
    };
    get(schema::kDamage, jf.damage);
    get(schema::kBreakMode, jf.mode);
    get(schema::kBreakTime, jf.time);
    get(schema::kJointWork, jf.work);
    get(kApertureField, jf.aperture);
    add_cells(g, jf);
    add_point_data(g, i);
    if (corners_) add_stress(g, i);
    if (!m_.tri_zone.empty()) add_zone(g);  // the triangles are the first cells in both layouts
    return g;
  }

 private:
  /// Triangles, fracture segments, then (mechanics) the broken joints, with their cell data.
  void add_cells(vtkUnstructuredGrid* g, const JointFields& jf) const {
    const int ne = m_.n_triangles(), ns = m_.n_fsegs();
    std::vector<int> cracks;  // broken joints that are not pre-existing fractures (as the solver counts them)
    for (std::size_t j = 0; j < jf.damage.size(); ++j)
      if (jf.damage[j] >= 1 && m_.joint_kind[j] != static_cast<std::int8_t>(JointKind::Fracture))
        cracks.push_back(static_cast<int>(j));
    const vtkIdType n = ne + ns + static_cast<vtkIdType>(cracks.size());
    vtkNew<vtkIntArray> kind, frac, mode;
    kind->SetName("cell_kind");  // 0 triangle, 1 impervious fracture, 2 conductive fracture, 3 crack
    frac->SetName("fracture");   // [[fracture]] index of a fracture segment, else -1
    mode->SetName(schema::kBreakMode);
    auto damage = nan_array(schema::kDamage, n), btime = nan_array(schema::kBreakTime, n),
         work = nan_array(schema::kJointWork, n), aperture = nan_array(kApertureField, n);
    vtkIdType cell = 0;
    auto joint_data = [&](int j) {  // joint fields of a line cell
      if (!jf.damage.empty()) damage->SetValue(cell, jf.damage[j]);
      if (!jf.time.empty()) btime->SetValue(cell, jf.time[j]);
      if (!jf.work.empty()) work->SetValue(cell, jf.work[j]);
      mode->InsertNextValue(jf.mode.empty() ? -1 : static_cast<int>(jf.mode[j]));
    };
    for (int e = 0; e < ne; ++e, ++cell) {
      vtkIdType ids[3];
      for (int k = 0; k < 3; ++k) ids[k] = corners_ ? 3 * e + k : m_.tri_pore[3 * e + k];
      g->InsertNextCell(VTK_TRIANGLE, 3, ids);
      kind->InsertNextValue(0);
      frac->InsertNextValue(-1);
      mode->InsertNextValue(-1);
    }
    for (int s = 0; s < ns; ++s, ++cell) {
      vtkIdType ids[2] = {frac0_ + m_.fseg_node[2 * s], frac0_ + m_.fseg_node[2 * s + 1]};
      g->InsertNextCell(VTK_LINE, 2, ids);
      const int f = m_.fseg_fracture[s];
      kind->InsertNextValue(m_.frac_flow[f] == static_cast<std::int8_t>(FractureFlow::Conductive) ? 2 : 1);
      frac->InsertNextValue(f);
      joint_data(m_.fseg_joint[s]);
      if (!jf.aperture.empty()) aperture->SetValue(cell, jf.aperture[s]);
    }
    for (const int j : cracks) {  // on the corners of side 0 of the joint
      const int e = m_.joint_tri[2 * j], k = m_.joint_edge[2 * j];
      vtkIdType ids[2] = {3 * e + k, 3 * e + (k + 1) % 3};
      g->InsertNextCell(VTK_LINE, 2, ids);
      kind->InsertNextValue(3);
      frac->InsertNextValue(-1);
      joint_data(j);
      ++cell;
    }
    g->GetCellData()->AddArray(kind);
    g->GetCellData()->AddArray(frac);
    if (!jf.aperture.empty()) g->GetCellData()->AddArray(aperture);
    if (corners_) {
      g->GetCellData()->AddArray(damage);
      g->GetCellData()->AddArray(mode);
      g->GetCellData()->AddArray(btime);
      g->GetCellData()->AddArray(work);
    }
  }

  /// Pressures on their points, displacement and velocity vectors on the corners (NaN elsewhere).
  void add_point_data(vtkUnstructuredGrid* g, std::size_t i) const {
    const vtkIdType n = pts_->GetNumberOfPoints();
    if (r_.has(schema::kPorePressure)) {
      const std::vector<double> p = r_.field(i, schema::kPorePressure);
      auto a = nan_array(schema::kPorePressure, n);
      if (corners_)
        for (std::size_t s = 0; s < m_.tri_pore.size(); ++s) a->SetValue(s, p[m_.tri_pore[s]]);
      else
        for (std::size_t k = 0; k < p.size(); ++k) a->SetValue(k, p[k]);
      g->GetPointData()->AddArray(a);
    }
    for (const char* name : {schema::kFracturePressure, schema::kFractureFluid}) {
      if (!r_.has(name)) continue;
      const std::vector<double> p = r_.field(i, name);
      auto a = nan_array(name, n);
      for (std::size_t c = 0; c < p.size(); ++c) a->SetValue(frac0_ + c, p[c]);
      g->GetPointData()->AddArray(a);
    }
    if (!corners_) return;
    const char* vec[2][3] = {{"displacement", schema::kDisplacementX, schema::kDisplacementY},
                             {"velocity", schema::kVelocityX, schema::kVelocityY}};
    for (const auto& v : vec) {
      if (!r_.has(v[1]) || !r_.has(v[2])) continue;
      const std::vector<double> x = r_.field(i, v[1]), y = r_.field(i, v[2]);
      vtkNew<vtkDoubleArray> a;
      a->SetName(v[0]);
      a->SetNumberOfComponents(3);
      a->SetNumberOfTuples(n);
      for (std::size_t s = 0; s < x.size(); ++s) {
        const double t[3] = {x[s], y[s], 0};
        a->SetTuple(s, t);
      }
      for (std::size_t c = 0; c < fnode_corners_.size(); ++c) {
        double t[3] = {0, 0, 0};
        for (const int s : fnode_corners_[c]) {
          t[0] += x[s] / fnode_corners_[c].size();
          t[1] += y[s] / fnode_corners_[c].size();
        }
        a->SetTuple(frac0_ + c, t);
      }
      g->GetPointData()->AddArray(a);
    }
  }

  /// stress_xx, stress_yy, stress_xy on the triangle cells, NaN on the lines.
  void add_stress(vtkUnstructuredGrid* g, std::size_t i) const {
    for (const char* name : {schema::kStressXX, schema::kStressYY, schema::kStressXY}) {
      if (!r_.has(name)) continue;
      const std::vector<double> s = r_.field(i, name);
      auto a = nan_array(name, g->GetNumberOfCells());
      for (std::size_t e = 0; e < s.size(); ++e) a->SetValue(e, s[e]);
      g->GetCellData()->AddArray(a);
    }
  }

  /// rock_zone on the triangle cells (0 the [rock], 1 + each [[rock_zone]]), NaN on the lines.
  void add_zone(vtkUnstructuredGrid* g) const {
    auto a = nan_array("rock_zone", g->GetNumberOfCells());
    for (std::size_t e = 0; e < m_.tri_zone.size(); ++e) a->SetValue(e, m_.tri_zone[e]);
    g->GetCellData()->AddArray(a);
  }

  const Results& r_;
  const Model& m_;
  bool corners_;
  vtkIdType frac0_ = 0;  // first fracture-node point
  vtkNew<vtkPoints> pts_;
  std::vector<std::vector<int>> fnode_corners_;
};
}  // namespace

int write_vtk_series(const Results& r, const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error(dir + ": cannot create directory (" + ec.message() + ")");
  const GridBuilder builder(r);

  const std::string pvd = dir + "/results.pvd";
  std::ostringstream p;
  p.precision(12);
  p << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
       "  <Collection>\n";
  for (std::size_t i = 0; i < r.times.size(); ++i) {
    vtkNew<vtkUnstructuredGrid> grid = builder.build(i);
    char file[64];
    std::snprintf(file, sizeof file, "results_%06zu.vtu", i);
    const std::string path = dir + "/" + file;
    vtkNew<vtkXMLUnstructuredGridWriter> w;
    w->SetFileName((path + ".tmp").c_str());
    w->SetInputData(grid);
    w->SetDataModeToAppended();
    w->EncodeAppendedDataOff();
    if (w->Write() != 1) {
      std::remove((path + ".tmp").c_str());
      throw Error(path + ": VTK writer failed");
    }
    rename_or_throw(path + ".tmp", path);
    p << "    <DataSet timestep=\"" << r.times[i] << "\" part=\"0\" file=\"" << file << "\"/>\n";
  }
  p << "  </Collection>\n</VTKFile>\n";
  {
    std::ofstream f(pvd + ".tmp");
    f << p.str();
    f.close();
    if (!f) {
      std::remove((pvd + ".tmp").c_str());
      throw Error(pvd + ": cannot write");
    }
  }
  rename_or_throw(pvd + ".tmp", pvd);
  return static_cast<int>(r.times.size());
}

}  // namespace hfdem::post
