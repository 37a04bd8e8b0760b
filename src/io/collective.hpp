// Agreement between the ranks of a collective snapshot write: an error found on any rank is
// thrown on every rank, so that no rank is left waiting in a collective call the others never
// reach. Private to src/io/.
#pragma once

#include <mpi.h>

#include <string>

namespace hybridsph::io {

int comm_rank(MPI_Comm comm);
int comm_size(MPI_Comm comm);

/// Collective: throws CollectiveError on every rank when any rank has a non-empty `error`,
/// naming the lowest such rank.
void agree(MPI_Comm comm, const std::string& error);

/// Collective: the `error` of the lowest rank whose `error` is not empty, on every rank (empty
/// when none has one).
std::string first_error(MPI_Comm comm, const std::string& error);

/// Collective: rank 0's `error` (empty on success) thrown on every rank.
void broadcast_error(MPI_Comm comm, std::string error);

/// Collective: rank 0's `text`.
std::string broadcast_string(MPI_Comm comm, std::string text);

}  // namespace hybridsph::io
