#include "hdf5_handles.hpp"

#include <fmt/format.h>

#include <array>
#include <cstdint>
#include <variant>
#include <vector>

namespace hybridsph::io {

void write_scalar(hid_t object, const std::string& name, hid_t file_type, hid_t mem_type,
                  const void* value, const std::string& file_name) {
  const std::string what = fmt::format("attribute '{}' of {}", name, file_name);
  Hid space(H5Screate(H5S_SCALAR), H5Sclose, "creating the dataspace of " + what);
  Hid attribute(H5Acreate2(object, name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                H5Aclose, "creating " + what);
  check(H5Awrite(attribute.get(), mem_type, value), "writing " + what);
  attribute.close("closing " + what);
}

void write_attribute(hid_t object, const std::string& name, const SnapshotAttribute::Value& value,
                     const std::string& file_name) {
  if (const auto* integer = std::get_if<std::int64_t>(&value))
    return write_scalar(object, name, H5T_STD_I64LE, H5T_NATIVE_INT64, integer, file_name);
  if (const auto* number = std::get_if<double>(&value))
    return write_scalar(object, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, number, file_name);
  const std::string what = fmt::format("attribute '{}' of {}", name, file_name);
  Hid space(H5Screate(H5S_SCALAR), H5Sclose, "creating the dataspace of " + what);
  Hid type(H5Tcopy(H5T_C_S1), H5Tclose, "creating the string type of " + what);
  check(H5Tset_size(type.get(), H5T_VARIABLE), "sizing the string type of " + what);
  check(H5Tset_cset(type.get(), H5T_CSET_UTF8), "setting the character set of " + what);
  Hid attribute(H5Acreate2(object, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                H5Aclose, "creating " + what);
  const char* text = std::get<std::string>(value).c_str();
  check(H5Awrite(attribute.get(), type.get(), &text), "writing " + what);
  attribute.close("closing " + what);
}

void read_attribute(hid_t object, const char* name, hid_t mem_type, void* value,
                    const std::string& file_name) {
  const std::string what = fmt::format("attribute '{}' of {}", name, file_name);
  Hid attribute(H5Aopen(object, name, H5P_DEFAULT), H5Aclose, "opening " + what);
  check(H5Aread(attribute.get(), mem_type, value), "reading " + what);
}

namespace {

herr_t collect_name(hid_t, const char* name, const H5A_info_t*, void* names) {
  static_cast<std::vector<std::string>*>(names)->emplace_back(name);
  return 0;
}

SnapshotAttribute::Value read_value(hid_t object, const std::string& name,
                                    const std::string& file_name) {
  const std::string what = fmt::format("attribute '{}' of {}", name, file_name);
  Hid attribute(H5Aopen(object, name.c_str(), H5P_DEFAULT), H5Aclose, "opening " + what);
  Hid type(H5Aget_type(attribute.get()), H5Tclose, "reading the type of " + what);
  Hid space(H5Aget_space(attribute.get()), H5Sclose, "reading the dataspace of " + what);
  if (H5Sget_simple_extent_npoints(space.get()) != 1)
    throw std::runtime_error("read_snapshot: " + what + " is not a scalar");
  switch (H5Tget_class(type.get())) {
    case H5T_INTEGER: {
      std::int64_t v = 0;
      check(H5Aread(attribute.get(), H5T_NATIVE_INT64, &v), "reading " + what);
      return v;
    }
    case H5T_FLOAT: {
      double v = 0.0;
      check(H5Aread(attribute.get(), H5T_NATIVE_DOUBLE, &v), "reading " + what);
      return v;
    }
    case H5T_STRING: {
      if (H5Tis_variable_str(type.get()) > 0) {
        Hid mem(H5Tcopy(H5T_C_S1), H5Tclose, "creating the string type of " + what);
        check(H5Tset_size(mem.get(), H5T_VARIABLE), "sizing the string type of " + what);
        check(H5Tset_cset(mem.get(), H5Tget_cset(type.get())),
              "setting the character set of " + what);
        char* text = nullptr;
        check(H5Aread(attribute.get(), mem.get(), &text), "reading " + what);
        std::string out = text != nullptr ? text : "";
        H5free_memory(text);
        return out;
      }
      std::vector<char> text(H5Tget_size(type.get()) + 1, '\0');
      check(H5Aread(attribute.get(), type.get(), text.data()), "reading " + what);
      return std::string(text.data());
    }
    default:
      throw std::runtime_error("read_snapshot: " + what + " is not a number or a string");
  }
}

}  // namespace

std::vector<SnapshotAttribute> read_attributes(hid_t object, const std::string& file_name) {
  std::vector<std::string> names;
  hsize_t index = 0;
  check(H5Aiterate2(object, H5_INDEX_NAME, H5_ITER_INC, &index, collect_name, &names),
        "listing the attributes of " + file_name);
  std::vector<SnapshotAttribute> out;
  for (auto& name : names) {
    SnapshotAttribute::Value value = read_value(object, name, file_name);
    out.push_back({std::move(name), std::move(value)});
  }
  return out;
}

}  // namespace hybridsph::io
