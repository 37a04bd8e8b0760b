#include "collective.hpp"

#include "hybridsph/io/snapshot.hpp"

#include <fmt/format.h>

#include <climits>
#include <stdexcept>

namespace hybridsph::io {

int comm_rank(MPI_Comm comm) {
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  return rank;
}

int comm_size(MPI_Comm comm) {
  int size = 0;
  MPI_Comm_size(comm, &size);
  return size;
}

void agree(MPI_Comm comm, const std::string& error) {
  const int me = comm_rank(comm);
  const int mine = error.empty() ? INT_MAX : me;
  int first = INT_MAX;  // the lowest rank that found a problem
  MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, comm);
  if (first == INT_MAX) return;
  throw CollectiveError(
      error.empty()
          ? fmt::format("write_snapshot: rank {} rejected the snapshot (see its message)", first)
          : fmt::format("write_snapshot: rank {}: {}", me, error));
}

std::string first_error(MPI_Comm comm, const std::string& error) {
  const int mine = error.empty() ? INT_MAX : comm_rank(comm);
  int first = INT_MAX;
  MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, comm);
  if (first == INT_MAX) return {};
  std::string text = comm_rank(comm) == first ? error : std::string();
  int length = static_cast<int>(text.size());
  MPI_Bcast(&length, 1, MPI_INT, first, comm);
  text.resize(static_cast<std::size_t>(length));
  MPI_Bcast(text.data(), length, MPI_CHAR, first, comm);
  return text;
}

void broadcast_error(MPI_Comm comm, std::string error) {
  error = broadcast_string(comm, std::move(error));
  if (!error.empty()) throw CollectiveError("write_snapshot: " + error);
}

std::string broadcast_string(MPI_Comm comm, std::string text) {
  int length = static_cast<int>(text.size());
  MPI_Bcast(&length, 1, MPI_INT, 0, comm);
  text.resize(static_cast<std::size_t>(length));
  MPI_Bcast(text.data(), length, MPI_CHAR, 0, comm);
  return text;
}

}  // namespace hybridsph::io
