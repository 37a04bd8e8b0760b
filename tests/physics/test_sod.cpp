// Sod's shock tube (Sod 1978) with the classical compressible SPH of method gas, against the
// exact Riemann solution (tests/support/riemann.hpp, Toro 2009 ch. 4) at t = 0.15:
//   - EqualMass (cases/sod_equal_mass.yaml, the standard convergence setup): the L1 density
//     error over x in [-0.4, 0.4] below a bound from the literature, the total energy
//     conserved, the shock where the exact solution puts it;
//   - PaperSetup (cases/sod_paper.yaml, the paper's 1200/300 particles and dt = 4e-4): the
//     same energy and shock checks; its L1 error is printed, not bounded (the literature bound
//     below is for the equal-mass setup).
//
// Measured numbers are printed on rank 0 for the report. The bounds are fixed from the sources
// named below, never from the measured values: if the physics fails, this test fails.
#include "hybridsph/case.hpp"
#include "hybridsph/output.hpp"
#include "hybridsph/simulation.hpp"
#include "support/riemann.hpp"

#include "support/run_support.hpp"

#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <numeric>
#include <string>
#include <vector>

namespace hybridsph {
namespace {

using testing::json_number;
using testing::read_text;
using testing::shared_temp_dir;

constexpr double kGamma = 1.4;
constexpr double kTime = 0.15;
constexpr double kXmin = -0.4, kXmax = 0.4;  // the range the padded tube leaves undisturbed
const riemann::GasState kLeft{1.0, 0.0, 1.0};
const riemann::GasState kRight{0.125, 0.0, 0.1};

// L1 bound for the density, mean |rho - rho_exact| over [-0.4, 0.4] (integral / length).
// Source: the density L1 errors that SPH method papers report for the 1D Sod tube with a few
// hundred to a thousand particles and standard artificial viscosity are of order 1e-2 (Price
// 2012, JCP 231, 759; Puri & Ramachandran 2014, JCP 270, 432). CAUTION: this is the
// order of magnitude as remembered by the author of this test; the tables themselves could not
// be retrieved while writing it (no access to the papers). Replace it with a quoted number.
constexpr double kL1Bound = 1.0e-2;
// Energy: the momentum and energy equations conserve E = sum m (v^2/2 + u) exactly in time-
// continuous form; symplectic Euler adds a first-order error, dt^2/2 sum m |a|^2 per step,
// largest at the shock. 1 % over the run is the bound for "conserved up to the time error".
constexpr double kEnergyBound = 1.0e-2;
// Shock position: within 3 smoothing lengths h (= support / 2, cubic spline) of the exact one.
constexpr double kShockLengths = 3.0;

/// Speed of the right-moving shock (Toro 2009, ch. 4: S_R from the star pressure).
double shock_speed(const riemann::StarState& star) {
  const double cr = riemann::sound_speed(kRight, kGamma);
  return kRight.u + cr * std::sqrt((kGamma + 1) / (2 * kGamma) * star.p / kRight.p +
                                   (kGamma - 1) / (2 * kGamma));
}

double total_energy(const SnapshotData& s) {
  const auto& m = s.field("mass");
  const auto& v = s.field("velocity");
  const auto& u = s.field("internal_energy");
  double e = 0.0;
  for (std::int64_t i = 0; i < s.count; ++i) {
    double v2 = 0.0;
    for (int k = 0; k < 3; ++k) v2 += v[3 * i + k] * v[3 * i + k];
    e += m[i] * (0.5 * v2 + u[i]);
  }
  return e;
}

struct SodResult {
  double l1 = 0.0;            ///< integral of |rho - exact| over [-0.4, 0.4] / 0.8
  double l1_particles = 0.0;  ///< mean |rho - exact| over the particles there (splash's norm)
  double energy_drift = 0.0;  ///< (E_end - E_0) / E_0
  double shock = 0.0, shock_exact = 0.0, h = 0.0;
  double time = 0.0, wall = 0.0;
};

/// Runs the case on all ranks; rank 0 reads the first and the last snapshot and measures.
SodResult run_sod(const std::string& case_name, const std::vector<std::string>& overrides = {}) {
  const Case c =
      parse_case(std::string(HYBRIDSPH_SOURCE_DIR) + "/cases/" + case_name + ".yaml", overrides);
  const auto dir = shared_temp_dir(case_name);
  RunOptions options;
  options.progress = false;
  options.output_dir = dir;
  const double wall0 = MPI_Wtime();
  EXPECT_EQ(run_case(MPI_COMM_WORLD, c, options), 0);
  SodResult r;
  r.wall = MPI_Wtime() - wall0;
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (rank == 0) {
    const auto first = read_snapshot(dir / "snapshot_00000.h5", "fluid");
    const auto last = read_snapshot(dir / "snapshot_00001.h5", "fluid");
    r.time = last.time;
    r.energy_drift = (total_energy(last) - total_energy(first)) / total_energy(first);

    const auto& pos = last.field("position");
    const auto& rho = last.field("density");
    const auto& pr = last.field("pressure");
    const auto& m = last.field("mass");
    std::vector<double> x;
    std::vector<std::int64_t> in_range;
    for (std::int64_t i = 0; i < last.count; ++i) {
      const double xi = pos[3 * i];
      if (xi >= kXmin && xi <= kXmax) {
        x.push_back(xi);
        in_range.push_back(i);
      }
    }
    const auto exact = riemann::exact_profile(kLeft, kRight, kGamma, 0.0, last.time, x);
    double integral = 0.0, sum = 0.0;
    for (std::size_t k = 0; k < x.size(); ++k) {
      const std::int64_t i = in_range[k];
      const double err = std::abs(rho[i] - exact[k].rho);
      integral += err * m[i] / rho[i];  // particle volume m / rho as the quadrature weight
      sum += err;
    }
    r.l1 = integral / (kXmax - kXmin);
    r.l1_particles = x.empty() ? 0.0 : sum / static_cast<double>(x.size());

    // Shock: the rightmost particle whose pressure is above the middle of the jump p* -> p_R
    // (the pressure is continuous at the contact, so its only jump on the right is the shock).
    const auto star = riemann::solve_star(kLeft, kRight, kGamma);
    const double p_mid = 0.5 * (star.p + kRight.p);
    r.shock = -1e300;
    for (std::int64_t i = 0; i < last.count; ++i)
      if (pos[3 * i] > 0.0 && pos[3 * i] <= kXmax && pr[i] > p_mid)
        r.shock = std::max(r.shock, pos[3 * i]);
    r.shock_exact = shock_speed(star) * last.time;
    r.h = 0.5 * c.kernel.support * c.dx;
    std::filesystem::remove_all(dir);
  }
  MPI_Barrier(MPI_COMM_WORLD);
  return r;
}

void print(const std::string& name, const SodResult& r) {
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (rank != 0) return;
  std::cout << "[sod] " << name << ": t = " << r.time << ", L1(rho) over [-0.4, 0.4] = " << r.l1
            << " (integral), " << r.l1_particles << " (particle mean); energy drift "
            << r.energy_drift << "; shock at " << r.shock << " (exact " << r.shock_exact
            << ", h = " << r.h << "); wall " << r.wall << " s\n";
}

TEST(SodTest, EqualMass) {
  const SodResult r = run_sod("sod_equal_mass");
  print("sod_equal_mass", r);
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (rank != 0) return;
  EXPECT_NEAR(r.time, kTime, 1e-9);
  EXPECT_LT(r.l1, kL1Bound) << "L1 density error above the literature bound";
  EXPECT_LT(std::abs(r.energy_drift), kEnergyBound) << "total energy not conserved";
  EXPECT_LT(std::abs(r.shock - r.shock_exact), kShockLengths * r.h) << "shock misplaced";
}

TEST(SodTest, PaperSetup) {
  const SodResult r = run_sod("sod_paper");
  print("sod_paper", r);
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (rank != 0) return;
  EXPECT_NEAR(r.time, kTime, 1e-9);
  EXPECT_LT(std::abs(r.energy_drift), kEnergyBound) << "total energy not conserved";
  EXPECT_LT(std::abs(r.shock - r.shock_exact), kShockLengths * r.h) << "shock misplaced";
}

// The hybrid's compressible reading (docs/method.md, open point 9), the same two setups: both
// runs are reported against the exact solution whichever wins; the test asserts what must hold
// for any reading (energy conservation, shock position), not which one is more accurate.
TEST(SodTest, HybridFlavour) {
  for (const std::string name : {"sod_equal_mass", "sod_paper"}) {
    const SodResult r = run_sod(name, {"method.flavour=hybrid"});
    print(name + " (hybrid)", r);
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    if (rank != 0) continue;
    EXPECT_NEAR(r.time, kTime, 1e-9);
    EXPECT_LT(std::abs(r.energy_drift), kEnergyBound) << name << ": total energy not conserved";
    EXPECT_LT(std::abs(r.shock - r.shock_exact), kShockLengths * r.h)
        << name << ": shock misplaced";
  }
}

}  // namespace
}  // namespace hybridsph
