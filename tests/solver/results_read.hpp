// Reading outputs of a results file in tests.
#pragma once
#include <cstdio>
#include <string>
#include <vector>

#include "h5file.hpp"
#include "schema.hpp"

namespace hfdem::test {
inline long long output_count(const std::string& path) {
  h5::Handle f = h5::open_read(path);
  h5::Handle s = h5::open_group(f.id(), schema::kSeries, path);
  return h5::get_int(s.id(), "count", path);
}
/// Field `name` of output `i` (negative: from the end).
inline std::vector<double> output_field(const std::string& path, long long i, const char* name) {
  h5::Handle f = h5::open_read(path);
  h5::Handle s = h5::open_group(f.id(), schema::kSeries, path);
  if (i < 0) i += h5::get_int(s.id(), "count", path);
  char g[32];
  std::snprintf(g, sizeof g, "%06lld", i);
  h5::Handle grp = h5::open_group(s.id(), g, path);
  return h5::read<double>(grp.id(), name, path);
}
inline double summary_value(const std::string& path, const char* name) {
  h5::Handle f = h5::open_read(path);
  h5::Handle s = h5::open_group(f.id(), schema::kSummary, path);
  return h5::get_double(s.id(), name, path);
}
inline double output_time(const std::string& path, long long i) {
  h5::Handle f = h5::open_read(path);
  h5::Handle s = h5::open_group(f.id(), schema::kSeries, path);
  char g[32];
  std::snprintf(g, sizeof g, "%06lld", i);
  h5::Handle grp = h5::open_group(s.id(), g, path);
  return h5::get_double(grp.id(), "time", path);
}
}  // namespace hfdem::test
