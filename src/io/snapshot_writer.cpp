// The snapshot writer: checks the input on every rank, redistributes each group to id order
// (redistribute.hpp), writes each rank's block as one hyperslab with collective parallel HDF5,
// then rank 0 renames the file into place and writes its XDMF descriptor (xdmf.hpp).
#include "hybridsph/io/snapshot.hpp"

#include "collective.hpp"
#include "hdf5_handles.hpp"
#include "hybridsph/io/xdmf.hpp"
#include "particle_file.hpp"
#include "redistribute.hpp"

#include <fmt/format.h>

#include <array>
#include <climits>
#include <set>
#include <system_error>

namespace hybridsph {
namespace {

namespace fs = std::filesystem;
using io::check;
using io::Hid;

// ---------------------------------------------------------------------------------------------
// Input checks
// ---------------------------------------------------------------------------------------------

/// Local problems of one group; empty when it is fine.
std::string check_group(const SnapshotGroup& group) {
  const std::string where = fmt::format("group '{}': ", group.name);
  if (!io::valid_name(group.name)) return where + "invalid group name";
  if (group.global_count < 0) return where + "negative global_count";
  std::set<std::string> names;
  bool has_position = false;
  for (const auto& field : group.fields) {
    if (!io::valid_name(field.name) || field.name == "id" || field.name == "rank")
      return fmt::format("{}invalid or reserved field name '{}'", where, field.name);
    if (!names.insert(field.name).second)
      return fmt::format("{}field '{}' repeated", where, field.name);
    if (field.ncomp != 1 && field.ncomp != 3)
      return fmt::format("{}field '{}' must have 1 or 3 components", where, field.name);
    if (field.data.size() != group.id.size() * static_cast<std::size_t>(field.ncomp))
      return fmt::format("{}field '{}' has {} values for {} rows", where, field.name,
                         field.data.size(), group.id.size());
    has_position = has_position || (field.name == "position" && field.ncomp == 3);
  }
  if (!has_position) return where + "a 'position' field with 3 components is required";
  for (const auto id : group.id)
    if (id < 0 || id >= group.global_count)
      return fmt::format("{}id {} outside [0, {})", where, id, group.global_count);
  const auto limit = static_cast<std::size_t>(INT_MAX / std::max(1, io::row_width(group)));
  if (group.id.size() > limit || static_cast<std::size_t>(group.global_count) > limit)
    return where + "too many rows for one MPI message";
  return {};
}

/// Local problems of the root attributes; empty when they are fine.
std::string check_attributes(const SnapshotInfo& info) {
  std::set<std::string> names{"time", "step", "dimension"};
  for (const auto& attribute : info.attributes)
    if (attribute.name.empty() || !names.insert(attribute.name).second)
      return fmt::format("attribute '{}' is empty, reserved or repeated", attribute.name);
  return {};
}

std::string text_of(const SnapshotAttribute::Value& value) {
  return std::visit([](const auto& v) { return fmt::format("{}", v); }, value);
}

/// What every rank must pass identically: group names, counts and field layouts, attributes.
std::string signature(const SnapshotInfo& info, const std::vector<SnapshotGroup>& groups) {
  std::string out;
  for (const auto& group : groups) {
    out += fmt::format("{}:{}", group.name, group.global_count);
    for (const auto& field : group.fields) out += fmt::format(",{}/{}", field.name, field.ncomp);
    out += ';';
  }
  for (const auto& attribute : info.attributes)
    out += fmt::format("@{}#{}={};", attribute.name, attribute.value.index(),
                       text_of(attribute.value));
  return out;
}

void check_input(MPI_Comm comm, const SnapshotInfo& info,
                 const std::vector<SnapshotGroup>& groups) {
  std::string error;
  std::set<std::string> names;
  for (const auto& group : groups) {
    if (error.empty()) error = check_group(group);
    if (error.empty() && !names.insert(group.name).second)
      error = fmt::format("group '{}' repeated", group.name);
  }
  if (error.empty()) error = check_attributes(info);
  const std::string mine = signature(info, groups);
  const bool same_as_root = io::broadcast_string(comm, mine) == mine;
  if (error.empty() && !same_as_root)
    error = "groups, counts, fields or attributes differ from rank 0's";
  io::agree(comm, error);
}

// ---------------------------------------------------------------------------------------------
// Parallel HDF5 writing
// ---------------------------------------------------------------------------------------------

/// One dataset of a group as this rank writes it: its hyperslab of rows.
struct Slab {
  std::int64_t global_rows = 0;
  io::Block block;
  int ncomp = 1;
};

void write_dataset(hid_t parent, const std::string& name, hid_t file_type, hid_t mem_type,
                   const Slab& slab, const void* data, hid_t dxpl, const std::string& where) {
  const std::string what = fmt::format("dataset '{}' in {}", name, where);
  const int ndims = slab.ncomp == 1 ? 1 : 2;
  const auto nc = static_cast<hsize_t>(slab.ncomp);
  const std::array<hsize_t, 2> dims{static_cast<hsize_t>(slab.global_rows), nc};
  const std::array<hsize_t, 2> start{static_cast<hsize_t>(slab.block.begin), 0};
  const std::array<hsize_t, 2> count{static_cast<hsize_t>(slab.block.count), nc};

  Hid file_space(H5Screate_simple(ndims, dims.data(), nullptr), H5Sclose,
                 "creating the file dataspace of " + what);
  Hid dataset(H5Dcreate2(parent, name.c_str(), file_type, file_space.get(), H5P_DEFAULT,
                         H5P_DEFAULT, H5P_DEFAULT),
              H5Dclose, "creating " + what);
  Hid mem_space(H5Screate_simple(ndims, count.data(), nullptr), H5Sclose,
                "creating the memory dataspace of " + what);
  if (slab.block.count > 0) {
    check(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(),
                              nullptr),
          "selecting this rank's rows of " + what);
  } else {  // this rank writes nothing but still takes part in the collective write
    check(H5Sselect_none(file_space.get()), "selecting no rows of " + what);
    check(H5Sselect_none(mem_space.get()), "selecting no memory rows of " + what);
  }
  static const std::int64_t nothing = 0;
  if (slab.global_rows > 0)  // an empty dataset has no storage to write to
    check(H5Dwrite(dataset.get(), mem_type, mem_space.get(), file_space.get(), dxpl,
                   data != nullptr ? data : &nothing),
          "writing " + what);
  dataset.close("closing " + what);
}

void write_group(hid_t file, const SnapshotGroup& group, const io::BlockRows& rows, hid_t dxpl,
                 const std::string& file_name) {
  const std::string where = fmt::format("group '/{}' of {}", group.name, file_name);
  Hid handle(H5Gcreate2(file, group.name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose,
             "creating " + where);
  Slab slab{group.global_count, rows.block, 1};
  for (std::size_t f = 0; f < group.fields.size(); ++f) {
    slab.ncomp = group.fields[f].ncomp;
    write_dataset(handle.get(), group.fields[f].name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, slab,
                  rows.fields[f].data(), dxpl, where);
  }
  slab.ncomp = 1;
  write_dataset(handle.get(), "id", H5T_STD_I64LE, H5T_NATIVE_INT64, slab, rows.id.data(), dxpl,
                where);
  write_dataset(handle.get(), "rank", H5T_STD_I32LE, H5T_NATIVE_INT32, slab, rows.rank.data(), dxpl,
                where);
  handle.close("closing " + where);
}

/// The file, group by group: each group is redistributed to id order, written and its rows
/// freed before the next (two groups' id-order copies never live at once: the snapshot was the
/// heap's peak of the 3D dam break, docs/benchmarks.md). A duplicated id throws on every rank
/// (agreed) before its group is written; the caller removes the file.
void write_hdf5(MPI_Comm comm, const fs::path& file, const SnapshotInfo& info,
                const std::vector<SnapshotGroup>& groups) {
  const std::string name = file.string();
  Hid fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "creating the file access list of " + name);
  check(H5Pset_fapl_mpio(fapl.get(), comm, MPI_INFO_NULL), "selecting MPI-IO for " + name);
  Hid handle(H5Fcreate(name.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose,
             "creating " + name);
  Hid dxpl(H5Pcreate(H5P_DATASET_XFER), H5Pclose, "creating the transfer list of " + name);
  check(H5Pset_dxpl_mpio(dxpl.get(), H5FD_MPIO_COLLECTIVE), "selecting collective I/O");

  const std::int32_t dimension = info.dimension;
  io::write_scalar(handle.get(), "time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &info.time, name);
  io::write_scalar(handle.get(), "step", H5T_STD_I64LE, H5T_NATIVE_INT64, &info.step, name);
  io::write_scalar(handle.get(), "dimension", H5T_STD_I32LE, H5T_NATIVE_INT32, &dimension, name);
  for (const auto& attribute : info.attributes)
    io::write_attribute(handle.get(), attribute.name, attribute.value, name);
  for (const auto& group : groups) {
    const io::BlockRows rows = io::redistribute(comm, group);
    io::agree(comm, rows.error);
    write_group(handle.get(), group, rows, dxpl.get(), name);
  }
  handle.close("closing " + name);
}

}  // namespace

namespace io {

void write_particle_file(MPI_Comm comm, const std::filesystem::path& dir,
                         const std::filesystem::path& file, const SnapshotInfo& info,
                         const std::vector<SnapshotGroup>& groups) {
  const bool root = io::comm_rank(comm) == 0;
  check_input(comm, info, groups);

  std::string error;
  std::error_code ec;
  if (root) fs::create_directories(dir, ec);
  io::broadcast_error(comm,
                      ec ? fmt::format("cannot create {}: {}", dir.string(), ec.message()) : "");

  fs::path tmp = file;
  tmp += ".tmp";
  // Room on the disk, checked before any HDF5 call: a write that fails on one rank inside a
  // collective HDF5 call would leave the others waiting in it.
  if (root) {
    double bytes = 65536.0;  // metadata, attributes
    for (const auto& attribute : info.attributes)
      if (const auto* text = std::get_if<std::string>(&attribute.value))
        bytes += static_cast<double>(text->size());
    for (const auto& group : groups) {
      int columns = 2;  // id, rank
      for (const auto& field : group.fields) columns += field.ncomp;
      bytes += 8.0 * columns * static_cast<double>(group.global_count);
    }
    const auto space = fs::space(dir, ec);
    if (!ec && static_cast<double>(space.available) < 1.1 * bytes)
      error = fmt::format("no room for {} on its disk ({:.3g} MB free, about {:.3g} MB needed)",
                          file.string(), static_cast<double>(space.available) / 1e6, bytes / 1e6);
  }
  io::broadcast_error(comm, error);
  try {
    write_hdf5(comm, tmp, info, groups);
  } catch (const std::exception&) {
    if (root) fs::remove(tmp, ec);
    throw;
  }
  MPI_Barrier(comm);  // every rank's data is in the closed file before it gets its real name

  if (root) {
    try {
      fs::rename(tmp, file);
    } catch (const std::exception& e) {
      error = e.what();
    }
  }
  io::broadcast_error(comm, error);
}

}  // namespace io

std::filesystem::path write_snapshot(MPI_Comm comm, const std::filesystem::path& dir,
                                     const SnapshotInfo& info,
                                     const std::vector<SnapshotGroup>& groups) {
  const fs::path file = dir / (snapshot_stem(info.index) + ".h5");
  io::write_particle_file(comm, dir, file, info, groups);
  std::string error;
  if (io::comm_rank(comm) == 0) {
    try {
      write_text_atomically(dir / (snapshot_stem(info.index) + ".xmf"),
                            snapshot_xdmf(info, groups));
    } catch (const std::exception& e) {
      error = e.what();
    }
  }
  io::broadcast_error(comm, error);
  return file;
}

}  // namespace hybridsph
