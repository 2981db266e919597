// DFN insertion (CGAL): clip fractures to the domain, split at every intersection, snap, clean up.
#pragma once
#include <string>
#include <vector>

#include "scene.hpp"

namespace hfdem::mesher {

enum class Owner { Boundary = 0, Fracture = 1, Path = 2, Interface = 3 };  // Interface: a rock zone's side

/// A straight-line graph ready for meshing: every crossing is a shared point.
struct Pslg {
  std::vector<Point> points;
  struct Edge {
    int a, b;
    Owner owner;
    int index;  // fracture / path index, or domain side (0..3) for the boundary
  };
  std::vector<Edge> edges;        // fracture, path and rock zone side pieces
  std::vector<Edge> boundary;     // boundary pieces in counter-clockwise order
  std::vector<std::string> warnings;
  double tolerance = 0;           // snapping distance [m]
  std::vector<RefineBox> refine;  // mesh.refine boxes
  int algorithm = 6;              // gmsh Mesh.Algorithm (mesh.algorithm)
  double jitter = 0;              // mesh.jitter
};

/// Relative snapping tolerance: points closer than this times the domain diagonal are merged.
constexpr double kSnapRelative = 1e-6;

/// Side (0 left, 1 right, 2 bottom, 3 top) of a boundary edge from its outward normal.
int side_of_edge(Point a, Point b);

Pslg build_pslg(const Scene& s);

}  // namespace hfdem::mesher
