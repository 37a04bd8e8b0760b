// Exact Riemann solver for the ideal-gas Euler equations (Toro 2009, chapter 4).
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "support/riemann.hpp"

namespace hybridsph::riemann {
namespace {

constexpr double kGamma = 1.4;
const GasState kSodLeft{1.0, 0.0, 1.0};
const GasState kSodRight{0.125, 0.0, 0.1};

void expect_state_eq(const GasState& a, const GasState& b, double rel) {
  EXPECT_NEAR(a.rho, b.rho, rel * std::abs(b.rho));
  EXPECT_NEAR(a.u, b.u, rel * (std::abs(b.u) + 1e-300) + 1e-15);
  EXPECT_NEAR(a.p, b.p, rel * std::abs(b.p));
}

TEST(Riemann, SodStarStateMatchesReference) {
  // Source: data/reference/README.md, "Sod shock tube, exact star state for the
  // paper's states" (gamma = 1.4; left (1, 0, 1), right (0.125, 0, 0.1)).
  const StarState s = solve_star(kSodLeft, kSodRight, kGamma);
  EXPECT_NEAR(s.p, 0.30313017805064707, 1e-10 * 0.30313017805064707);
  EXPECT_NEAR(s.u, 0.92745262004895057, 1e-10 * 0.92745262004895057);
  EXPECT_NEAR(s.rho_l, 0.42631942817849544, 1e-10 * 0.42631942817849544);
  EXPECT_NEAR(s.rho_r, 0.26557371170530708, 1e-10 * 0.26557371170530708);
  EXPECT_EQ(s.left, Wave::Rarefaction);
  EXPECT_EQ(s.right, Wave::Shock);
}

TEST(Riemann, Toro123ProblemStarState) {
  // Toro (2009), Table 4.1 test 2 (the "123 problem": left (1, -2, 0.4), right (1, 2, 0.4))
  // and Table 4.3: p* = 0.00189, u* = 0.00000, rho*L = rho*R = 0.02185 (printed digits).
  const StarState s = solve_star({1.0, -2.0, 0.4}, {1.0, 2.0, 0.4}, kGamma);
  EXPECT_NEAR(s.p, 0.00189, 0.5e-5);
  EXPECT_NEAR(s.u, 0.0, 1e-12);
  EXPECT_NEAR(s.rho_l, 0.02185, 0.5e-5);
  EXPECT_NEAR(s.rho_r, 0.02185, 0.5e-5);
  EXPECT_EQ(s.left, Wave::Rarefaction);
  EXPECT_EQ(s.right, Wave::Rarefaction);
}

TEST(Riemann, ToroStrongBlastStarState) {
  // Toro (2009), Table 4.1 test 3 (left (1, 0, 1000), right (1, 0, 0.01)) and Table 4.3:
  // p* = 460.894, u* = 19.5975, rho*L = 0.57506, rho*R = 5.99924.
  const StarState s = solve_star({1.0, 0.0, 1000.0}, {1.0, 0.0, 0.01}, kGamma);
  EXPECT_NEAR(s.p, 460.894, 0.5e-3);
  EXPECT_NEAR(s.u, 19.5975, 0.5e-4);
  EXPECT_NEAR(s.rho_l, 0.57506, 0.5e-5);
  EXPECT_NEAR(s.rho_r, 5.99924, 0.5e-5);
}

TEST(Riemann, IdenticalStatesGiveNoWave) {
  const GasState w{0.7, 0.3, 2.5};
  const StarState s = solve_star(w, w, kGamma);
  EXPECT_NEAR(s.p, w.p, 1e-13 * w.p);
  EXPECT_NEAR(s.u, w.u, 1e-13);
  EXPECT_NEAR(s.rho_l, w.rho, 1e-13);
  EXPECT_NEAR(s.rho_r, w.rho, 1e-13);
  for (double xt : {-10.0, -1.0, 0.0, 0.3, 1.0, 10.0})
    expect_state_eq(sample(w, w, kGamma, xt), w, 1e-13);
}

TEST(Riemann, FarFieldReturnsTheInputStates) {
  const GasState l = sample(kSodLeft, kSodRight, kGamma, -100.0);
  const GasState r = sample(kSodLeft, kSodRight, kGamma, 100.0);
  EXPECT_EQ(l.rho, kSodLeft.rho);
  EXPECT_EQ(l.u, kSodLeft.u);
  EXPECT_EQ(l.p, kSodLeft.p);
  EXPECT_EQ(r.rho, kSodRight.rho);
  EXPECT_EQ(r.u, kSodRight.u);
  EXPECT_EQ(r.p, kSodRight.p);
}

TEST(Riemann, MirroredProblemGivesMirroredSolution) {
  const GasState l{1.0, 0.5, 1.0}, r{0.2, -0.3, 0.15};
  const StarState a = solve_star(l, r, kGamma);
  const StarState b = solve_star({r.rho, -r.u, r.p}, {l.rho, -l.u, l.p}, kGamma);
  EXPECT_NEAR(a.p, b.p, 1e-13 * a.p);
  EXPECT_NEAR(a.u, -b.u, 1e-13);
  EXPECT_NEAR(a.rho_l, b.rho_r, 1e-13);
  for (double xt = -2.0; xt <= 2.0; xt += 0.05) {
    const GasState wa = sample(l, r, a, kGamma, xt);
    const GasState wb = sample({r.rho, -r.u, r.p}, {l.rho, -l.u, l.p}, b, kGamma, -xt);
    if (std::abs(xt - a.u) < 1e-9) continue;  // on the contact itself
    expect_state_eq(wa, {wb.rho, -wb.u, wb.p}, 1e-12);
  }
}

TEST(Riemann, RankineHugoniotHoldsAcrossTheSodShock) {
  const StarState s = solve_star(kSodLeft, kSodRight, kGamma);
  // Shock speed from mass conservation, then momentum and energy must balance with it.
  const GasState& R = kSodRight;
  const GasState S{s.rho_r, s.u, s.p};
  const double speed = (S.rho * S.u - R.rho * R.u) / (S.rho - R.rho);
  auto E = [](const GasState& w) { return w.p / (kGamma - 1) + 0.5 * w.rho * w.u * w.u; };
  const double mom = (S.rho * S.u * S.u + S.p) - (R.rho * R.u * R.u + R.p);
  EXPECT_NEAR(mom, speed * (S.rho * S.u - R.rho * R.u), 1e-12);
  const double ene = S.u * (E(S) + S.p) - R.u * (E(R) + R.p);
  EXPECT_NEAR(ene, speed * (E(S) - E(R)), 1e-12);
  // The sampled profile jumps exactly there.
  EXPECT_NEAR(sample(kSodLeft, kSodRight, kGamma, speed - 1e-9).p, s.p, 1e-12);
  EXPECT_EQ(sample(kSodLeft, kSodRight, kGamma, speed + 1e-9).p, R.p);
}

TEST(Riemann, RarefactionFanIsIsentropicWithConstantInvariant) {
  const StarState s = solve_star(kSodLeft, kSodRight, kGamma);
  const double aL = sound_speed(kSodLeft, kGamma);
  const double head = -aL;
  const double tail = s.u - sound_speed({s.rho_l, s.u, s.p}, kGamma);
  const double entropy = kSodLeft.p / std::pow(kSodLeft.rho, kGamma);
  const double invariant = kSodLeft.u + 2 * aL / (kGamma - 1);
  for (int k = 0; k <= 20; ++k) {
    const double xt = head + (tail - head) * k / 20.0;
    const GasState w = sample(kSodLeft, kSodRight, kGamma, xt);
    EXPECT_NEAR(w.p / std::pow(w.rho, kGamma), entropy, 1e-12);
    EXPECT_NEAR(w.u + 2 * sound_speed(w, kGamma) / (kGamma - 1), invariant, 1e-12);
    EXPECT_NEAR(w.u - sound_speed(w, kGamma), xt, 1e-12);  // the characteristic through x/t
  }
}

TEST(Riemann, StarRegionsHoldTheStarState) {
  // Between the fan tail and the contact: rho*L; between the contact and the shock: rho*R.
  const StarState s = solve_star(kSodLeft, kSodRight, kGamma);
  const double tail = s.u - sound_speed({s.rho_l, s.u, s.p}, kGamma);
  const double shock = (s.rho_r * s.u) / (s.rho_r - kSodRight.rho);  // mass balance, u_R = 0
  // Just outside the fan the fan formula would extrapolate: the edges must be sharp.
  const double head = -sound_speed(kSodLeft, kGamma);
  expect_state_eq(sample(kSodLeft, kSodRight, kGamma, head - 1e-6), kSodLeft, 1e-15);
  expect_state_eq(sample(kSodLeft, kSodRight, kGamma, tail + 1e-6), {s.rho_l, s.u, s.p}, 1e-14);
  for (int k = 1; k < 10; ++k) {
    const double left_xt = tail + (s.u - tail) * k / 10.0;
    expect_state_eq(sample(kSodLeft, kSodRight, kGamma, left_xt), {s.rho_l, s.u, s.p}, 1e-14);
    const double right_xt = s.u + (shock - s.u) * k / 10.0;
    expect_state_eq(sample(kSodLeft, kSodRight, kGamma, right_xt), {s.rho_r, s.u, s.p}, 1e-14);
  }
}

TEST(Riemann, ProfileAtTimeZeroIsTheInitialData) {
  const std::vector<double> x{-0.5, -1e-12, 0.0, 0.25};
  const std::vector<GasState> w = exact_profile(kSodLeft, kSodRight, kGamma, 0.0, 0.0, x);
  EXPECT_EQ(w[0].rho, 1.0);
  EXPECT_EQ(w[1].rho, 1.0);
  EXPECT_EQ(w[2].rho, 0.125);
  EXPECT_EQ(w[3].p, 0.1);
}

TEST(Riemann, SodProfileAtPaperTimeHasContactAtUStarT) {
  // The paper's case: discontinuity at x0 = 0, t = 0.15.
  const double t = 0.15;
  const StarState s = solve_star(kSodLeft, kSodRight, kGamma);
  const double xc = s.u * t;
  const std::vector<GasState> w =
      exact_profile(kSodLeft, kSodRight, kGamma, 0.0, t, {xc - 1e-9, xc + 1e-9});
  EXPECT_NEAR(w[0].rho, s.rho_l, 1e-12);
  EXPECT_NEAR(w[1].rho, s.rho_r, 1e-12);
  EXPECT_NEAR(w[0].p, w[1].p, 1e-15);
  EXPECT_NEAR(internal_energy(kSodLeft, kGamma), 2.5, 1e-15);
  EXPECT_NEAR(internal_energy(kSodRight, kGamma), 2.0, 1e-15);
}

TEST(Riemann, RefusesVacuumAndUnphysicalStates) {
  EXPECT_THROW(solve_star({1, -10, 0.4}, {1, 10, 0.4}, kGamma), std::domain_error);
  EXPECT_THROW(solve_star({0, 0, 1}, kSodRight, kGamma), std::invalid_argument);
  EXPECT_THROW(solve_star(kSodLeft, {1, 0, -1}, kGamma), std::invalid_argument);
  EXPECT_THROW(solve_star(kSodLeft, kSodRight, 1.0), std::invalid_argument);
  EXPECT_THROW(exact_profile(kSodLeft, kSodRight, kGamma, 0, -1, {0.0}), std::invalid_argument);
}

}  // namespace
}  // namespace hybridsph::riemann
