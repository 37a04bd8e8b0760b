#pragma once

// What proves a checkpoint whole before a restart trusts it: a digest of every dataset and of
// the texts the restart reads, stored when the file is written and recomputed when it is read,
// and checks of the values themselves (ids, finiteness, ranges).

#include "hybridsph/io/checkpoint.hpp"

#include <mpi.h>

#include <map>
#include <string>
#include <vector>

namespace hybridsph::io {

/// The root attributes whose texts the digests cover (the case and the loop state).
inline const std::vector<std::string> kDigestedAttributes{
    "checkpoint.case_yaml", "checkpoint.case_overrides", "checkpoint.state", "checkpoint.run_id",
    "checkpoint.case_hash"};

/// The digests of the groups' datasets ("fluid/id", "fluid/velocity", ...) and of the digested
/// attributes among `attributes` ("attributes"), as a JSON text to store as the attribute
/// checkpoint.digests. Collective; a row's digest does not depend on which rank holds it, so
/// neither does the result.
std::string checkpoint_digests(MPI_Comm comm, const std::vector<SnapshotGroup>& groups,
                               const std::vector<SnapshotAttribute>& attributes);

/// Why the checkpoint read is not whole (empty: it is), alike on every rank (collective): its
/// digests differ from the stored ones, its ids are not the rows 0..n-1 in order, a value is
/// not finite, a mass or a density is not positive. A checkpoint without stored digests (an
/// older one) is checked on its values only.
std::string checkpoint_damage(MPI_Comm comm, const CheckpointData& data);

}  // namespace hybridsph::io
