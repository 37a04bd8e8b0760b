// Checkpoints: everything a run needs to continue bitwise as if it had never stopped.
//
// Layout of DIR/checkpoint_NNNNN.h5 (the snapshot layout, hybridsph/io/snapshot.hpp, written
// with the same parallel HDF5 machinery, .tmp then rename):
//   attributes on "/":  time, step, dimension, then "checkpoint.*": the format version, the
//                       case (its YAML text, source name and --set overrides) and the loop
//                       state as JSON text (doubles as exact 17-digit numbers)
//   group "/fluid", "/wall": every particle array the run holds, in full precision, by name
//                       (position, velocity, mass, acceleration, a_prev, density, ...; vectors
//                       zero-padded to 3 components), rows in global-id order
// A restart on any number of ranks reads one block of rows per rank (collective parallel
// HDF5) and migrates each particle to its owner.
#pragma once

#include "hybridsph/io/snapshot.hpp"

#include <mpi.h>

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace hybridsph {

/// The format this build writes and reads (an attribute of every checkpoint).
inline constexpr std::int64_t kCheckpointVersion = 1;

/// DIR/checkpoint_NNNNN.h5.
std::filesystem::path checkpoint_path(const std::filesystem::path& dir, int index);

/// Writes DIR/checkpoint_NNNNN.h5 (index = info.index). Collective over `comm`, errors alike on
/// every rank (write_snapshot's rules); no .tmp left behind.
std::filesystem::path write_checkpoint(MPI_Comm comm, const std::filesystem::path& dir,
                                       const SnapshotInfo& info,
                                       const std::vector<SnapshotGroup>& groups);

/// One group of a checkpoint as one rank read it: its block of rows, in id order.
struct CheckpointGroup {
  std::string name;
  std::int64_t global_count = 0;
  std::int64_t first_row = 0;  ///< the global row of this rank's first (rows are in id order)
  std::vector<std::int64_t> id;
  std::vector<std::string> names;           ///< datasets other than id and rank
  std::vector<int> ncomp;                   ///< parallel to names
  std::vector<std::vector<double>> fields;  ///< parallel to names, rows x ncomp
  const std::vector<double>* field(const std::string& name) const;
};

struct CheckpointData {
  std::map<std::string, SnapshotAttribute::Value> attributes;  ///< every root attribute
  std::vector<CheckpointGroup> groups;                         ///< fluid, then wall if any
};

/// The text attribute `name` of `attributes`; empty if it is missing or not a text.
inline std::string text_attribute(const std::map<std::string, SnapshotAttribute::Value>& attributes,
                                  const std::string& name) {
  const auto it = attributes.find(name);
  const auto* text = it != attributes.end() ? std::get_if<std::string>(&it->second) : nullptr;
  return text ? *text : std::string();
}

/// The root attributes only (serial, any rank): what main() needs to rebuild the case.
/// Throws std::runtime_error when the file is missing or is not a checkpoint of this format.
std::map<std::string, SnapshotAttribute::Value> read_checkpoint_attributes(
    const std::filesystem::path& file);

/// Collective: rank r reads rows [r N / P, (r + 1) N / P) of every group. Errors are thrown
/// alike on every rank (CollectiveError).
CheckpointData read_checkpoint(MPI_Comm comm, const std::filesystem::path& file);

}  // namespace hybridsph
