// Checks in MPI tests that never leave a rank waiting in a collective.
//
// A GoogleTest ASSERT_* that fails returns from the function it is in. On rank 0 alone, before
// an MPI_Barrier or a run on MPI_COMM_WORLD, it makes rank 0 skip that collective, and the
// other ranks wait in it until ctest's timeout (or meet rank 0's next, different collective).
// Two ways out:
//   on_rank0([&] { ... });   rank 0's checks in a function of their own: a failed ASSERT_*
//                            (or an exception) returns from the lambda, and rank 0 goes on to
//                            the collective after on_rank0 like every other rank;
//   if (!all_ranks(ok)) return;   a check each rank makes on its own data, reduced: every rank
//                            learns whether it held on every rank, and all go on (or return)
//                            together.
#pragma once

#include <gtest/gtest.h>
#include <mpi.h>

#include <exception>

namespace hybridsph::testing {

inline int world_rank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

/// Runs `checks` on rank 0 only; a failed ASSERT_* in it returns from `checks`, not the test,
/// and an exception (a snapshot that cannot be read) is a failure that stops there too.
template <class Checks>
void on_rank0(Checks&& checks) {
  if (world_rank() != 0) return;
  try {
    checks();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "rank 0's checks threw: " << e.what();
  }
}

/// Whether `ok` holds on every rank of MPI_COMM_WORLD (collective: every rank must call it).
inline bool all_ranks(bool ok) {
  int local = ok ? 1 : 0, global = 0;
  MPI_Allreduce(&local, &global, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  return global == 1;
}

}  // namespace hybridsph::testing
