// The METIS decomposition: every rank holds the same map, the same input gives the same map,
// every cell has an owner in [0, P), and the particle weights are balanced within METIS's
// tolerance (default ufactor 30, i.e. 1.03 times the mean part weight; METIS manual 5.1,
// METIS_OPTION_UFACTOR) plus the weight of one cell (the granularity of a cell partition).
#include "hybridsph/decomposition.hpp"
#include "support/mpi_checks.hpp"

#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <vector>

namespace hybridsph {
namespace {

TEST(MetisDecomposition, SameMapOnEveryRankAndEveryCallBalanced) {
  int rank = 0, nranks = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &nranks);
  // A water column in the corner of a 2D tank: many empty cells, like a dam break.
  CellGrid<2> grid(Vec<2>(0, 0), Vec<2>(2.0, 1.0), 0.05, {false, false, false});
  std::vector<Vec<2>> share;
  long long k = 0;
  for (double x = 0.005; x < 0.6; x += 0.01)
    for (double y = 0.005; y < 0.8; y += 0.01)
      if (k++ % nranks == rank) share.emplace_back(x, y);
  const long long total = k;
  const Decomposition a = metis_decomposition<2>(MPI_COMM_WORLD, grid, share, {});
  const Decomposition b = metis_decomposition<2>(MPI_COMM_WORLD, grid, share, {});
  EXPECT_EQ(a.owners(), b.owners()) << "the same input must give the same map";
  // Checked on each rank's own map, then agreed on by all ranks before the broadcast: a rank
  // that returned alone would leave the others waiting in it.
  bool valid = static_cast<std::int64_t>(a.owners().size()) == grid.size();
  for (int o : a.owners()) valid = valid && o >= 0 && o < nranks;
  EXPECT_TRUE(valid) << "rank " << rank << ": " << a.owners().size() << " owners for "
                     << grid.size() << " cells, or an owner outside [0, " << nranks << ")";
  if (!testing::all_ranks(valid)) return;

  std::vector<int> root = a.owners();
  MPI_Bcast(root.data(), static_cast<int>(root.size()), MPI_INT, 0, MPI_COMM_WORLD);
  EXPECT_EQ(root, a.owners()) << "every rank must hold rank 0's map";

  // Particles per rank under the map (every rank counts all of them: same result everywhere).
  std::vector<long long> per_rank(static_cast<std::size_t>(nranks), 0);
  std::vector<long long> per_cell(static_cast<std::size_t>(grid.size()), 0);
  for (double x = 0.005; x < 0.6; x += 0.01)
    for (double y = 0.005; y < 0.8; y += 0.01) {
      const auto cell = grid.owning_cell(Vec<2>(x, y));
      ++per_rank[static_cast<std::size_t>(a.owner(cell))];
      ++per_cell[static_cast<std::size_t>(cell)];
    }
  const double mean = static_cast<double>(total) / nranks;
  const double cell_max = static_cast<double>(*std::max_element(per_cell.begin(), per_cell.end()));
  const double most = static_cast<double>(*std::max_element(per_rank.begin(), per_rank.end()));
  EXPECT_LE(most, 1.03 * mean + cell_max) << "most loaded rank " << most << ", mean " << mean;
}

}  // namespace
}  // namespace hybridsph
