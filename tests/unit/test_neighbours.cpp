// Neighbour search against brute force on random particles, with and without periodic axes
// (periodic images made by the halo on one rank), and the decomposition-independent order.
#include "hybridsph/decomposition.hpp"
#include "hybridsph/halo.hpp"
#include "hybridsph/neighbours.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <random>
#include <set>

namespace hybridsph {
namespace {

template <int D>
Particles<D> random_particles(int n, double L, unsigned seed) {
  Particles<D> p;
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(0.0, L);
  for (int i = 0; i < n; ++i) {
    Vec<D> x;
    for (int k = 0; k < D; ++k) x[k] = u(gen);
    p.push_back(x, Vec<D>::Zero(), 1.0, i, Kind::Fluid);
  }
  p.n_local = p.size();
  return p;
}

/// Minimum-image distance along periodic axes.
template <int D>
double distance(const Vec<D>& a, const Vec<D>& b, double L, const std::array<bool, 3>& periodic) {
  Vec<D> d = a - b;
  for (int k = 0; k < D; ++k)
    if (periodic[k]) d[k] -= L * std::round(d[k] / L);
  return d.norm();
}

template <int D>
void check_against_brute_force(std::array<bool, 3> periodic) {
  const double L = 1.0, radius = 0.13;
  const int n = D == 1 ? 200 : D == 2 ? 800 : 1500;
  Particles<D> p = random_particles<D>(n, L, 42u + D);
  const CellGrid<D> grid(Vec<D>::Zero(), Vec<D>::Constant(L), radius, periodic);
  // One rank: the halo only makes periodic images.
  const Decomposition one(std::vector<int>(static_cast<std::size_t>(grid.size()), 0), 1, "one");
  Halo<D> halo(MPI_COMM_SELF, grid, one);
  halo.build(p, {});
  NeighbourList<D> nl;
  nl.build(p, grid, radius);
  ASSERT_EQ(nl.size(), static_cast<std::size_t>(n));
  std::size_t total = 0;
  for (int i = 0; i < n; ++i) {
    std::multiset<std::int64_t> found, expected;
    nl.for_each(i, [&](std::uint32_t j, std::size_t) { found.insert(p.id[j]); });
    for (int j = 0; j < n; ++j)
      if (j != i && distance<D>(p.x[i], p.x[j], L, periodic) < radius) expected.insert(j);
    EXPECT_EQ(found, expected) << "particle " << i;
    total += expected.size();
  }
  EXPECT_GT(total, static_cast<std::size_t>(n));  // the test really has neighbours
}

TEST(NeighbourTest, BruteForce1D) {
  check_against_brute_force<1>({false, false, false});
}
TEST(NeighbourTest, BruteForce2D) {
  check_against_brute_force<2>({false, false, false});
}
TEST(NeighbourTest, BruteForce3D) {
  check_against_brute_force<3>({false, false, false});
}
TEST(NeighbourTest, BruteForcePeriodic1D) {
  check_against_brute_force<1>({true, false, false});
}
TEST(NeighbourTest, BruteForcePeriodic2D) {
  check_against_brute_force<2>({true, true, false});
}
TEST(NeighbourTest, BruteForcePeriodicOneAxis3D) {
  check_against_brute_force<3>({false, true, false});
}
TEST(NeighbourTest, BruteForcePeriodic3D) {
  check_against_brute_force<3>({true, true, true});
}

// The list order must not depend on storage order: shuffle the particles, the sequence of
// neighbour ids of each particle stays the same.
TEST(NeighbourTest, OrderIndependentOfStorage) {
  const double L = 1.0, radius = 0.1;
  Particles<2> p = random_particles<2>(600, L, 7u);
  const CellGrid<2> grid(Vec<2>::Zero(), Vec<2>::Constant(L), radius, {false, false, false});
  NeighbourList<2> a;
  a.build(p, grid, radius);
  std::vector<std::vector<std::int64_t>> ids(600);
  for (std::size_t i = 0; i < 600; ++i)
    a.for_each(i, [&](std::uint32_t j, std::size_t) { ids[p.id[i]].push_back(p.id[j]); });

  std::vector<std::size_t> order(600);
  for (std::size_t i = 0; i < 600; ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), std::mt19937(3u));
  p.permute_locals(order);
  NeighbourList<2> b;
  b.build(p, grid, radius);
  for (std::size_t i = 0; i < 600; ++i) {
    std::vector<std::int64_t> got;
    b.for_each(i, [&](std::uint32_t j, std::size_t) { got.push_back(p.id[j]); });
    EXPECT_EQ(got, ids[p.id[i]]);
  }
}

// The candidates and the pairs are coded as int16 steps between storage indices, with an
// escape for longer steps (neighbours.hpp, list_code). 70,000 particles in random storage order
// put most steps beyond +-32767, so both codings are exercised: the candidates and the selected
// pairs of 300 particles equal a brute-force search over all of them, and so does the
// selection's density; a second selection caches dW/dr / r, and pair k of for_each() carries the
// value of its own neighbour (for_each() reads lists with escapes apart from the short ones).
TEST(NeighbourTest, LongIndexStepsBetweenCandidatesAreExact) {
  const double L = 1.0, H = 0.008, skin = 0.002;
  const int n = 70000;
  Particles<2> p = random_particles<2>(n, L, 17u);  // storage order random in space
  for (int i = 0; i < n; ++i) p.m[static_cast<std::size_t>(i)] = 1.0 + 1e-3 * (i % 7);
  const CellGrid<2> grid(Vec<2>::Zero(), Vec<2>::Constant(L), H + skin, {false, false, false});
  const SmoothingKernel<2> W(KernelKind::Cubic, H);
  NeighbourList<2> nl;
  nl.build(p, grid, H + skin, /*wall_lists=*/true);
  std::vector<double> density(static_cast<std::size_t>(n));
  nl.select(p, W, /*cache_w=*/false, /*cache_g=*/false, &density);
  ASSERT_TRUE(nl.summed_density());
  std::size_t pairs = 0;
  for (std::size_t i = 0; i < static_cast<std::size_t>(n); i += n / 300) {
    std::set<std::uint32_t> found, expected;
    double rho = p.m[i] * W.W(0.0);
    nl.for_each(i, [&](std::uint32_t j, std::size_t) {
      found.insert(j);
      rho += p.m[j] * static_cast<double>(static_cast<PairReal>(W.W((p.x[i] - p.x[j]).norm())));
    });
    for (std::size_t j = 0; j < static_cast<std::size_t>(n); ++j)
      if (j != i && (p.x[i] - p.x[j]).norm() < H) expected.insert(static_cast<std::uint32_t>(j));
    EXPECT_EQ(found, expected) << "particle " << i;
    EXPECT_NEAR(density[i], rho, 1e-12 * rho) << "particle " << i;
    pairs += expected.size();
  }
  EXPECT_GT(pairs, 300u);  // the test really has neighbours

  nl.select(p, W, /*cache_w=*/false, /*cache_g=*/true);
  std::size_t checked = 0;
  for (std::size_t i = 0; i < static_cast<std::size_t>(n); i += n / 300) {
    std::size_t next = nl.offset(i);
    nl.for_each(i, [&](std::uint32_t j, std::size_t k) {
      EXPECT_EQ(k, next++) << "particle " << i;
      const double r = (p.x[i] - p.x[j]).norm();
      EXPECT_EQ(nl.g(k), static_cast<double>(static_cast<PairReal>(W.dWdr(r) / r)))
          << "particle " << i << ", neighbour " << j;
      ++checked;
    });
    EXPECT_EQ(next, nl.offset(i + 1));
  }
  EXPECT_EQ(checked, pairs);
}

// Verlet lists: candidates within H + skin built once, particles then moved by up to half the
// skin each; the pairs selected at the new positions are exactly those within H (brute force),
// with W and dW/dr / r of the kernel at the new distances, and walls get lists only on request.
TEST(NeighbourTest, VerletPairsMatchAFreshSearchAfterMotion) {
  const double L = 1.0, H = 0.1, skin = 0.03;
  const int n = 1500;
  Particles<3> p = random_particles<3>(n, L, 11u);
  for (int i = 0; i < n; i += 5) p.kind[i] = Kind::Wall;
  const CellGrid<3> grid(Vec<3>::Zero(), Vec<3>::Constant(L), H + skin, {false, false, false});
  const SmoothingKernel<3> W(KernelKind::Cubic, H);
  NeighbourList<3> nl;
  nl.build(p, grid, H + skin, /*wall_lists=*/false);
  std::mt19937 gen(5u);
  std::normal_distribution<double> dir(0.0, 1.0);
  std::uniform_real_distribution<double> len(0.0, 0.5 * skin * (1 - 1e-9));
  for (int i = 0; i < n; ++i) {
    if (p.kind[i] == Kind::Wall) continue;
    Vec<3> d(dir(gen), dir(gen), dir(gen));
    p.x[i] += len(gen) * d.normalized();
  }
  EXPECT_LE(nl.displacement(p), 0.5 * skin);
  nl.select(p, W, /*cache_w=*/true, /*cache_g=*/true);
  std::size_t total = 0;
  for (int i = 0; i < n; ++i) {
    std::set<std::int64_t> found, expected;
    nl.for_each(static_cast<std::size_t>(i), [&](std::uint32_t j, std::size_t k) {
      found.insert(p.id[j]);
      const double r = (p.x[static_cast<std::size_t>(i)] - p.x[j]).norm();
      // The cache holds PairReal (float by default): within half an ulp of the value.
      const double half_ulp = 0.5 * std::numeric_limits<PairReal>::epsilon();
      EXPECT_NEAR(nl.w(k), W.W(r), half_ulp * W.W(r) + 1e-12 * W.W(0.0));
      EXPECT_NEAR(
          nl.g(k), W.dWdr(r) / r,
          half_ulp * std::abs(W.dWdr(r) / r) + 1e-9 * std::abs(W.dWdr(0.5 * H) / (0.5 * H)));
    });
    if (p.kind[i] == Kind::Fluid)
      for (int j = 0; j < n; ++j)
        if (j != i && (p.x[i] - p.x[j]).norm() < H) expected.insert(j);
    EXPECT_EQ(found, expected) << "particle " << i;
    total += expected.size();
  }
  EXPECT_GT(total, static_cast<std::size_t>(n));
}

// Walls with their fluid partners only (WallLists::FluidPartners, for the Adami wall pressure):
// a wall's list is its full list without the walls, in the same order; fluid lists are whole.
TEST(NeighbourTest, WallListsWithFluidPartnersOnly) {
  const double L = 1.0, H = 0.1;
  const int n = 1200;
  Particles<3> p = random_particles<3>(n, L, 13u);
  for (int i = 0; i < n; i += 3) p.kind[i] = Kind::Wall;
  const CellGrid<3> grid(Vec<3>::Zero(), Vec<3>::Constant(L), H, {false, false, false});
  const SmoothingKernel<3> W(KernelKind::Cubic, H);
  NeighbourList<3> all, fluid_only;
  all.build(p, grid, H, WallLists::All);
  fluid_only.build(p, grid, H, WallLists::FluidPartners);
  all.select(p, W, false, false);
  fluid_only.select(p, W, false, false);
  std::size_t wall_pairs = 0;
  for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) {
    std::vector<std::uint32_t> expected, got;
    all.for_each(i, [&](std::uint32_t j, std::size_t) {
      if (p.kind[i] == Kind::Fluid || p.kind[j] == Kind::Fluid) expected.push_back(j);
    });
    fluid_only.for_each(i, [&](std::uint32_t j, std::size_t) { got.push_back(j); });
    EXPECT_EQ(got, expected) << "particle " << i;
    if (p.kind[i] == Kind::Wall) wall_pairs += got.size();
  }
  EXPECT_GT(wall_pairs, 0u);
  EXPECT_LT(fluid_only.total_pairs(), all.total_pairs());
}

// A particle thrown far out in one step (a diverging run: the watchdog stops it at the end of
// that step) or with a non-finite position: the search must not fail on it (it once threw "more
// than 2^32 - 2 cells around one rank"), it has no pair, and every other particle's pairs are a
// search without it. Within the grid's reach nothing is clamped.
TEST(NeighbourTest, FarOutAndNonFiniteParticlesHaveNoPairs) {
  const double L = 1.0, radius = 0.13;
  const int n = 600;
  Particles<3> p = random_particles<3>(n, L, 7u);
  CellGrid<3> grid(Vec<3>::Zero(), Vec<3>::Constant(L), radius, {false, false, false});
  NeighbourList<3> reference;
  reference.build(p, grid, radius);
  grid.set_reach(Vec<3>::Constant(2.0 * L));
  EXPECT_EQ(grid.reach_coord(Vec<3>(0.5, -1.9, 2.9), 1), grid.coord(Vec<3>(0.5, -1.9, 2.9), 1));
  EXPECT_EQ(grid.reach_coord(Vec<3>(0.5, -1.9, 2.9), 2), grid.coord(Vec<3>(0.5, -1.9, 2.9), 2));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  p.push_back(Vec<3>(0.5, 1e12, 0.5), Vec<3>::Zero(), 1.0, n, Kind::Fluid);
  p.push_back(Vec<3>(-3e15, 0.5, 7e9), Vec<3>::Zero(), 1.0, n + 1, Kind::Fluid);
  p.push_back(Vec<3>(nan, 0.5, 0.5), Vec<3>::Zero(), 1.0, n + 2, Kind::Fluid);
  p.n_local = p.size();
  const LocalCellBox<3> box(grid, p.x);
  EXPECT_LT(box.cells(), 40 * 40 * 40);  // the reach (2 L = 16 cells) on each side, not 1e12
  NeighbourList<3> nl;
  ASSERT_NO_THROW(nl.build(p, grid, radius));
  for (int i = n; i < n + 3; ++i) EXPECT_EQ(nl.count(i), 0u) << "particle " << i;
  for (int i = 0; i < n; ++i) {
    std::vector<std::int64_t> got, expected;
    nl.for_each(i, [&](std::uint32_t j, std::size_t) { got.push_back(p.id[j]); });
    reference.for_each(i, [&](std::uint32_t j, std::size_t) { expected.push_back(p.id[j]); });
    EXPECT_EQ(got, expected) << "particle " << i;
  }
}

}  // namespace
}  // namespace hybridsph
