// The hybrid phases on small particle sets (no MPI traffic): the clamp puts pairs back at xi,
// conserves momentum, adds the heat of the chosen reading and does not depend on particle
// order; the displacement density reduces to summation density; the damped viscosity is
// Galilean invariant with antisymmetric pair forces.
#include "methods/hybrid/method.hpp"
#include "methods/hybrid/phases.hpp"
#include "methods/shared/viscosity.hpp"
#include "methods/wcsph/phases.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <random>

namespace hybridsph {
namespace {

constexpr double kDx = 0.01, kRho0 = 1000.0, kSupport = 2.6, kC0 = 20.0;

std::shared_ptr<const HybridModel> model2d() {
  HybridParams params;  // Fig. 1 of the paper, eta = 1 %
  return std::make_shared<const HybridModel>(2, kSupport, kDx, kRho0, kC0, params,
                                             LatticeKind::ClosePacked);
}

struct Rig {
  Particles<2> p;
  NeighbourList<2> nl;
  SmoothingKernel<2> W{KernelKind::Cubic, kSupport* kDx};
  CellGrid<2> grid{Vec<2>::Zero(), Vec<2>::Constant(1.0), kSupport* kDx, {false, false, false}};
  void finish(FieldSet fields) {
    p.enable(fields | FieldSet{Field::Acceleration});
    p.n_local = p.size();
    nl.build(p, grid, W);
  }
  StepContext<2> context(double dt) {
    return StepContext<2>{p, nl, W, MPI_COMM_SELF, [](FieldSet) {}, dt, 0.0, 0, true, {}};
  }
};

FieldSet hybrid_fields() {
  return {Field::Pressure, Field::Energy,       Field::Clamped,
          Field::Density,  Field::Displacement, Field::AccelPrev};
}

TEST(HybridClampTest, PairEndsAtXiWithMomentumAndHeat) {
  const auto model = model2d();
  Rig rig;
  const double R = 0.97 * model->xi;
  const double m1 = 0.1, m2 = 0.3;
  rig.p.push_back(Vec<2>(0.5, 0.5), Vec<2>(1.0, 0.0), m1, 0, Kind::Fluid);
  rig.p.push_back(Vec<2>(0.5 + R, 0.5), Vec<2>(-0.5, 0.2), m2, 1, Kind::Fluid);
  rig.finish(hybrid_fields());
  auto ctx = rig.context(1e-4);
  PotentialPressure<2> potential(model);
  IncompressibilityClamp<2> clamp(model, Vec<2>::Zero());
  const Vec<2> centre_before = (m1 * rig.p.x[0] + m2 * rig.p.x[1]) / (m1 + m2);
  potential.run(ctx);
  clamp.run(ctx);
  EXPECT_NEAR((rig.p.x[1] - rig.p.x[0]).norm(), model->xi, 1e-15);
  const Vec<2> centre_after = (m1 * rig.p.x[0] + m2 * rig.p.x[1]) / (m1 + m2);
  EXPECT_NEAR((centre_after - centre_before).norm(), 0.0, 1e-16);
  // Pass 1 capped the pair force at F_C: equal and opposite.
  EXPECT_NEAR((m1 * rig.p.a[0] + m2 * rig.p.a[1]).norm(), 0.0, 1e-12 * model->force_c);
  EXPECT_NEAR(m1 * rig.p.a[0].norm(), model->force_c, 1e-12 * model->force_c);
  // Dynamics rectified: no approach along the line of centres is left, momentum unchanged.
  const Vec<2> e = (rig.p.x[1] - rig.p.x[0]).normalized();
  EXPECT_NEAR((rig.p.v[1] - rig.p.v[0]).dot(e), 0.0, 1e-15);
  const Vec<2> momentum = m1 * rig.p.v[0] + m2 * rig.p.v[1];
  EXPECT_NEAR((momentum - (m1 * Vec<2>(1.0, 0.0) + m2 * Vec<2>(-0.5, 0.2))).norm(), 0.0, 1e-16);
  // Heat: the work of the capped pair force over each particle's jump, F_C times its share of
  // xi - R (m2 / (m1 + m2) for particle 0), plus half each of the kinetic energy of the stopped
  // approach, mu vn^2 / 2 (vn = -1.5 m/s).
  const double mu = m1 * m2 / (m1 + m2);
  const double stop = 0.5 * mu * 1.5 * 1.5;
  const double jump = model->force_c * (model->xi - R);
  const double expected = jump + stop;
  EXPECT_NEAR(m1 * rig.p.u[0], jump * m2 / (m1 + m2) + 0.5 * stop, 1e-12 * expected);
  EXPECT_NEAR(m2 * rig.p.u[1], jump * m1 / (m1 + m2) + 0.5 * stop, 1e-12 * expected);
  // Kinetic energy lost equals the stopped approach's share of the heat.
  const double ke_before = 0.5 * m1 * 1.0 + 0.5 * m2 * (0.25 + 0.04);
  const double ke_after = 0.5 * m1 * rig.p.v[0].squaredNorm() + 0.5 * m2 * rig.p.v[1].squaredNorm();
  EXPECT_NEAR(ke_before - ke_after, 0.5 * mu * 1.5 * 1.5, 1e-14);
  EXPECT_EQ(ctx.counters.sum["clamp_pairs"], 1.0);
  EXPECT_EQ(ctx.counters.sum["clamp_particles"], 2.0);
  // The fraction is of the step's fluid (StepContext::fluid: the scene's, less what was removed
  // outside the domain), not of the scene's: here a run that has 8 fluid particles left.
  auto later = rig.context(1e-4);
  later.fluid = 8;
  IncompressibilityClamp<2>(model, Vec<2>::Zero()).run(later);
  EXPECT_EQ(later.counters.sum["clamp_particles"], 0.0);  // the pair already sits at xi
  EXPECT_EQ(ctx.counters.sum["clamp_fraction"], 0.0);     // the first context has no fluid count
  rig.p.x[1] = rig.p.x[0] + Vec<2>(R, 0.0);               // compressed again
  IncompressibilityClamp<2>(model, Vec<2>::Zero()).run(later);
  EXPECT_EQ(later.counters.sum["clamp_fraction"], 2.0 / 8.0);
}

TEST(HybridClampTest, NoClampOutsideXi) {
  const auto model = model2d();
  Rig rig;
  rig.p.push_back(Vec<2>(0.5, 0.5), Vec<2>::Zero(), 0.1, 0, Kind::Fluid);
  rig.p.push_back(Vec<2>(0.5 + 1.001 * model->xi, 0.5), Vec<2>::Zero(), 0.1, 1, Kind::Fluid);
  rig.finish(hybrid_fields());
  auto ctx = rig.context(1e-4);
  PotentialPressure<2> potential(model);
  IncompressibilityClamp<2> clamp(model, Vec<2>::Zero());
  const auto x0 = rig.p.x;
  potential.run(ctx);
  clamp.run(ctx);
  EXPECT_EQ(rig.p.x[0], x0[0]);
  EXPECT_EQ(rig.p.x[1], x0[1]);
  EXPECT_EQ(rig.p.u[0], 0.0);
  EXPECT_EQ(ctx.counters.sum["clamp_pairs"], 0.0);
}

// A compressed random cloud: the clamped state and heat are the same for any storage order,
// and total momentum of the corrections is zero.
TEST(HybridClampTest, IndependentOfParticleOrder) {
  const auto model = model2d();
  std::mt19937 gen(4u);
  std::uniform_real_distribution<double> u(0.45, 0.55);
  std::vector<Vec<2>> xs;
  for (int i = 0; i < 120; ++i) xs.emplace_back(u(gen), u(gen));  // ~0.9 dx apart on average
  auto run = [&](const std::vector<std::size_t>& order) {
    Rig rig;
    for (std::size_t k : order)
      rig.p.push_back(xs[k], Vec<2>::Zero(), 0.1 + 0.001 * k, k, Kind::Fluid);
    rig.finish(hybrid_fields());
    auto ctx = rig.context(1e-4);
    PotentialPressure<2> potential(model);
    IncompressibilityClamp<2> clamp(model, Vec<2>::Zero());
    potential.run(ctx);
    const auto before = rig.p.x;
    clamp.run(ctx);
    Vec<2> momentum = Vec<2>::Zero();
    for (std::size_t i = 0; i < rig.p.size(); ++i)
      momentum += rig.p.m[i] * (rig.p.x[i] - before[i]);
    EXPECT_NEAR(momentum.norm(), 0.0, 1e-15);
    EXPECT_GT(ctx.counters.sum["clamp_pairs"], 10.0);
    std::vector<std::pair<Vec<2>, double>> by_id(120);
    for (std::size_t i = 0; i < rig.p.size(); ++i) by_id[rig.p.id[i]] = {rig.p.x[i], rig.p.u[i]};
    return by_id;
  };
  std::vector<std::size_t> order(120);
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  const auto a = run(order);
  std::shuffle(order.begin(), order.end(), gen);
  const auto b = run(order);
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].first, b[k].first) << "particle " << k;
    EXPECT_EQ(a[k].second, b[k].second) << "particle " << k;
  }
}

TEST(HybridDensityTest, ZeroDisplacementIsSummationDensity) {
  Rig rig;
  std::mt19937 gen(8u);
  std::uniform_real_distribution<double> u(0.3, 0.7);
  for (int i = 0; i < 300; ++i)
    rig.p.push_back(Vec<2>(u(gen), u(gen)), Vec<2>::Zero(), 0.05, i, Kind::Fluid);
  rig.finish(hybrid_fields());
  auto ctx = rig.context(1e-3);  // zero velocity and accelerations: zero displacement
  DisplacementDensity<2> density(1.5);
  density.run(ctx);
  std::vector<double> reference(rig.p.size());
  rig.nl.select(rig.p, rig.W, /*cache_w=*/true, /*cache_g=*/true, &reference);
  // The reference sums the list's W, rounded to PairReal (float by default): each
  // positive term within half an ulp, 2^-24 relative, so the sum too (plus double rounding).
  const double tol = 0.5 * std::numeric_limits<PairReal>::epsilon() + 1e-12;
  for (std::size_t i = 0; i < rig.p.size(); ++i)
    EXPECT_NEAR(rig.p.rho[i], reference[i], tol * reference[i]);
}

TEST(HybridViscosityTest, GalileanInvariantAndAntisymmetric) {
  Rig rig;
  std::mt19937 gen(2u);
  std::uniform_real_distribution<double> u(0.45, 0.55), v(-1.0, 1.0);
  for (int i = 0; i < 80; ++i)
    rig.p.push_back(Vec<2>(u(gen), u(gen)), Vec<2>(v(gen), v(gen)), 0.1, i, Kind::Fluid);
  rig.finish(hybrid_fields());
  std::fill(rig.p.rho.begin(), rig.p.rho.end(), kRho0);
  DampedViscosity<2> visc(1e-3, 0.5 * kSupport * kDx, kSupport * kDx);
  auto ctx = rig.context(1e-4);
  visc.run(ctx);
  const auto a = rig.p.a;
  // Antisymmetric pair forces: total momentum change is zero.
  Vec<2> total = Vec<2>::Zero();
  for (std::size_t i = 0; i < rig.p.size(); ++i) total += rig.p.m[i] * a[i];
  double scale = 0.0;
  for (std::size_t i = 0; i < rig.p.size(); ++i) scale += rig.p.m[i] * a[i].norm();
  EXPECT_GT(scale, 0.0);
  EXPECT_NEAR(total.norm(), 0.0, 1e-12 * scale);
  // Add a uniform velocity: accelerations do not change.
  for (auto& vi : rig.p.v) vi += Vec<2>(3.0, -2.0);
  for (auto& ai : rig.p.a) ai.setZero();
  visc.run(ctx);
  for (std::size_t i = 0; i < rig.p.size(); ++i)
    EXPECT_NEAR((rig.p.a[i] - a[i]).norm(), 0.0, 1e-9 * scale);
  // Uniform translation alone: no force.
  for (auto& vi : rig.p.v) vi = Vec<2>(3.0, -2.0);
  for (auto& ai : rig.p.a) ai.setZero();
  visc.run(ctx);
  for (std::size_t i = 0; i < rig.p.size(); ++i) EXPECT_EQ(rig.p.a[i].norm(), 0.0);
}

}  // namespace
}  // namespace hybridsph
