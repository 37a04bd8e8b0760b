// Scene generation: lattice fill of fluid blocks (cubic and close-packed), masses that give
// the rest density exactly in the interior, boundary particles outside the box only.
#include "hybridsph/kernel.hpp"
#include "hybridsph/scene.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace hybridsph {
namespace {

Case block_case(const std::string& lattice, int dim) {
  std::string lo = dim == 2 ? "[0, 0]" : "[0, 0, 0]", hi = dim == 2 ? "[1, 1]" : "[0.5, 0.5, 0.5]";
  return parse_case_text(
      "dimension: " + std::to_string(dim) + "\ndomain: {lo: " + lo + ", hi: " + hi +
          "}\nresolution: {dx: 0.05, lattice: " + lattice +
          "}\nkernel: {type: wendland_c2, support: 2.5}\nfluid: [{box: {lo: " + lo + ", hi: " + hi +
          "}}]\nwalls: {sides: [x-, y-], layers: 3}\nmethod: {type: wcsph, "
          "c0: 10}\ntime: {end: 1}\n",
      "scene.yaml");
}

template <int D>
void check_block(const std::string& lattice, double nearest_over_dx) {
  const Case c = block_case(lattice, D);
  std::vector<Vec<D>> fluid;
  double mass = 0.0;
  std::size_t walls = 0;
  generate_scene(c, [&](const SeedParticle& s) {
    if (s.kind == Kind::Fluid) {
      fluid.push_back(from3<D>(s.x));
      mass = s.mass;
    } else {
      ++walls;
      bool inside = true;
      for (int k = 0; k < D; ++k) inside = inside && s.x[k] > 0 && s.x[k] < c.domain.hi[k];
      EXPECT_FALSE(inside) << "a boundary particle inside the domain box";
    }
  });
  ASSERT_FALSE(fluid.empty());
  EXPECT_GT(walls, 0u);
  // Nearest distance is the lattice's, number density is one particle per dx^D (up to the
  // partly filled edge rows).
  double nearest = std::numeric_limits<double>::max();
  for (std::size_t i = 0; i < fluid.size(); ++i)
    for (std::size_t j = i + 1; j < fluid.size(); ++j)
      nearest = std::min(nearest, (fluid[i] - fluid[j]).norm());
  EXPECT_NEAR(nearest / c.dx, nearest_over_dx, 1e-9) << lattice;
  double volume = 1.0;
  for (int k = 0; k < D; ++k) volume *= c.domain.hi[k];
  EXPECT_NEAR(static_cast<double>(fluid.size()) * std::pow(c.dx, D) / volume, 1.0, 0.2) << lattice;
  // The particle nearest the centre has exactly rho0 by summation.
  Vec<D> centre = Vec<D>::Constant(0.5 * c.domain.hi[0]);
  std::size_t mid = 0;
  for (std::size_t i = 0; i < fluid.size(); ++i)
    if ((fluid[i] - centre).norm() < (fluid[mid] - centre).norm()) mid = i;
  const SmoothingKernel<D> W(c.kernel.kind, c.kernel.support * c.dx);
  double rho = 0.0;
  for (const auto& x : fluid) rho += mass * W.W((x - fluid[mid]).norm());
  EXPECT_NEAR(rho, c.material.rho0, 1e-9 * c.material.rho0) << lattice;
}

TEST(SceneTest, CubicBlock2D) {
  check_block<2>("cubic", 1.0);
}
TEST(SceneTest, HexagonalBlock2D) {
  check_block<2>("close_packed", std::sqrt(2.0 / std::sqrt(3.0)));
}
TEST(SceneTest, CubicBlock3D) {
  check_block<3>("cubic", 1.0);
}
TEST(SceneTest, FccBlock3D) {
  check_block<3>("close_packed", std::pow(2.0, 1.0 / 6.0));
}

TEST(SceneTest, ResolvedNumbers) {
  const Case c = block_case("cubic", 2);
  const Resolved r = resolve(c);
  EXPECT_EQ(r.n_fluid, 400);
  EXPECT_DOUBLE_EQ(r.support, 2.5 * 0.05);
  EXPECT_EQ(r.expected_neighbours, 20.0);  // lattice sites within 2.5 dx, self excluded
  EXPECT_DOUBLE_EQ(r.c0, 10.0);
  EXPECT_GT(r.dt, 0.0);
}

// Walls as thin as the kernel allows (issue 8): without `layers`, a wall holds ceil(H/dx - 1/2)
// lattice layers, the fewest for which a particle on the wall face x = 0 finds every lattice
// site within its support H behind the face (the sites lie at x = -(l - 1/2) dx).
std::size_t walls_seen_from_face(double support, int layers, std::size_t* missing) {
  std::string walls = layers > 0 ? ", layers: " + std::to_string(layers) : "";
  const Case c = parse_case_text(
      "dimension: 2\ndomain: {lo: [0, 0], hi: [1, 1]}\nresolution: {dx: 0.05}\n"
      "kernel: {type: cubic, support: " +
          std::to_string(support) +
          "}\nfluid: [{box: {lo: [0, 0], hi: [1, 1]}}]\nwalls: {sides: [x-]" + walls +
          "}\nmethod: {type: wcsph, c0: 10}\ntime: {end: 1}\n",
      "walls.yaml");
  const double dx = 0.05, H = support * dx;
  std::vector<std::array<double, 3>> wall;
  generate_scene(c, [&](const SeedParticle& s) {
    if (s.kind == Kind::Wall) wall.push_back(s.x);
  });
  // The rest lattice continued behind the face, seen from (0, 0.5): sites (-(l - 1/2) dx,
  // (m + 1/2) dx) within H.
  std::size_t seen = 0;
  *missing = 0;
  for (int l = 1; l < 10; ++l)
    for (int m = 0; m < 20; ++m) {
      const double x = -(l - 0.5) * dx, y = (m + 0.5) * dx;
      if (std::hypot(x, y - 0.5) >= H) continue;
      bool found = false;
      for (const auto& w : wall)
        found = found || (std::abs(w[0] - x) < 1e-9 && std::abs(w[1] - y) < 1e-9);
      if (found)
        ++seen;
      else
        ++*missing;
    }
  EXPECT_EQ(wall_layers(c),
            layers > 0 ? layers : static_cast<int>(std::ceil(support - 0.5 - 1e-9)));
  return seen;
}

TEST(SceneTest, DefaultWallsCoverTheSupportAndNoMore) {
  for (const double support : {2.0, 2.6, 3.0}) {
    std::size_t missing = 0;
    walls_seen_from_face(support, 0, &missing);
    EXPECT_EQ(missing, 0u) << "support " << support;
    const int layers = static_cast<int>(std::ceil(support - 0.5 - 1e-9));
    walls_seen_from_face(support, layers - 1, &missing);  // one layer fewer: a site is missing
    EXPECT_GT(missing, 0u) << "support " << support;
  }
}

// The fluid the obstacles take: per obstacle and block, against the same scene without them; a
// site inside two obstacles counts for the first; an obstacle beside the fluid takes nothing.
TEST(SceneTest, ObstacleCutsCountTheFluidTaken) {
  const std::string base =
      "dimension: 2\ndomain: {lo: [0, 0], hi: [2, 1]}\nresolution: {dx: 0.05}\n"
      "fluid: [{box: {lo: [0, 0], hi: [0.5, 0.5]}}, {box: {lo: [1, 0], hi: [1.5, 0.5]}}]\n"
      "method: {type: wcsph, c0: 10}\ntime: {end: 1}\n";
  const Resolved alone = resolve(parse_case_text(base, "cuts.yaml"));
  EXPECT_TRUE(alone.obstacle_cuts.empty());
  const Case c = parse_case_text(base +
                                     "obstacles:\n"
                                     "  - box: {lo: [1.2, 0], hi: [1.3, 0.2]}\n"   // in fluid[1]
                                     "  - box: {lo: [1.2, 0], hi: [1.4, 0.2]}\n"   // and over [0]
                                     "  - box: {lo: [0.7, 0], hi: [0.8, 0.2]}\n",  // no fluid
                                 "cuts.yaml");
  const Resolved r = resolve(c);
  ASSERT_EQ(r.obstacle_cuts.size(), 2u);
  const ObstacleCut& first = r.obstacle_cuts[0];
  const ObstacleCut& second = r.obstacle_cuts[1];
  EXPECT_EQ(first.obstacle, 0u);
  EXPECT_EQ(first.block, 1u);
  EXPECT_EQ(second.obstacle, 1u);
  EXPECT_EQ(second.block, 1u);
  // Cubic lattice, sites at (k + 1/2) dx: the fluid is kept off an obstacle by dx/2, so the first
  // box takes the 2 x 4 sites strictly within dx/2 of it, and the second its 4 x 4 but for those.
  EXPECT_EQ(first.removed, 8);
  EXPECT_EQ(second.removed, 8);
  EXPECT_EQ(first.sites, 100);
  EXPECT_EQ(first.removed + second.removed, alone.n_fluid - r.n_fluid);
  EXPECT_DOUBLE_EQ(first.share(), 0.08);
  EXPECT_EQ(describe(first), "obstacles[0] took 8 of the 100 particles of fluid[1] (8 %)");
}

}  // namespace
}  // namespace hybridsph
