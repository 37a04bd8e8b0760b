// DFSPH (method dfsph, Bender & Koschier 2015/2017) on the ranks of the test's communicator.
//
// DfsphTest.HydrostaticTank: a 2D tank at rest, water 0.4 m wide and 0.4 m deep on a
// dx = 0.02 m lattice (400 particles, 20 layers) between walls at x-, x+ and y-, under gravity,
// for 0.3 s, with the method's defaults (density_error 0.01 %, divergence_error 0.1 %, 2 to 100
// iterations):
//   - every step's average density error meets the solver's target ("dfsph_density_error",
//     the per-step average of the constant-density solver at its last pass, in summary.json);
//   - at the end the pressure of the fluid within 2 dx of the bottom averages to the hydrostatic
//     rho0 g (H - y) at its mean height y within 2 % (issue 6: "bottom pressure within 2 % of
//     rho0 g H"; the particles sit dx/2 and 3 dx/2 above the floor, so their hydrostatic pressure
//     is rho0 g (H - y), not rho0 g H: both are printed);
//   - no fluid particle ever leaves the tank.
// At dx = 0.01 m (1,600 particles, 40 layers) the same tank ends at -1.1 %, but some of the
// first steps (the column starts without pressure) reach the 100-iteration cap with an average
// error of 0.017 %: measured, reported in docs/method.md; this test keeps the resolution at which
// the defaults meet the target on every step.
//
// DfsphTest.DamBreakSurgeFront[Full]: the 2D dam break of cases/dam_break_2d.yaml (a column
// a = 1 m wide, 2 m high) with method dfsph; the surge front Z = x_front / a (the largest x of
// the fluid below 5 cm, as scripts/compare_methods.py measures it) at every snapshot with
// T = t sqrt(2 g / a) in [1, 3] is within 15 % of Martin & Moyce (1952)
// (data/reference/dam_break_surge_front.csv, interpolated in T over all its Martin & Moyce
// rows, as the script does). The fast variant runs the case at dx = 0.04 m (1,250 particles),
// the full one (label slow) at the case's dx = 0.02 m.
#include "hybridsph/case.hpp"
#include "hybridsph/output.hpp"
#include "hybridsph/simulation.hpp"

#include "support/mpi_checks.hpp"
#include "support/reference.hpp"
#include "support/run_support.hpp"

#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace hybridsph {
namespace {

using testing::json_number;
using testing::on_rank0;
using testing::read_text;
using testing::shared_temp_dir;

constexpr double kRho0 = 1000.0, kG = 9.81;

const char* kTank = R"(
name: dfsph_tank
dimension: 2
domain: {lo: [0.0, 0.0], hi: [0.4, 0.6]}
resolution: {dx: 0.02}
kernel: {type: cubic, support: 2.6}
fluid:
  - box: {lo: [0.0, 0.0], hi: [0.4, 0.4]}
walls: {sides: [x-, x+, y-], layers: 3}
material: {rho0: 1000.0}
method: {type: dfsph}
time: {end: 0.3}
output: {interval: 0.05, fields: [velocity, density, pressure]}
effects:
  gravity: [0.0, -9.81]
  viscosity: {model: artificial, alpha: 0.05}
)";

std::string snapshot_name(int s) {
  char name[64];
  std::snprintf(name, sizeof name, "snapshot_%05d.h5", s);
  return name;
}

int snapshot_count(const std::filesystem::path& dir) {
  int n = 0;
  while (std::filesystem::exists(dir / snapshot_name(n))) ++n;
  return n;
}

TEST(DfsphTest, HydrostaticTank) {
  constexpr double kDepth = 0.4, kWidth = 0.4, kDx = 0.02;
  constexpr double kPressureBound = 0.02;  // issue 6
  const Case c = parse_case_text(kTank, "dfsph_tank.yaml");
  const auto dir = shared_temp_dir("dfsph_tank");
  RunOptions options;
  options.progress = false;
  options.output_dir = dir;
  const double wall0 = MPI_Wtime();
  ASSERT_EQ(run_case(MPI_COMM_WORLD, c, options), 0);
  const double wall = MPI_Wtime() - wall0;
  // rank 0's checks in a function of their own: a failed ASSERT still reaches the barrier
  on_rank0([&] {
    const std::string json = read_text(dir / "summary.json");
    const double target = 1e-4;  // the default method.density_error (docs/case-file.md)
    const double err_max = json_number(json, "dfsph_density_error", "max");
    const double err_mean = json_number(json, "dfsph_density_error", "mean");
    const double peak_mean = json_number(json, "dfsph_density_error_max", "mean");
    const double it_mean = json_number(json, "dfsph_density_iterations", "mean");
    const double it_max = json_number(json, "dfsph_density_iterations", "max");
    const double div_it = json_number(json, "dfsph_divergence_iterations", "mean");
    const double actual = json_number(json, "dfsph_actual_density_error", "max");
    const double steps = json_number(json, "", "steps");
    EXPECT_LE(err_max, target) << "a step missed the average density-error target";
    EXPECT_GE(it_mean, 2.0);  // min_iterations

    bool inside = true;
    double p_bottom = 0.0, y_bottom = 0.0;
    int n_bottom = 0;
    const int snapshots = snapshot_count(dir);
    ASSERT_EQ(snapshots, 7);  // t = 0, 0.05, ..., 0.3
    for (int s = 0; s < snapshots; ++s) {
      const auto snap = read_snapshot(dir / snapshot_name(s), "fluid");
      const auto& x = snap.field("position");
      for (std::int64_t i = 0; i < snap.count; ++i) {
        const double xi = x[3 * i], yi = x[3 * i + 1];
        if (!(xi >= 0.0 && xi <= kWidth && yi >= 0.0 && yi <= 0.6)) inside = false;
      }
      if (s + 1 < snapshots) continue;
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
    std::cout << "[dfsph tank] " << steps << " steps, wall " << wall
              << " s; density iterations mean " << it_mean << " max " << it_max
              << ", divergence iterations mean " << div_it << "; average density error mean "
              << err_mean << " max " << err_max << " (target " << target
              << "), per-step max error mean " << peak_mean << "; actual average compression max "
              << actual << "; bottom pressure " << p_bottom << " Pa over " << n_bottom
              << " particles at mean y " << y_bottom << " m: rho0 g (H - y) = " << p_ref
              << " Pa (error " << rel << "), rho0 g H = " << kRho0 * kG * kDepth << " Pa (error "
              << rel_gH << ")\n";
    EXPECT_LT(std::abs(rel), kPressureBound) << "bottom pressure not hydrostatic";
    std::filesystem::remove_all(dir);
  });
  MPI_Barrier(MPI_COMM_WORLD);
}

using testing::martin_moyce;

double interpolate(const std::vector<std::pair<double, double>>& rows, double T) {
  if (T <= rows.front().first) return rows.front().second;
  for (std::size_t k = 1; k < rows.size(); ++k)
    if (T <= rows[k].first) {
      const auto& [T0, Z0] = rows[k - 1];
      const auto& [T1, Z1] = rows[k];
      return Z0 + (Z1 - Z0) * (T - T0) / (T1 - T0);
    }
  return rows.back().second;
}

void expect_surge_front(const std::vector<std::string>& overrides, const std::string& tag) {
  constexpr double kA = 1.0, kBound = 0.15;  // column width; issue 6's tolerance
  std::vector<std::string> sets{"method.type=dfsph", "time.end=0.7", "output.interval=0.05"};
  sets.insert(sets.end(), overrides.begin(), overrides.end());
  const Case c = parse_case(std::string(HYBRIDSPH_SOURCE_DIR) + "/cases/dam_break_2d.yaml", sets);
  const auto dir = shared_temp_dir(tag);
  RunOptions options;
  options.progress = false;
  options.output_dir = dir;
  const double wall0 = MPI_Wtime();
  ASSERT_EQ(run_case(MPI_COMM_WORLD, c, options), 0);
  const double wall = MPI_Wtime() - wall0;
  on_rank0([&] {  // a failed ASSERT leaves the lambda: rank 0 still meets the barrier
    const auto reference = martin_moyce();
    ASSERT_FALSE(reference.empty()) << "data/reference/dam_break_surge_front.csv not found";
    const std::string json = read_text(dir / "summary.json");
    std::cout << "[" << tag << "] " << json_number(json, "", "steps") << " steps, wall " << wall
              << " s; density iterations mean "
              << json_number(json, "dfsph_density_iterations", "mean") << " max "
              << json_number(json, "dfsph_density_iterations", "max")
              << "; average density error max " << json_number(json, "dfsph_density_error", "max")
              << "\n";
    int checked = 0;
    double worst = 0.0;
    for (int s = 0; s < snapshot_count(dir); ++s) {
      const auto snap = read_snapshot(dir / snapshot_name(s), "fluid");
      const double T = snap.time * std::sqrt(2.0 * kG / kA);
      if (T < 1.0 || T > 3.0) continue;
      const auto& x = snap.field("position");
      double front = 0.0;
      for (std::int64_t i = 0; i < snap.count; ++i)
        if (x[3 * i + 1] < 0.05) front = std::max(front, x[3 * i]);
      const double Z = front / kA, Z_ref = interpolate(reference, T);
      const double rel = (Z - Z_ref) / Z_ref;
      worst = std::max(worst, std::abs(rel));
      std::cout << "  T " << T << ": Z " << Z << ", Martin & Moyce " << Z_ref << " (" << rel
                << ")\n";
      EXPECT_LT(std::abs(rel), kBound) << "surge front at T = " << T;
      ++checked;
    }
    std::cout << "  largest deviation " << worst << " over " << checked << " snapshots\n";
    EXPECT_GE(checked, 8);  // T = 1.1 ... 2.9 every 0.05 s
    std::filesystem::remove_all(dir);
  });
  MPI_Barrier(MPI_COMM_WORLD);
}

TEST(DfsphTest, DamBreakSurgeFront) {
  expect_surge_front({"resolution.dx=0.04"}, "dfsph_dam_coarse");
}

TEST(DfsphTest, DamBreakSurgeFrontFull) {
  expect_surge_front({}, "dfsph_dam");
}

}  // namespace
}  // namespace hybridsph
