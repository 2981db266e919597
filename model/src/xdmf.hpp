// XDMF companion of a results file: light XML over the results' HDF5 datasets, so that ParaView and VisIt
// open the time series directly (layout: docs/formats.md, "XDMF companion").
#pragma once
#include <string>

#include "model.hpp"

namespace hfdem::xdmf {

/// Group of the static datasets the XDMF grids need and the model does not hold (coordinates per pore
/// node, corner slot and fracture node; the solid and joint connectivities), in a results file or sidecar.
constexpr const char* kGroup = "xdmf";
constexpr const char* kSidecarKind = "hfdem-xdmf-geometry";

/// Writes (replacing) group /xdmf of `m` under `loc`, an open file's root.
void write_geometry(long long loc, const Model& m);

/// RESULTS.xdmf beside RESULTS.h5.
std::string default_path(const std::string& results);
/// The sidecar that holds /xdmf for results without one: OUT with extension .geometry.h5.
std::string sidecar_path(const std::string& out);

/// Writes the XDMF companion of results file `results` to `out` (through out.tmp, renamed when complete).
/// The static datasets come from the results' /xdmf group; without one (results written before it) they
/// are written to sidecar_path(out) first. Returns the number of outputs. Throws one line naming the file
/// on bad input.
int write_companion(const std::string& results, const std::string& out);

}  // namespace hfdem::xdmf
