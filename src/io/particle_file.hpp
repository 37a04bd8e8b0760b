// One HDF5 file of particle groups written collectively (the snapshot writer's machinery):
// input checked on every rank, room on the disk checked, the file written under FILE.tmp with
// parallel HDF5, one group at a time (its rows redistributed to id order, written, freed), and
// renamed into place. Snapshots and
// checkpoints (checkpoint.hpp) share it. Private to src/io/.
#pragma once

#include "hybridsph/io/snapshot.hpp"

#include <mpi.h>

#include <filesystem>
#include <vector>

namespace hybridsph::io {

/// Collective. Errors throw CollectiveError (or std::runtime_error) alike on every rank; no
/// FILE.tmp is left behind.
void write_particle_file(MPI_Comm comm, const std::filesystem::path& dir,
                         const std::filesystem::path& file, const SnapshotInfo& info,
                         const std::vector<SnapshotGroup>& groups);

}  // namespace hybridsph::io
