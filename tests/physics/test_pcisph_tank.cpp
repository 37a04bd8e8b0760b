// PCISPH (method pcisph) in a 2D tank at rest: water 0.4 m wide and 0.4 m deep on a
// dx = 0.01 m lattice (1,600 particles) between walls at x-, x+ and y-, under gravity, for
// 0.3 s of simulated time, on the ranks of the test's communicator.
//   - every step's predicted density error meets the solver's 1 % target (the per-step
//     maximum over ranks, "pcisph_density_error" in DIR/summary.json), and the density of the
//     actual states never exceeds rho0 by more than that either;
//   - at the end the pressure of the fluid within 2 dx of the bottom averages to the
//     hydrostatic rho0 g (H - y) at its mean height y, within 5 %;
//   - no fluid particle ever leaves the tank.
// The measured numbers (iterations, errors, bottom pressure) are printed on rank 0.
//
// The step is fixed (2e-4 s, 1,500 steps, no shorter last step): PCISPH restarts each step at
// p = 0, so its pressure scales like 1/dt^2 times the remaining density error, and a last step
// shortened to reach t_end exactly would print a distorted pressure.
#include "hybridsph/case.hpp"
#include "hybridsph/output.hpp"
#include "hybridsph/simulation.hpp"
#include "methods/pcisph/method.hpp"

#include "support/mpi_checks.hpp"
#include "support/run_support.hpp"

#include <gtest/gtest.h>
#include <mpi.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

namespace hybridsph {
namespace {

using testing::json_number;
using testing::on_rank0;
using testing::read_text;
using testing::shared_temp_dir;

constexpr double kRho0 = 1000.0, kG = 9.81, kDepth = 0.4, kWidth = 0.4, kDx = 0.01;
constexpr double kTarget = 0.01;         // method.density_error of the case below
constexpr double kPressureBound = 0.05;  // relative bottom-pressure error
constexpr int kSnapshots = 7;            // t = 0, 0.05, ..., 0.3

const char* kTank = R"(
name: pcisph_tank
dimension: 2
domain: {lo: [0.0, 0.0], hi: [0.4, 0.6]}
resolution: {dx: 0.01}
kernel: {type: cubic, support: 2.6}
fluid:
  - box: {lo: [0.0, 0.0], hi: [0.4, 0.4]}
walls: {sides: [x-, x+, y-], layers: 3}
material: {rho0: 1000.0}
method: {type: pcisph, density_error: 0.01, min_iterations: 3, max_iterations: 50}
time: {end: 0.3, dt: 2.0e-4}
output: {interval: 0.05, fields: [velocity, density, pressure]}
effects:
  gravity: [0.0, -9.81]
  viscosity: {model: artificial, alpha: 0.05}
)";

TEST(PcisphTankTest, HydrostaticAtRest) {
  const Case c = parse_case_text(kTank, "pcisph_tank.yaml");
  const auto dir = shared_temp_dir("pcisph_tank");
  RunOptions options;
  options.progress = false;
  options.output_dir = dir;
  const double wall0 = MPI_Wtime();
  ASSERT_EQ(run_case(MPI_COMM_WORLD, c, options), 0);
  const double wall = MPI_Wtime() - wall0;
  // rank 0's checks in a function of their own: a failed ASSERT still reaches the barrier
  on_rank0([&] {
    // Per-step density error (predicted, at the last corrector pass) and iterations.
    const std::string json = read_text(dir / "summary.json");
    const double err_max = json_number(json, "pcisph_density_error", "max");
    const double err_mean = json_number(json, "pcisph_density_error", "mean");
    const double it_mean = json_number(json, "pcisph_iterations", "mean");
    const double it_max = json_number(json, "pcisph_iterations", "max");
    const double actual = json_number(json, "", "max_density_error");
    const double steps = json_number(json, "", "steps");
    EXPECT_LT(err_max, kTarget) << "a step missed the PCISPH density-error target";
    EXPECT_LT(actual, kTarget) << "the density of a stepped state exceeded the target";
    EXPECT_GE(it_mean, c.method.get<PcisphParams>().min_iterations);

    // Containment at every snapshot; bottom pressure at the last one.
    bool inside = true;
    double p_bottom = 0.0, y_bottom = 0.0;
    int n_bottom = 0;
    for (int s = 0; s < kSnapshots; ++s) {
      char name[64];
      std::snprintf(name, sizeof name, "snapshot_%05d.h5", s);
      const auto snap = read_snapshot(dir / name, "fluid");
      const auto& x = snap.field("position");
      for (std::int64_t i = 0; i < snap.count; ++i) {
        const double xi = x[3 * i], yi = x[3 * i + 1];
        if (!(xi >= 0.0 && xi <= kWidth && yi >= 0.0 && yi <= 0.6)) inside = false;
      }
      if (s + 1 < kSnapshots) continue;
      EXPECT_NEAR(snap.time, 0.3, 1e-9);
      const auto& p = snap.field("pressure");
      for (std::int64_t i = 0; i < snap.count; ++i)
        if (x[3 * i + 1] < 2.0 * kDx) {
          p_bottom += p[i];
          y_bottom += x[3 * i + 1];
          ++n_bottom;
        }
    }
    EXPECT_TRUE(inside) << "a fluid particle left the tank";
    ASSERT_GT(n_bottom, 0);
    p_bottom /= n_bottom;
    y_bottom /= n_bottom;
    const double p_ref = kRho0 * kG * (kDepth - y_bottom);
    const double rel = (p_bottom - p_ref) / p_ref;
    const double rel_gH = (p_bottom - kRho0 * kG * kDepth) / (kRho0 * kG * kDepth);
    std::cout << "[pcisph tank] " << steps << " steps, wall " << wall << " s; iterations mean "
              << it_mean << " max " << it_max << "; predicted density error mean " << err_mean
              << " max " << err_max << "; actual max density error " << actual
              << "; bottom pressure " << p_bottom << " Pa over " << n_bottom
              << " particles at mean y " << y_bottom << " m: rho0 g (H - y) = " << p_ref
              << " Pa (error " << rel << "), rho0 g H = " << kRho0 * kG * kDepth << " Pa (error "
              << rel_gH << ")\n";
    EXPECT_LT(std::abs(rel), kPressureBound) << "bottom pressure not hydrostatic";
    std::filesystem::remove_all(dir);
  });
  MPI_Barrier(MPI_COMM_WORLD);
}

}  // namespace
}  // namespace hybridsph
