// Entry point shared by the MPI test binaries: MPI is initialised once around all tests, and
// only rank 0 prints GoogleTest's report so that a failure on any rank is still seen once.
// A registered known failure's run (HYBRIDSPH_KNOWN_FAILURE, tests/support/known_failure.hpp)
// fails unless some rank asserted a measured band.
#include "support/known_failure.hpp"

#include <gtest/gtest.h>
#include <mpi.h>

#include <cstdio>

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  ::testing::InitGoogleTest(&argc, argv);
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (rank != 0) {
    auto& listeners = ::testing::UnitTest::GetInstance()->listeners();
    delete listeners.Release(listeners.default_result_printer());
  }
  int local = RUN_ALL_TESTS();
  int bands = 0;
  MPI_Allreduce(&hybridsph::testing::bands_asserted, &bands, 1, MPI_INT, MPI_SUM, MPI_COMM_WORLD);
  if (hybridsph::testing::known_failure_mode() && bands == 0) {
    if (rank == 0)
      std::fprintf(stderr, "known-failure run (HYBRIDSPH_KNOWN_FAILURE set) asserted no band\n");
    local = 1;
  }
  int global = 0;
  MPI_Allreduce(&local, &global, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  MPI_Finalize();
  return global;
}
