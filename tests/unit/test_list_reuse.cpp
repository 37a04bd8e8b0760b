// The relative-displacement criterion for keeping Verlet lists (RelativeListReuse): whenever it
// keeps the lists, the pairs selected from them are exactly those a brute-force search finds,
// though particles have moved more than half the skin; it answers "rebuild" where a pair could
// have come from outside the candidates (walls do not move), for non-finite or far positions,
// and on periodic grids. On one rank (MPI_COMM_SELF); the MPI rank-independence tests run it
// across ranks.
#include "hybridsph/list_reuse.hpp"
#include "hybridsph/neighbours.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <set>

namespace hybridsph {
namespace {

constexpr double kL = 1.0, kH = 0.1, kSkin = 0.03;

Particles<3> scattered(int n, unsigned seed, int wall_every) {
  Particles<3> p;
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(0.0, kL);
  for (int i = 0; i < n; ++i) {
    const Kind kind = wall_every > 0 && i % wall_every == 0 ? Kind::Wall : Kind::Fluid;
    p.push_back(Vec<3>(u(gen), u(gen), u(gen)), Vec<3>::Zero(), 1.0, i, kind);
  }
  p.n_local = p.size();
  return p;
}

std::vector<Vec<3>> fluid_positions(const Particles<3>& p) {
  std::vector<Vec<3>> x;
  for (std::size_t i = 0; i < p.n_local; ++i)
    if (p.kind[i] == Kind::Fluid) x.push_back(p.x[i]);
  return x;
}

/// Moves every fluid particle by displacement(x at the build).
template <class F>
void move_fluid(Particles<3>& p, F&& displacement) {
  for (std::size_t i = 0; i < p.n_local; ++i)
    if (p.kind[i] == Kind::Fluid) p.x[i] += displacement(p.x[i]);
}

/// The fluid particles whose selected pairs differ from the brute-force pairs within kH.
std::size_t wrong_lists(const Particles<3>& p, NeighbourList<3>& nl) {
  const SmoothingKernel<3> W(KernelKind::Cubic, kH);
  nl.select(p, W, /*cache_w=*/false, /*cache_g=*/false);
  std::size_t wrong = 0;
  for (std::size_t i = 0; i < p.n_local; ++i) {
    if (p.kind[i] != Kind::Fluid) continue;
    std::set<std::size_t> found, expected;
    nl.for_each(i, [&](std::uint32_t j, std::size_t) { found.insert(j); });
    for (std::size_t j = 0; j < p.n_local; ++j)
      if (j != i && (p.x[i] - p.x[j]).norm() < kH) expected.insert(j);
    wrong += found != expected;
  }
  return wrong;
}

struct Lists {
  Particles<3> p;
  CellGrid<3> grid{Vec<3>::Zero(), Vec<3>::Constant(kL), kH + kSkin, {false, false, false}};
  NeighbourList<3> nl;
  RelativeListReuse<3> reuse{grid, {2, 2, 2}};
  std::vector<Vec<3>> at_build;
  explicit Lists(Particles<3> particles) : p(std::move(particles)) {
    nl.build(p, grid, kH + kSkin, /*wall_lists=*/false);
    at_build = fluid_positions(p);
  }
  bool holds() { return reuse.holds(MPI_COMM_SELF, p, at_build, kSkin); }
};

// A drift of twice the skin, the same for all (the Verlet criterion would rebuild), plus
// jitter: the lists are kept and exact.
TEST(RelativeListReuse, CommonDriftKeepsExactLists) {
  Lists s(scattered(1500, 3u, 0));
  std::mt19937 gen(8u);
  std::uniform_real_distribution<double> jitter(-0.1 * kSkin, 0.1 * kSkin);
  move_fluid(s.p, [&](const Vec<3>&) {
    return Vec<3>(2 * kSkin + jitter(gen), -kSkin + jitter(gen), jitter(gen));
  });
  EXPECT_GT(2 * s.nl.displacement(s.p), kSkin);  // Verlet: rebuild
  EXPECT_TRUE(s.holds());
  EXPECT_EQ(wrong_lists(s.p, s.nl), 0u);
}

// Walls stay where they are: fluid moving 0.6 skin past them keeps the lists (exact), 1.2
// skin does not.
TEST(RelativeListReuse, WallsCountAsStill) {
  Lists s(scattered(1500, 4u, 5));
  move_fluid(s.p, [](const Vec<3>&) { return Vec<3>(0.6 * kSkin, 0, 0); });
  EXPECT_GT(2 * s.nl.displacement(s.p), kSkin);
  EXPECT_TRUE(s.holds());
  EXPECT_EQ(wrong_lists(s.p, s.nl), 0u);
  move_fluid(s.p, [](const Vec<3>&) { return Vec<3>(0.6 * kSkin, 0, 0); });
  EXPECT_FALSE(s.holds());
}

// Smooth displacement fields around the threshold: whatever the answer, a kept list is exact;
// some fields are kept and some not, so both branches are exercised.
TEST(RelativeListReuse, KeptListsAreExactInSmoothFlows) {
  int kept = 0, rebuilt = 0;
  for (int trial = 0; trial < 16; ++trial) {
    Lists s(scattered(1200, 20u + static_cast<unsigned>(trial), 7));
    const double amplitude = (0.1 + 0.15 * trial) * kSkin, wavelength = 0.4;
    const double k = 2 * M_PI / wavelength;
    move_fluid(s.p, [&](const Vec<3>& x) {
      return Vec<3>(amplitude * std::sin(k * x[1]), amplitude * std::cos(k * x[2]),
                    0.5 * amplitude * std::sin(k * x[0]));
    });
    if (s.holds()) {
      ++kept;
      EXPECT_EQ(wrong_lists(s.p, s.nl), 0u) << "trial " << trial;
    } else {
      ++rebuilt;
    }
  }
  EXPECT_GT(kept, 0);
  EXPECT_GT(rebuilt, 0);
}

// Any one particle, wherever it is (every cell of the box, its rows' ends included), moving by
// more than the skin relative to the others: rebuild.
TEST(RelativeListReuse, OneFastParticleRebuilds) {
  Lists s(scattered(1500, 5u, 0));
  std::size_t missed = 0;
  for (std::size_t i = 0; i < s.p.n_local; ++i) {
    const Vec<3> x = s.p.x[i];
    s.p.x[i] += Vec<3>(0, 0, 1.1 * kSkin);
    missed += s.holds();
    s.p.x[i] = x;
  }
  EXPECT_EQ(missed, 0u);
  EXPECT_TRUE(s.holds());
}

TEST(RelativeListReuse, NonFiniteFarOrFarMovedPositionsRebuild) {
  Lists s(scattered(500, 6u, 0));
  s.p.x[3][1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(s.holds());
  s.p.x[3] = s.at_build[3] + Vec<3>(0, 50 * kL, 0);  // the particle alone, far out
  EXPECT_FALSE(s.holds());
  s.p.x[3] = s.at_build[3];
  EXPECT_TRUE(s.holds());  // nothing moved
  // All together by 9 skins: no pair has moved apart, but the boxes reach 8 skins at most.
  move_fluid(s.p, [](const Vec<3>&) { return Vec<3>(9 * kSkin, 0, 0); });
  EXPECT_FALSE(s.holds());
}

TEST(RelativeListReuse, PeriodicGridsRebuild) {
  Particles<3> p = scattered(300, 7u, 0);
  const CellGrid<3> grid(Vec<3>::Zero(), Vec<3>::Constant(kL), kH + kSkin, {true, false, false});
  RelativeListReuse<3> reuse(grid, {2, 2, 2});
  EXPECT_FALSE(reuse.holds(MPI_COMM_SELF, p, fluid_positions(p), kSkin));
}

}  // namespace
}  // namespace hybridsph
