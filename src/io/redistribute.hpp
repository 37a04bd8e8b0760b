// Redistribution of one snapshot group to global-id order: rank r ends up with the ids
// [r*N/P, (r+1)*N/P), sorted, whatever rows it passed (MPI_Alltoall of the counts, then
// MPI_Alltoallv of ids and packed field values). Private to src/io/.
#pragma once

#include "hybridsph/io/snapshot.hpp"

#include <mpi.h>

#include <cstdint>
#include <string>
#include <vector>

namespace hybridsph::io {

/// The rows [begin, begin + count) of a group.
struct Block {
  std::int64_t begin = 0;
  std::int64_t count = 0;
};

/// One group's rows of this rank's block, in id order.
struct BlockRows {
  Block block;
  std::vector<std::int64_t> id;
  std::vector<std::int32_t> rank;           ///< the rank that owned the row when called
  std::vector<std::vector<double>> fields;  ///< parallel to SnapshotGroup::fields
  std::string error;                        ///< duplicated ids, found after the exchange
};

/// Values per row of `group`: the sum of its fields' components.
int row_width(const SnapshotGroup& group);

/// Collective. `group` must have passed the input checks (ids in range, sizes consistent). A
/// row count that does not add up to the block throws on every rank; a duplicated id is
/// returned in BlockRows::error (the caller agrees on it).
BlockRows redistribute(MPI_Comm comm, const SnapshotGroup& group);

}  // namespace hybridsph::io
