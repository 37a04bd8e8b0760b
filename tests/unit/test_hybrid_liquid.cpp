// The pair forces of the hybrid's liquid readings (src/methods/hybrid/liquid.hpp):
// the core acts only inside its contact distance (never at the rest spacing), the clamp caps it
// at xi = r_core (1 - eta)^(1/D), the cohesion is the potential's attractive branch scaled to
// the surface tension asked for (Kirkwood-Buff integral, recomputed here from energy()), and
// force = -dU/dR for both parts.
#include "methods/hybrid/liquid.hpp"
#include "methods/hybrid/method.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <numbers>

namespace hybridsph {
namespace {

constexpr double kDx = 0.02, kRho0 = 1000.0, kSupport = 2.6, kC0 = 62.6, kSigma = 0.0728;

HybridModel model(int dim) {
  HybridParams params;  // Fig. 1 of the paper, eta = 1 %
  return HybridModel(dim, kSupport, kDx, kRho0, kC0, params, LatticeKind::ClosePacked);
}

TEST(HybridLiquidPairs, CoreActsOnlyInsideItsContactDistance) {
  const HybridModel m = model(2);
  const LiquidPairs pairs(m, 2, kDx, 0.7, kSigma, 0.01, true, true);
  EXPECT_DOUBLE_EQ(pairs.r_core, 0.7 * kDx);
  EXPECT_DOUBLE_EQ(pairs.xi, 0.7 * kDx * std::sqrt(0.99));
  EXPECT_EQ(pairs.core_force(0.7 * kDx), 0.0);
  EXPECT_EQ(pairs.core_force(kDx), 0.0);  // the cubic rest spacing: no core force at rest
  EXPECT_GT(pairs.core_force(0.699 * kDx), 0.0);
  EXPECT_DOUBLE_EQ(pairs.core_force(0.5 * kDx), pairs.force_c);  // capped inside xi
  EXPECT_GT(pairs.force_c, 0.0);
}

TEST(HybridLiquidPairs, ForceIsMinusDerivativeOfEnergy) {
  const HybridModel m = model(2);
  const LiquidPairs pairs(m, 2, kDx, 0.7, kSigma, 0.01, true, true);
  for (double R : {0.695, 0.75, 1.2, 1.6, 2.0, 2.5}) {
    const double r = R * kDx, d = 1e-7 * kDx;
    const double numeric = -(pairs.energy(r + d) - pairs.energy(r - d)) / (2 * d);
    EXPECT_NEAR(pairs.force(r), numeric, 1e-5 * (std::abs(numeric) + pairs.force_c)) << R;
  }
}

TEST(HybridLiquidPairs, CohesionGivesTheAskedSurfaceTension) {
  for (int dim : {2, 3}) {
    const HybridModel m = model(dim);
    const LiquidPairs pairs(m, dim, kDx, 0.7, kSigma, 0.01, false, false);
    EXPECT_EQ(pairs.core_force(0.5 * kDx), 0.0);
    // gamma = -(n^2/4) int d^D r u(r) |r_z|, by the trapezoid rule on the cohesion's energy
    const double n = 1.0 / std::pow(kDx, dim);
    const int steps = 20000;
    double integral = 0.0;
    for (int k = 0; k <= steps; ++k) {
      const double r = k * pairs.support / steps;
      const double w = (k == 0 || k == steps) ? 0.5 : 1.0;
      integral += w * std::pow(r, dim) * pairs.energy(r) * (pairs.support / steps);
    }
    const double gamma = dim == 2 ? -n * n * integral : -0.5 * std::numbers::pi * n * n * integral;
    std::cout << "[liquid pairs] D " << dim << ": calibrated potential's surface tension "
              << pairs.gamma_paper << " N/m, cohesion kappa " << pairs.kappa << ", core F_C "
              << pairs.force_c << "\n";
    EXPECT_NEAR(gamma, kSigma, 1e-3 * kSigma) << dim;
    EXPECT_GT(pairs.kappa, 0.0);
    EXPECT_LT(pairs.cohesion_force(1.5 * kDx), 0.0);  // attractive
  }
}

}  // namespace
}  // namespace hybridsph
