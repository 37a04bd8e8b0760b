// The snapshot reader (serial): one group of a file, rows in id order as the writer left them.
#include "hybridsph/io/reader.hpp"

#include "hdf5_handles.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <stdexcept>

namespace hybridsph {
namespace {

namespace fs = std::filesystem;
using io::check;
using io::Hid;

std::string link_name(hid_t group, hsize_t index, const std::string& where) {
  const ssize_t length =
      H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, index, nullptr, 0, H5P_DEFAULT);
  if (length < 0) throw std::runtime_error("HDF5 error: listing the datasets of " + where);
  std::string name(static_cast<std::size_t>(length) + 1, '\0');
  if (H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, index, name.data(), name.size(),
                         H5P_DEFAULT) < 0)
    throw std::runtime_error("HDF5 error: listing the datasets of " + where);
  name.resize(static_cast<std::size_t>(length));
  return name;
}

/// Reads a 1-D or N x k dataset as doubles; returns its row count and sets `ncomp`.
std::int64_t read_dataset(hid_t group, const std::string& name, std::vector<double>& data,
                          int& ncomp, const std::string& where) {
  const std::string what = fmt::format("dataset '{}' of {}", name, where);
  Hid dataset(H5Dopen2(group, name.c_str(), H5P_DEFAULT), H5Dclose, "opening " + what);
  Hid space(H5Dget_space(dataset.get()), H5Sclose, "reading the dataspace of " + what);
  std::array<hsize_t, 2> dims{0, 1};
  const int ndims = H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  if (ndims != 1 && ndims != 2)
    throw std::runtime_error("read_snapshot: " + what + " is not a 1-D or 2-D dataset");
  ncomp = static_cast<int>(dims[1]);
  data.resize(static_cast<std::size_t>(dims[0] * dims[1]));
  if (!data.empty())
    check(H5Dread(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()),
          "reading " + what);
  return static_cast<std::int64_t>(dims[0]);
}

}  // namespace

const std::vector<double>& SnapshotData::field(const std::string& name) const {
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end()) throw std::out_of_range("snapshot has no field '" + name + "'");
  return fields[static_cast<std::size_t>(it - names.begin())];
}

SnapshotData read_snapshot(const std::filesystem::path& file, const std::string& group) {
  const std::string name = file.string();
  if (!fs::is_regular_file(file)) throw std::runtime_error("read_snapshot: no file " + name);
  Hid handle(H5Fopen(name.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose, "opening " + name);
  SnapshotData out;
  io::read_attribute(handle.get(), "time", H5T_NATIVE_DOUBLE, &out.time, name);
  io::read_attribute(handle.get(), "step", H5T_NATIVE_INT64, &out.step, name);
  io::read_attribute(handle.get(), "dimension", H5T_NATIVE_INT, &out.dimension, name);
  for (auto& attribute : io::read_attributes(handle.get(), name))
    out.attributes.emplace(std::move(attribute.name), std::move(attribute.value));

  const std::string where = fmt::format("group '/{}' of {}", group, name);
  if (!io::valid_name(group) || H5Lexists(handle.get(), group.c_str(), H5P_DEFAULT) <= 0)
    throw std::runtime_error("read_snapshot: there is no " + where);
  Hid handle_group(H5Gopen2(handle.get(), group.c_str(), H5P_DEFAULT), H5Gclose,
                   "opening " + where);
  H5G_info_t info{};
  check(H5Gget_info(handle_group.get(), &info), "listing " + where);
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    out.names.push_back(link_name(handle_group.get(), i, where));
    out.fields.emplace_back();
    out.ncomp.push_back(1);
    const std::int64_t rows = read_dataset(handle_group.get(), out.names.back(), out.fields.back(),
                                           out.ncomp.back(), where);
    if (i > 0 && rows != out.count)
      throw std::runtime_error("read_snapshot: datasets of " + where + " differ in length");
    out.count = rows;
  }
  return out;
}

}  // namespace hybridsph
