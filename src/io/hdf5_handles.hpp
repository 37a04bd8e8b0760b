// HDF5 primitives shared by the snapshot writer and reader: owned identifiers, error checks,
// scalar attributes. Private to src/io/.
#pragma once

#include "hybridsph/io/snapshot.hpp"

#include <hdf5.h>

#include <stdexcept>
#include <string>
#include <utility>

namespace hybridsph::io {

inline void check(herr_t status, const std::string& what) {
  if (status < 0) throw std::runtime_error("HDF5 error: " + what + " failed");
}

/// Owns one HDF5 identifier. `close()` reports errors; the destructor (used while unwinding)
/// closes silently.
class Hid {
 public:
  using Closer = herr_t (*)(hid_t);
  Hid(hid_t id, Closer closer, const std::string& what) : id_(id), closer_(closer) {
    if (id_ < 0) throw std::runtime_error("HDF5 error: " + what + " failed");
  }
  Hid(const Hid&) = delete;
  Hid& operator=(const Hid&) = delete;
  ~Hid() {
    if (id_ >= 0) closer_(id_);
  }
  hid_t get() const { return id_; }
  void close(const std::string& what) { check(closer_(std::exchange(id_, -1)), what); }

 private:
  hid_t id_;
  Closer closer_;
};

/// Silences HDF5's error stack printing while it lives (the messages thrown say what failed).
class QuietHdf5 {
 public:
  QuietHdf5() {
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  QuietHdf5(const QuietHdf5&) = delete;
  QuietHdf5& operator=(const QuietHdf5&) = delete;
  ~QuietHdf5() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

/// A usable group, field or dataset name: not empty, no '/', not "." or "..".
inline bool valid_name(const std::string& name) {
  return !name.empty() && name.find('/') == std::string::npos && name != "." && name != "..";
}

/// Writes one scalar attribute of `object`: `value` in `mem_type`, stored as `file_type`.
void write_scalar(hid_t object, const std::string& name, hid_t file_type, hid_t mem_type,
                  const void* value, const std::string& file_name);

/// Writes one scalar attribute of `object` (integers as int64, numbers as double, texts as
/// variable-length UTF-8 strings); `file_name` names the file in messages.
void write_attribute(hid_t object, const std::string& name, const SnapshotAttribute::Value& value,
                     const std::string& file_name);

/// Reads one scalar attribute of `object` into `mem_type`.
void read_attribute(hid_t object, const char* name, hid_t mem_type, void* value,
                    const std::string& file_name);

/// Reads every scalar attribute of `object`, as write_attribute() stores them.
std::vector<SnapshotAttribute> read_attributes(hid_t object, const std::string& file_name);

}  // namespace hybridsph::io
