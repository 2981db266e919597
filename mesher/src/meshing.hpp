// Conforming triangle mesh (gmsh C++ API): fracture and path pieces embedded as mesh edges.
#pragma once
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include "geometry.hpp"

namespace hfdem::mesher {

struct TriMesh {
  std::vector<double> x, y;
  std::vector<std::int32_t> tri;  // 3 per triangle, counter-clockwise
  /// Mesh edge (min vertex, max vertex) -> the PSLG edge it lies on (fracture, path or boundary).
  std::map<std::pair<std::int32_t, std::int32_t>, Pslg::Edge> labels;
};

/// Meshes the PSLG with target size `size` and `fracture_size` along fractures and paths.
TriMesh mesh_pslg(const Pslg& g, double size, double fracture_size);

/// Triangles gmsh will make, estimated before meshing: 2.31 A / size^2 for equilateral triangles of the
/// target size, plus the graded band around fractures and paths (size fracture_size within fracture_size
/// of them, growing to size at 4 size): about 10 L / fracture_size more per length L.
double estimate_triangles(const Pslg& g, double size, double fracture_size);
/// Around a mesh.refine box the size grows linearly to mesh.size over this many mesh.size.
constexpr double kRefineGrading = 2;
/// Peak memory of hfdem-mesh per triangle (gmsh, topology, model), measured (docs/robustness.md).
constexpr double kMeshBytesPerTriangle = 1000;

}  // namespace hfdem::mesher
