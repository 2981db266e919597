// Fracture sets (docs/scene.md, [[fracture_set]]): a DFN read from CSV, or a seeded random one.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "scene.hpp"

namespace hfdem::mesher {

/// One fracture of a CSV file: its line (1-based), ends, and the property cells given on the row.
struct DfnRow {
  int line = 0;
  Point from, to;
  std::vector<std::pair<std::string, std::string>> props;  // column name -> non-empty cell
};

/// Property columns a DFN file may carry (the [[fracture]] keys besides from/to).
const std::vector<std::string>& dfn_property_columns();

/// Reads a DFN CSV: `x0,y0,x1,y1` (or PorePy's `FID,START_X,START_Y,END_X,END_Y`), an optional header
/// naming the columns, `#` comments. Throws hfdem::Error naming `path` and the line.
std::vector<DfnRow> read_dfn_csv(const std::string& path);

struct RandomDfn {
  enum class Length { Fixed, PowerLaw, LogNormal };
  std::uint64_t seed = 1;
  long count = -1;   // number of fractures, or
  double p21 = -1;   // areal density: total length per area of the region [1/m]
  Length length = Length::Fixed;
  double length_value = 0;                  // fixed
  double length_min = 0, length_max = 0;    // bounds (power-law: required; log-normal: optional)
  double length_exponent = 2;               // power-law: n(l) ∝ l^-a
  double length_mean = 0, length_std = 0;   // log-normal: of the length itself [m]
  double orientation = 0;                   // mean angle to the x axis [degrees]
  double kappa = 0;                         // axial von Mises concentration (0: uniform)
  std::array<double, 4> region{};           // centres uniform in [x0, y0, x1, y1]
};

/// Most fractures one set may generate (checked before sampling where it can be).
constexpr long kMaxRandomFractures = 100000;

/// The realisation of `r`: reproducible from its seed on every platform (own transforms of a 64-bit
/// generator, no std distributions). Throws hfdem::Error with `where` when the bounds reject too much.
std::vector<std::pair<Point, Point>> generate_dfn(const RandomDfn& r, const std::string& where);

/// Writes segments as a DFN CSV (`x0,y0,x1,y1`, round-trip precision) through PATH.tmp + rename.
void write_dfn_csv(const std::string& path, const std::vector<std::pair<Point, Point>>& segs,
                   const std::string& comment);

}  // namespace hfdem::mesher
