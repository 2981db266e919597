// Thin RAII layer over the HDF5 C API: files, groups, 1D datasets and scalar attributes.
#pragma once
#include <hdf5.h>

#include <string>
#include <vector>

#include "error.hpp"

namespace hfdem::h5 {

/// Owns one HDF5 identifier (file, group, dataset, ...).
class Handle {
 public:
  Handle() = default;
  explicit Handle(hid_t id) : id_(id) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& o) noexcept : id_(o.id_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      close();
      id_ = o.id_;
      o.id_ = -1;
    }
    return *this;
  }
  ~Handle() { close(); }
  hid_t id() const { return id_; }
  bool valid() const { return id_ >= 0; }
  void close();

 private:
  hid_t id_ = -1;
};

/// A file opened for reading; errors name `path`.
Handle open_read(const std::string& path);
/// A new file (truncating).
Handle create(const std::string& path);
Handle open_group(hid_t loc, const std::string& name, const std::string& file);
Handle create_group(hid_t loc, const std::string& name);
bool exists(hid_t loc, const std::string& name);
void flush(hid_t file);

template <class T>
void write(hid_t loc, const std::string& name, const std::vector<T>& v);
/// Reads a 1D dataset; `file` is for the error message.
template <class T>
std::vector<T> read(hid_t loc, const std::string& name, const std::string& file);

void set_attr(hid_t loc, const std::string& name, double v);
void set_attr(hid_t loc, const std::string& name, long long v);
void set_attr(hid_t loc, const std::string& name, const std::string& v);
double get_double(hid_t loc, const std::string& name, const std::string& file);
long long get_int(hid_t loc, const std::string& name, const std::string& file);
std::string get_string(hid_t loc, const std::string& name, const std::string& file);
bool has_attr(hid_t loc, const std::string& name);

/// Copies object `name` of `src` into `dst` (same name).
void copy(hid_t src, const std::string& name, hid_t dst);

/// Silences HDF5's own error stack printing (we report our own line).
void quiet();

}  // namespace hfdem::h5
