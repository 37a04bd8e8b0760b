// Checkpoints (hybridsph/io/checkpoint.hpp): written with the snapshot writer's machinery
// (particle_file.hpp), read back in blocks of rows with collective parallel HDF5.
#include "hybridsph/io/checkpoint.hpp"

#include "collective.hpp"
#include "hdf5_handles.hpp"
#include "hybridsph/io/xdmf.hpp"
#include "particle_file.hpp"

#include <fmt/format.h>

#include <hdf5.h>

#include <algorithm>
#include <array>
#include <climits>

namespace hybridsph {
namespace {

namespace fs = std::filesystem;
using io::check;
using io::Hid;
using io::QuietHdf5;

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

/// Rows [begin, begin + count) of a 1-D or N x k dataset, as `mem_type`; every rank of the
/// file's communicator calls it (collective transfer).
template <class T>
std::vector<T> read_block(hid_t group, const std::string& name, hid_t mem_type, std::int64_t begin,
                          std::int64_t count, std::int64_t rows, int& ncomp, hid_t dxpl,
                          const std::string& where) {
  const std::string what = fmt::format("dataset '{}' of {}", name, where);
  Hid dataset(H5Dopen2(group, name.c_str(), H5P_DEFAULT), H5Dclose, "opening " + what);
  Hid space(H5Dget_space(dataset.get()), H5Sclose, "reading the dataspace of " + what);
  std::array<hsize_t, 2> dims{0, 1};
  const int ndims = H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  if (ndims != 1 && ndims != 2)
    throw std::runtime_error("read_checkpoint: " + what + " is not a 1-D or 2-D dataset");
  if (static_cast<std::int64_t>(dims[0]) != rows)
    throw std::runtime_error(
        fmt::format("read_checkpoint: {} has {} rows, expected {}", what, dims[0], rows));
  ncomp = static_cast<int>(dims[1]);
  const std::array<hsize_t, 2> start{static_cast<hsize_t>(begin), 0};
  const std::array<hsize_t, 2> counts{static_cast<hsize_t>(count), dims[1]};
  std::vector<T> data(static_cast<std::size_t>(count) * dims[1]);
  Hid mem_space(H5Screate_simple(ndims, counts.data(), nullptr), H5Sclose,
                "creating the memory dataspace of " + what);
  if (count > 0) {
    check(H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start.data(), nullptr, counts.data(),
                              nullptr),
          "selecting this rank's rows of " + what);
  } else {
    check(H5Sselect_none(space.get()), "selecting no rows of " + what);
    check(H5Sselect_none(mem_space.get()), "selecting no memory rows of " + what);
  }
  static T nothing{};
  if (rows > 0)
    check(H5Dread(dataset.get(), mem_type, mem_space.get(), space.get(), dxpl,
                  data.empty() ? &nothing : data.data()),
          "reading " + what);
  return data;
}

/// Throws CollectiveError on every rank when any rank has an error (the lowest rank's words
/// when it is this rank's, else a pointer to it).
void agree_read(MPI_Comm comm, const std::string& error) {
  const int me = io::comm_rank(comm);
  const int mine = error.empty() ? INT_MAX : me;
  int first = INT_MAX;
  MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, comm);
  if (first == INT_MAX) return;
  const std::string text = io::broadcast_string(comm, me == 0 ? error : std::string());
  if (first == 0) throw CollectiveError(text);
  throw CollectiveError(error.empty() ? fmt::format("rank {} could not read the checkpoint", first)
                                      : error);
}

}  // namespace

fs::path checkpoint_path(const fs::path& dir, int index) {
  return dir / fmt::format("checkpoint_{:05d}.h5", index);
}

fs::path write_checkpoint(MPI_Comm comm, const fs::path& dir, const SnapshotInfo& info,
                          const std::vector<SnapshotGroup>& groups) {
  const fs::path file = checkpoint_path(dir, info.index);
  io::write_particle_file(comm, dir, file, info, groups);
  return file;
}

const std::vector<double>* CheckpointGroup::field(const std::string& wanted) const {
  const auto it = std::find(names.begin(), names.end(), wanted);
  return it == names.end() ? nullptr : &fields[static_cast<std::size_t>(it - names.begin())];
}

std::map<std::string, SnapshotAttribute::Value> read_checkpoint_attributes(const fs::path& file) {
  const std::string name = file.string();
  std::error_code ec;
  if (fs::is_directory(file, ec))
    throw std::runtime_error(name +
                             ": a folder, not a checkpoint (restart from a "
                             "checkpoint_NNNNN.h5 in it)");
  if (!fs::exists(file, ec)) throw std::runtime_error(name + ": no such file");
  if (!fs::is_regular_file(file, ec)) throw std::runtime_error(name + ": not a regular file");
  // A file that is not HDF5 is an input error, not HDF5's stack of messages.
  if (H5Fis_hdf5(name.c_str()) <= 0) throw std::runtime_error(name + ": not an HDF5 file");
  std::map<std::string, SnapshotAttribute::Value> out;
  {
    const QuietHdf5 quiet;
    Hid handle(H5Fopen(name.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose, "opening " + name);
    for (auto& attribute : io::read_attributes(handle.get(), name))
      out.emplace(std::move(attribute.name), std::move(attribute.value));
  }
  const auto version = out.find("checkpoint.version");
  if (version == out.end())
    throw std::runtime_error(name +
                             ": not a hybridsph checkpoint (a snapshot cannot restart a "
                             "run: restart from a checkpoint_NNNNN.h5)");
  if (version->second != SnapshotAttribute::Value(kCheckpointVersion))
    throw std::runtime_error(
        fmt::format("{}: checkpoint format {} (this build reads {})", name,
                    std::visit([](const auto& v) { return fmt::format("{}", v); }, version->second),
                    kCheckpointVersion));
  return out;
}

CheckpointData read_checkpoint(MPI_Comm comm, const fs::path& file) {
  const int rank = io::comm_rank(comm), size = io::comm_size(comm);
  CheckpointData out;
  std::string error;
  try {
    out.attributes = read_checkpoint_attributes(file);
  } catch (const std::exception& e) {
    error = e.what();
  }
  agree_read(comm, error);
  const std::string name = file.string();
  try {
    // A damaged file is reported once, as the error agreed below, not as HDF5's error stacks.
    const QuietHdf5 quiet;
    Hid fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "creating the file access list of " + name);
    check(H5Pset_fapl_mpio(fapl.get(), comm, MPI_INFO_NULL), "selecting MPI-IO for " + name);
    Hid handle(H5Fopen(name.c_str(), H5F_ACC_RDONLY, fapl.get()), H5Fclose, "opening " + name);
    Hid dxpl(H5Pcreate(H5P_DATASET_XFER), H5Pclose, "creating the transfer list of " + name);
    check(H5Pset_dxpl_mpio(dxpl.get(), H5FD_MPIO_COLLECTIVE), "selecting collective I/O");
    for (const char* group_name : {"fluid", "wall"}) {
      if (H5Lexists(handle.get(), group_name, H5P_DEFAULT) <= 0) continue;
      const std::string where = fmt::format("group '/{}' of {}", group_name, name);
      Hid group(H5Gopen2(handle.get(), group_name, H5P_DEFAULT), H5Gclose, "opening " + where);
      CheckpointGroup g;
      g.name = group_name;
      {
        Hid dataset(H5Dopen2(group.get(), "id", H5P_DEFAULT), H5Dclose,
                    "opening the ids of " + where);
        Hid space(H5Dget_space(dataset.get()), H5Sclose, "reading the ids' dataspace of " + where);
        hsize_t n = 0;
        if (H5Sget_simple_extent_dims(space.get(), &n, nullptr) != 1)
          throw std::runtime_error("read_checkpoint: the ids of " + where + " are not 1-D");
        g.global_count = static_cast<std::int64_t>(n);
      }
      const std::int64_t begin = g.global_count * rank / size;
      const std::int64_t count = g.global_count * (rank + 1) / size - begin;
      g.first_row = begin;
      int ncomp = 1;
      g.id = read_block<std::int64_t>(group.get(), "id", H5T_NATIVE_INT64, begin, count,
                                      g.global_count, ncomp, dxpl.get(), where);
      H5G_info_t info{};
      check(H5Gget_info(group.get(), &info), "listing " + where);
      for (hsize_t i = 0; i < info.nlinks; ++i) {
        const std::string field = link_name(group.get(), i, where);
        if (field == "id" || field == "rank") continue;
        g.names.push_back(field);
        g.fields.push_back(read_block<double>(group.get(), field, H5T_NATIVE_DOUBLE, begin, count,
                                              g.global_count, ncomp, dxpl.get(), where));
        g.ncomp.push_back(ncomp);
      }
      out.groups.push_back(std::move(g));
    }
    handle.close("closing " + name);
  } catch (const std::exception& e) {
    error = e.what();
  }
  agree_read(comm, error);
  return out;
}

}  // namespace hybridsph
