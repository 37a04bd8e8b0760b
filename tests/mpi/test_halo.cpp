// Halo and migration on 1, 2 and 3 ranks: after migration every particle sits on the rank that
// owns its cell, none is lost or duplicated and its fields travel with it; after a halo build
// each local particle sees exactly the neighbours a brute-force search over all particles
// (with periodic minimum images) finds.
#include "hybridsph/decomposition.hpp"
#include "hybridsph/halo.hpp"
#include "hybridsph/neighbours.hpp"

#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <map>
#include <random>
#include <set>

namespace hybridsph {
namespace {

int rank_of(MPI_Comm comm) {
  int r = 0;
  MPI_Comm_rank(comm, &r);
  return r;
}
int size_of(MPI_Comm comm) {
  int n = 0;
  MPI_Comm_size(comm, &n);
  return n;
}

/// The same random cloud on every rank; each rank keeps a round-robin share (not the owner's).
Particles<2> scattered_cloud(int n, double L, unsigned seed, std::vector<Vec<2>>& all) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(0.0, L);
  all.clear();
  Particles<2> p;
  p.enable({Field::Density});
  const int rank = rank_of(MPI_COMM_WORLD), nranks = size_of(MPI_COMM_WORLD);
  for (int i = 0; i < n; ++i) {
    Vec<2> x(u(gen), 0.5 * u(gen));
    all.push_back(x);
    if (i % nranks != rank) continue;
    const std::size_t k = p.push_back(x, Vec<2>(i, -i), 1.0 + i, i, Kind::Fluid);
    p.rho[k] = 1000.0 + i;  // a field that must travel with the particle
  }
  p.n_local = p.size();
  return p;
}

struct SlabSetup {
  double L = 2.0, radius = 0.11;
  std::array<bool, 3> periodic;
  CellGrid<2> grid;
  Decomposition decomposition;
  explicit SlabSetup(std::array<bool, 3> per, const std::vector<Vec<2>>& share) : periodic(per) {
    grid = CellGrid<2>(Vec<2>::Zero(), Vec<2>(L, 0.5 * L), radius, periodic);
    decomposition = slab_decomposition<2>(MPI_COMM_WORLD, grid, share, {}, longest_axis(grid));
  }
};

void check_migration_and_halo(std::array<bool, 3> periodic) {
  const int n = 1500;
  std::vector<Vec<2>> all;
  Particles<2> p = scattered_cloud(n, 2.0, 11u, all);
  SlabSetup s(periodic, p.x);
  Halo<2> halo(MPI_COMM_WORLD, s.grid, s.decomposition);
  halo.migrate(p);

  // Ownership, conservation and travelling fields.
  const int rank = rank_of(MPI_COMM_WORLD);
  long long count = static_cast<long long>(p.n_local);
  long long id_sum = 0;
  for (std::size_t i = 0; i < p.n_local; ++i) {
    EXPECT_EQ(s.decomposition.owner(s.grid.owning_cell(p.x[i])), rank);
    EXPECT_EQ(p.rho[i], 1000.0 + static_cast<double>(p.id[i]));
    EXPECT_EQ(p.m[i], 1.0 + static_cast<double>(p.id[i]));
    EXPECT_EQ(p.v[i][0], static_cast<double>(p.id[i]));
    id_sum += p.id[i];
  }
  MPI_Allreduce(MPI_IN_PLACE, &count, 1, MPI_LONG_LONG, MPI_SUM, MPI_COMM_WORLD);
  MPI_Allreduce(MPI_IN_PLACE, &id_sum, 1, MPI_LONG_LONG, MPI_SUM, MPI_COMM_WORLD);
  EXPECT_EQ(count, n);
  EXPECT_EQ(id_sum, static_cast<long long>(n) * (n - 1) / 2);

  // Ghosts: every neighbour within the radius, across ranks and periodic faces, is seen once,
  // and carries the requested field.
  halo.build(p, {Field::Density});
  for (std::size_t g = p.n_local; g < p.size(); ++g)
    EXPECT_EQ(p.rho[g], 1000.0 + static_cast<double>(p.id[g]));
  NeighbourList<2> nl;
  nl.build(p, s.grid, s.radius);
  const Vec<2> box(s.L, 0.5 * s.L);
  std::size_t pairs = 0;
  for (std::size_t i = 0; i < p.n_local; ++i) {
    std::multiset<std::int64_t> found, expected;
    nl.for_each(i, [&](std::uint32_t j, std::size_t) { found.insert(p.id[j]); });
    for (int j = 0; j < n; ++j) {
      if (j == p.id[i]) continue;
      Vec<2> d = p.x[i] - all[j];
      for (int k = 0; k < 2; ++k)
        if (periodic[k]) d[k] -= box[k] * std::round(d[k] / box[k]);
      if (d.norm() < s.radius) expected.insert(j);
    }
    EXPECT_EQ(found, expected) << "rank " << rank << " particle " << p.id[i];
    pairs += expected.size();
  }
  EXPECT_GT(pairs, p.n_local);

  // Refresh sends new values to the same ghosts.
  for (std::size_t i = 0; i < p.n_local; ++i) p.rho[i] = -static_cast<double>(p.id[i]);
  halo.refresh(p, {Field::Density});
  for (std::size_t g = p.n_local; g < p.size(); ++g)
    EXPECT_EQ(p.rho[g], -static_cast<double>(p.id[g]));
}

TEST(HaloTest, MigrationAndGhostsWalled) {
  check_migration_and_halo({false, false, false});
}
TEST(HaloTest, MigrationAndGhostsPeriodicX) {
  check_migration_and_halo({true, false, false});
}
TEST(HaloTest, MigrationAndGhostsPeriodicXY) {
  check_migration_and_halo({true, true, false});
}

// Particles that move across slab faces and periodic faces migrate to their new owner.
TEST(HaloTest, MovedParticlesMigrate) {
  std::vector<Vec<2>> all;
  Particles<2> p = scattered_cloud(800, 2.0, 5u, all);
  SlabSetup s({true, false, false}, p.x);
  Halo<2> halo(MPI_COMM_WORLD, s.grid, s.decomposition);
  halo.migrate(p);
  for (std::size_t i = 0; i < p.n_local; ++i) p.x[i][0] += 0.7;  // many leave through x = L
  halo.migrate(p);
  long long count = static_cast<long long>(p.n_local);
  MPI_Allreduce(MPI_IN_PLACE, &count, 1, MPI_LONG_LONG, MPI_SUM, MPI_COMM_WORLD);
  EXPECT_EQ(count, 800);
  for (std::size_t i = 0; i < p.n_local; ++i) {
    EXPECT_GE(p.x[i][0], 0.0);
    EXPECT_LT(p.x[i][0], 2.0);
    EXPECT_EQ(s.decomposition.owner(s.grid.owning_cell(p.x[i])), rank_of(MPI_COMM_WORLD));
    EXPECT_EQ(p.rho[i], 1000.0 + static_cast<double>(p.id[i]));
  }
}

// A refresh sends positions and velocities to fluid ghosts only (Halo::kWallConstant: walls
// never move, so a wall ghost keeps those of its build) and every other field to all ghosts,
// periodic images included. Here the walls' x and v change too, to see that they do not travel.
TEST(HaloTest, RefreshSendsPositionsAndVelocitiesOfFluidOnly) {
  std::vector<Vec<2>> all;
  Particles<2> p = scattered_cloud(1500, 2.0, 13u, all);
  for (std::size_t i = 0; i < p.n_local; ++i)
    if (p.id[i] % 3 == 0) p.kind[i] = Kind::Wall;
  SlabSetup s({true, false, false}, p.x);
  Halo<2> halo(MPI_COMM_WORLD, s.grid, s.decomposition);
  halo.migrate(p);
  halo.build(p, {Field::Density});
  const std::vector<Vec<2>> y_build(p.x.begin() + static_cast<std::ptrdiff_t>(p.n_local),
                                    p.x.end());
  std::size_t walls = 0, fluid = 0;
  for (std::size_t g = p.n_local; g < p.size(); ++g) (p.kind[g] == Kind::Wall ? walls : fluid) += 1;
  const double dy = 1e-3;  // along the non-periodic axis: an image's shift leaves y as it is
  for (std::size_t i = 0; i < p.n_local; ++i) {
    p.x[i][1] += dy;
    p.v[i] = Vec<2>(-7.0, static_cast<double>(p.id[i]));
    p.rho[i] = -static_cast<double>(p.id[i]);
  }
  halo.refresh(p, {Field::Position, Field::Velocity, Field::Density});
  for (std::size_t g = p.n_local; g < p.size(); ++g) {
    const double id = static_cast<double>(p.id[g]);
    const Vec<2>& before = y_build[g - p.n_local];
    EXPECT_EQ(p.rho[g], -id);
    if (p.kind[g] == Kind::Wall) {
      EXPECT_EQ(p.x[g], before);
      EXPECT_EQ(p.v[g], Vec<2>(id, -id));
    } else {
      EXPECT_EQ(p.x[g][1], before[1] + dy);
      EXPECT_EQ(p.v[g], Vec<2>(-7.0, id));
    }
  }
  long long counts[2] = {static_cast<long long>(walls), static_cast<long long>(fluid)};
  MPI_Allreduce(MPI_IN_PLACE, counts, 2, MPI_LONG_LONG, MPI_SUM, MPI_COMM_WORLD);
  EXPECT_GT(counts[0], 0);
  EXPECT_GT(counts[1], 0);
}

// The slab cut balances particle counts and gives every rank a contiguous range of layers.
TEST(DecompositionTest, SlabsAreContiguousAndBalanced) {
  std::vector<Vec<2>> all;
  Particles<2> p = scattered_cloud(3000, 2.0, 9u, all);
  SlabSetup s({false, false, false}, p.x);
  const int nranks = size_of(MPI_COMM_WORLD);
  std::vector<long long> per_rank(static_cast<std::size_t>(nranks), 0);
  for (const auto& x : all) ++per_rank[s.decomposition.owner(s.grid.owning_cell(x))];
  for (int r = 0; r < nranks; ++r)
    EXPECT_NEAR(static_cast<double>(per_rank[r]), 3000.0 / nranks, 3000.0 / s.grid.n(0) * 1.5)
        << "rank " << r;
  int previous = 0;
  for (int l = 0; l < s.grid.n(0); ++l) {
    const int owner = s.decomposition.owner(s.grid.linear({l, 0}));
    EXPECT_TRUE(owner == previous || owner == previous + 1);
    previous = owner;
  }
  EXPECT_EQ(previous, nranks - 1);
}

}  // namespace
}  // namespace hybridsph
