// HDF5 helpers (see h5file.hpp).
#include "h5file.hpp"

#include <cstdint>
#include <cstdio>
#include <cstring>

namespace hfdem::h5 {

void Handle::close() {
  if (id_ < 0) return;
  switch (H5Iget_type(id_)) {
    case H5I_FILE: H5Fclose(id_); break;
    case H5I_GROUP: H5Gclose(id_); break;
    case H5I_DATASET: H5Dclose(id_); break;
    case H5I_DATASPACE: H5Sclose(id_); break;
    case H5I_ATTR: H5Aclose(id_); break;
    case H5I_DATATYPE: H5Tclose(id_); break;
    default: break;
  }
  id_ = -1;
}

void quiet() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

Handle open_read(const std::string& path) {
  quiet();
  if (H5Fis_hdf5(path.c_str()) <= 0) {
    FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) throw Error(path + ": cannot open file");
    std::fclose(f);
    throw Error(path + ": not an HDF5 file (or truncated)");
  }
  hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (id < 0) throw Error(path + ": cannot open HDF5 file (truncated or corrupt?)");
  return Handle(id);
}

Handle create(const std::string& path) {
  quiet();
  hid_t id = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (id < 0) throw Error(path + ": cannot create HDF5 file");
  return Handle(id);
}

bool exists(hid_t loc, const std::string& name) {
  // Check each path component so that a missing parent is not an error.
  std::size_t pos = 0;
  while (true) {
    pos = name.find('/', pos + 1);
    const std::string part = name.substr(0, pos);
    if (H5Lexists(loc, part.c_str(), H5P_DEFAULT) <= 0) return false;
    if (pos == std::string::npos) return true;
  }
}

Handle open_group(hid_t loc, const std::string& name, const std::string& file) {
  if (!exists(loc, name)) throw Error(file + ": missing group /" + name);
  hid_t id = H5Gopen2(loc, name.c_str(), H5P_DEFAULT);
  if (id < 0) throw Error(file + ": cannot open group /" + name);
  return Handle(id);
}

Handle create_group(hid_t loc, const std::string& name) {
  hid_t id = H5Gcreate2(loc, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (id < 0) throw Error("cannot create HDF5 group " + name);
  return Handle(id);
}

void flush(hid_t file) { H5Fflush(file, H5F_SCOPE_GLOBAL); }

namespace {
template <class T>
hid_t mem_type();
template <>
hid_t mem_type<double>() { return H5T_NATIVE_DOUBLE; }
template <>
hid_t mem_type<std::int32_t>() { return H5T_NATIVE_INT32; }
template <>
hid_t mem_type<std::int8_t>() { return H5T_NATIVE_INT8; }
}  // namespace

template <class T>
void write(hid_t loc, const std::string& name, const std::vector<T>& v) {
  hsize_t n = v.size();
  Handle space(H5Screate_simple(1, &n, nullptr));
  Handle ds(H5Dcreate2(loc, name.c_str(), mem_type<T>(), space.id(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  if (!ds.valid()) throw Error("cannot create dataset " + name);
  if (n > 0 && H5Dwrite(ds.id(), mem_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0)
    throw Error("cannot write dataset " + name);
}

template <class T>
std::vector<T> read(hid_t loc, const std::string& name, const std::string& file) {
  if (!exists(loc, name)) throw Error(file + ": missing dataset " + name);
  Handle ds(H5Dopen2(loc, name.c_str(), H5P_DEFAULT));
  if (!ds.valid()) throw Error(file + ": cannot open dataset " + name);
  Handle space(H5Dget_space(ds.id()));
  if (H5Sget_simple_extent_ndims(space.id()) != 1) throw Error(file + ": dataset " + name + " is not 1D");
  hsize_t n = 0;
  H5Sget_simple_extent_dims(space.id(), &n, nullptr);
  std::vector<T> v(n);
  if (n > 0 && H5Dread(ds.id(), mem_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0)
    throw Error(file + ": cannot read dataset " + name + " (truncated file?)");
  return v;
}

template void write<double>(hid_t, const std::string&, const std::vector<double>&);
template void write<std::int32_t>(hid_t, const std::string&, const std::vector<std::int32_t>&);
template void write<std::int8_t>(hid_t, const std::string&, const std::vector<std::int8_t>&);
template std::vector<double> read<double>(hid_t, const std::string&, const std::string&);
template std::vector<std::int32_t> read<std::int32_t>(hid_t, const std::string&, const std::string&);
template std::vector<std::int8_t> read<std::int8_t>(hid_t, const std::string&, const std::string&);

namespace {
void put_attr(hid_t loc, const std::string& name, hid_t type, const void* v) {
  if (H5Aexists(loc, name.c_str()) > 0) H5Adelete(loc, name.c_str());
  Handle space(H5Screate(H5S_SCALAR));
  Handle a(H5Acreate2(loc, name.c_str(), type, space.id(), H5P_DEFAULT, H5P_DEFAULT));
  if (!a.valid() || H5Awrite(a.id(), type, v) < 0) throw Error("cannot write attribute " + name);
}
Handle get_attr(hid_t loc, const std::string& name, const std::string& file) {
  if (H5Aexists(loc, name.c_str()) <= 0) throw Error(file + ": missing attribute " + name);
  Handle a(H5Aopen(loc, name.c_str(), H5P_DEFAULT));
  if (!a.valid()) throw Error(file + ": cannot open attribute " + name);
  return a;
}
}  // namespace

void set_attr(hid_t loc, const std::string& name, double v) { put_attr(loc, name, H5T_NATIVE_DOUBLE, &v); }
void set_attr(hid_t loc, const std::string& name, long long v) { put_attr(loc, name, H5T_NATIVE_LLONG, &v); }
void set_attr(hid_t loc, const std::string& name, const std::string& v) {
  Handle t(H5Tcopy(H5T_C_S1));
  H5Tset_size(t.id(), v.size() + 1);
  H5Tset_strpad(t.id(), H5T_STR_NULLTERM);
  put_attr(loc, name, t.id(), v.c_str());
}
bool has_attr(hid_t loc, const std::string& name) { return H5Aexists(loc, name.c_str()) > 0; }
double get_double(hid_t loc, const std::string& name, const std::string& file) {
  Handle a = get_attr(loc, name, file);
  double v = 0;
  if (H5Aread(a.id(), H5T_NATIVE_DOUBLE, &v) < 0) throw Error(file + ": cannot read attribute " + name);
  return v;
}
long long get_int(hid_t loc, const std::string& name, const std::string& file) {
  Handle a = get_attr(loc, name, file);
  long long v = 0;
  if (H5Aread(a.id(), H5T_NATIVE_LLONG, &v) < 0) throw Error(file + ": cannot read attribute " + name);
  return v;
}
std::string get_string(hid_t loc, const std::string& name, const std::string& file) {
  Handle a = get_attr(loc, name, file);
  Handle t(H5Aget_type(a.id()));
  if (H5Tget_class(t.id()) != H5T_STRING) throw Error(file + ": attribute " + name + " is not a string");
  const std::size_t n = H5Tget_size(t.id());
  std::string s(n, '\0');
  Handle mt(H5Tcopy(H5T_C_S1));
  H5Tset_size(mt.id(), n);
  if (H5Aread(a.id(), mt.id(), s.data()) < 0) throw Error(file + ": cannot read attribute " + name);
  s.resize(std::strlen(s.c_str()));
  return s;
}

void copy(hid_t src, const std::string& name, hid_t dst) {
  if (H5Ocopy(src, name.c_str(), dst, name.c_str(), H5P_DEFAULT, H5P_DEFAULT) < 0)
    throw Error("cannot copy HDF5 object " + name);
}

}  // namespace hfdem::h5
