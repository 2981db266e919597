// Results file writer (layout: docs/formats.md).
#include "results_io.hpp"

#include <cstdio>
#include <filesystem>

#include "h5file.hpp"
#include "schema.hpp"
#include "simulation.hpp"
#include "xdmf.hpp"

namespace hfdem {

struct ResultsWriter::Impl {
  std::string path, tmp;
  h5::Handle file, series;
  bool done = false;
};

ResultsWriter::ResultsWriter(const std::string& path, const std::string& model_path, const std::string& previous)
    : impl_(new Impl) {
  using namespace schema;
  impl_->path = path;
  impl_->tmp = path + ".tmp";
  if (impl_->tmp == previous) impl_->tmp = path + ".restart.tmp";  // restarting a killed run's PATH.tmp
  h5::Handle src = h5::open_read(previous.empty() ? model_path : previous);
  try {
    impl_->file = h5::create(impl_->tmp);
  } catch (const Error&) {
    throw Error(path + ": cannot create results file (does its directory exist and is it writable?)");
  }
  try {
    start(model_path, previous, src.id());
  } catch (...) {
    impl_->series.close();
    impl_->file.close();
    std::remove(impl_->tmp.c_str());
    throw;
  }
}

void ResultsWriter::start(const std::string& model_path, const std::string& previous, long long src_ll) {
  using namespace schema;
  const hid_t src_id = static_cast<hid_t>(src_ll);
  const hid_t r = impl_->file.id();
  h5::set_attr(r, kAttrKind, std::string(kResultsKind));
  h5::set_attr(r, kAttrVersion, kResultsVersion);
  if (!previous.empty()) {
    h5::copy(src_id, kResultsModel, r);
    h5::Handle old = h5::open_group(src_id, kSeries, previous);
    impl_->series = h5::create_group(r, kSeries);
    const long long n = h5::get_int(old.id(), "count", previous);
    for (long long i = 0; i < n; ++i) {
      char name[32];
      std::snprintf(name, sizeof name, "%06lld", i);
      h5::copy(old.id(), name, impl_->series.id());
    }
    count_ = static_cast<int>(n);
    h5::set_attr(impl_->series.id(), "count", n);
    h5::flush(r);
    return;
  }
  {
    h5::Handle mg = h5::create_group(r, kResultsModel);
    for (const char* a : {kAttrKind, kAttrVersion, kAttrTitle, kAttrScene}) {
      if (!h5::has_attr(src_id, a)) continue;
      if (std::string(a) == kAttrVersion) h5::set_attr(mg.id(), a, h5::get_int(src_id, a, model_path));
      else h5::set_attr(mg.id(), a, h5::get_string(src_id, a, model_path));
    }
    for (const char* g : {kParams, kVertices, kTriangles, kJoints, kBoundary, kPore, kFractures, kPaths, kFracNodes,
                          kFracSegments, kInjection, kZones})
      if (g != kZones || h5::exists(src_id, g)) h5::copy(src_id, g, mg.id());  // models before rock zones: none
  }
  impl_->series = h5::create_group(r, kSeries);
  h5::flush(r);
}

ResultsWriter::~ResultsWriter() {
  if (impl_ && !impl_->done) {
    impl_->series.close();
    impl_->file.close();
    std::remove(impl_->tmp.c_str());
  }
}

void ResultsWriter::write_output(double time, long long step, double next_output,
                                 const std::map<std::string, std::vector<double>>& fields) {
  char name[32];
  std::snprintf(name, sizeof name, "%06d", count_);
  h5::Handle g = h5::create_group(impl_->series.id(), name);
  h5::set_attr(g.id(), "time", time);
  h5::set_attr(g.id(), "step", step);
  h5::set_attr(g.id(), "next_output", next_output);
  for (const auto& [k, v] : fields) h5::write(g.id(), k, v);
  h5::set_attr(impl_->series.id(), "count", static_cast<long long>(count_ + 1));
  h5::flush(impl_->file.id());
  ++count_;
}

void ResultsWriter::finish(const std::map<std::string, double>& numbers,
                           const std::map<std::string, std::string>& text) {
  {
    h5::Handle s = h5::create_group(impl_->file.id(), schema::kSummary);
    for (const auto& [k, v] : numbers) h5::set_attr(s.id(), k, v);
    for (const auto& [k, v] : text) h5::set_attr(s.id(), k, v);
  }
  try {  // the XDMF companion's static datasets, from the model copy
    xdmf::write_geometry(impl_->file.id(), read_results_model(impl_->file.id(), impl_->tmp));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hfdem-solve: warning: %s: no /%s group (%s)\n", impl_->path.c_str(), xdmf::kGroup,
                 e.what());
  }
  impl_->series.close();
  impl_->file.close();
  std::error_code ec;
  std::filesystem::rename(impl_->tmp, impl_->path, ec);
  if (ec) {
    std::remove(impl_->tmp.c_str());
    throw Error(impl_->path + ": cannot write results (" + ec.message() + ")");
  }
  impl_->done = true;
  try {  // RESULTS.xdmf beside the results; the results stand without it
    xdmf::write_companion(impl_->path, xdmf::default_path(impl_->path));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hfdem-solve: warning: %s\n", e.what());
  }
}

Model read_restart(const std::string& path, RunOptions& o) {
  using namespace schema;
  h5::Handle f = h5::open_read(path);
  const hid_t r = f.id();
  check_kind(r, path, kResultsKind, kResultsVersion, "results");
  if (h5::exists(r, kSummary)) {
    h5::Handle s = h5::open_group(r, kSummary, path);
    const std::string status = h5::has_attr(s.id(), "status") ? h5::get_string(s.id(), "status", path) : "";
    if (status != "interrupted")
      throw Error(path + ": --restart: the run ended with status '" + status + "', nothing to continue");
  }
  Model m = read_results_model(r, path);
  h5::Handle s = h5::open_group(r, kSeries, path);
  const long long n = h5::get_int(s.id(), "count", path);
  if (n < 1) throw Error(path + ": --restart: no outputs to continue from");
  char name[32];
  std::snprintf(name, sizeof name, "%06lld", n - 1);
  h5::Handle g = h5::open_group(s.id(), name, path + ": /series");
  const std::string where = path + ": /series/" + name;
  o.restart_path = path;
  o.restart_time = h5::get_double(g.id(), "time", where);
  o.restart_step = h5::get_int(g.id(), "step", where);
  o.restart_next_output = h5::get_double(g.id(), "next_output", where);
  for (const char* fld : {kPorePressure, kFracturePressure, kDisplacementX, kDisplacementY, kVelocityX, kVelocityY,
                          kDamage, kBreakTime, kBreakMode, kSlip, kJointWork, kJointShift, kFractureFluid, kQuasiStatic,
                          kEnergyState, kEnergyTriangles, kEnergyJoints})
    if (h5::exists(g.id(), fld)) o.restart_fields[fld] = h5::read<double>(g.id(), fld, where);
  return m;
}

}  // namespace hfdem
