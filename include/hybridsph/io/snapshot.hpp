// The snapshot writer: one HDF5 file per output time, written collectively with parallel HDF5
// (each rank one hyperslab of rows), with an XDMF descriptor beside it (hybridsph/io/xdmf.hpp).
//
// Layout of DIR/snapshot_NNNNN.h5:
//   attributes on "/":  time (double), step (int64), dimension (int32), then the run's
//                       attributes (SnapshotInfo::attributes: the method and its resolved
//                       parameters, hybridsph/io/run_attributes.hpp)
//   group "/fluid":     position (N x 3, zero-padded below 3D), velocity (N x 3), id (int64),
//                       rank (int32), and one dataset per extra field (N or N x 3)
//   group "/wall":      the same for boundary particles (absent when the scene has no walls)
// Rows are in global-id order (id = 0 .. N-1 within each group), so files written with
// different rank counts compare directly. The columns a run writes come from one table,
// hybridsph/io/fields.hpp.
#pragma once

#include <mpi.h>

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

namespace hybridsph {

/// An error every rank of the communicator throws alike (e.g. a snapshot that cannot be
/// written): rank 0 reports it once, and no rank is left waiting in a collective call.
class CollectiveError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One particle field as this rank holds it: `ncomp` values per local row (1 or 3).
struct SnapshotField {
  std::string name;
  int ncomp = 1;
  std::vector<double> data;  ///< local rows x ncomp, row-major
};

/// One kind of particle ("fluid", "wall"). `id` are global ids in [0, global_count); each rank
/// passes the rows it owns, in any order. `position` (3 components) is required in fields.
struct SnapshotGroup {
  std::string name;
  std::int64_t global_count = 0;
  std::vector<std::int64_t> id;
  std::vector<SnapshotField> fields;
};

/// One scalar attribute of the file's root: an integer, a number or a text.
struct SnapshotAttribute {
  using Value = std::variant<std::int64_t, double, std::string>;
  std::string name;
  Value value;
};

struct SnapshotInfo {
  int index = 0;  ///< NNNNN in the file name
  double time = 0.0;
  std::int64_t step = 0;
  int dimension = 3;
  /// Further attributes of "/" (names other than time, step and dimension, each once), the
  /// same on every rank.
  std::vector<SnapshotAttribute> attributes = {};
  /// The rows of its fluid group, for series.xmf (fluid removed through an open side changes
  /// them between snapshots); -1: those of the groups write_series() is given.
  std::int64_t fluid_count = -1;
};

/// Writes DIR/snapshot_NNNNN.h5 and DIR/snapshot_NNNNN.xmf. Collective over `comm`. The HDF5
/// file is written under a temporary name and renamed, so a crash never leaves a half file.
/// Returns the path of the .h5 file. Every rank must pass the same groups (names, counts,
/// fields in the same order) and attributes; invalid input (ids out of range, missing or
/// passed twice, wrong field sizes) and I/O errors throw std::runtime_error, input errors on
/// every rank.
std::filesystem::path write_snapshot(MPI_Comm comm, const std::filesystem::path& dir,
                                     const SnapshotInfo& info,
                                     const std::vector<SnapshotGroup>& groups);

}  // namespace hybridsph
