// The hybrid method on whole runs (2 ranks):
//   HydrostaticTank: cases/hydrostatic_2d.yaml settled for 0.5 s: max compression
//     max((rho - rho0) / rho0) <= eta over all particles; |rho - rho0| / rho0 <= eta for every
//     particle more than one support radius below the free surface; bottom pressure (virial)
//     within 5 % of rho0 g (H - y); no particle leaves the tank.
//   ClosedBoxEnergy: a block falling in a closed box, no viscosity, clamp on, 2,000 steps:
//     |E_end - E_0| <= 2 dt max|P|, P = sum m a . v the power of the forces (the bound of
//     docs/method.md, section 6), E = kinetic + pair potential + gravity + heat.
// Measured numbers are printed on rank 0. Both are registered known failures (ctest entry
// test_hybrid_np2, HYBRIDSPH_KNOWN_FAILURE=1; docs/method.md, "Measured status of the hybrid
// method"), which in that mode assert their measured bands (tests/support/known_failure.hpp):
//   HydrostaticAtRest: the tank does not stay at rest: the run's energy watchdog stops it
//     (summary.json status "diverged"); asserted: the time it stops, in its band;
//   ClosedBoxEnergy: the clamp's position jumps do work that its heat does not book; asserted:
//     |E_end - E_0| in its band.
#include "hybridsph/case.hpp"
#include "hybridsph/output.hpp"
#include "hybridsph/simulation.hpp"
#include "methods/hybrid/method.hpp"
#include "support/known_divergence.hpp"
#include "support/known_failure.hpp"
#include "support/mpi_checks.hpp"
#include "support/run_support.hpp"

#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <iostream>

namespace hybridsph {
namespace {

using testing::Band;
using testing::in_band;
using testing::json_number;
using testing::known_failure_mode;
using testing::on_rank0;
using testing::read_text;
using testing::run_in_temp_dir;

// The known failures' bands, measured at commit 0e083b0 (src as in 83c45d1) with
// `mpiexec -n 2 test_hybrid` (the figures are printed on rank 0) and, for the spread,
// `hybridsph` on the same case with --skin 0.15 / 0.25 (summation order only) and 1 and 3 ranks:
// Tank: the time at which the energy watchdog stops the run: t = 0.0400684 s (step 326), the
// same to all digits over 1, 2, 3 ranks and --skin 0.15, 0.2, 0.25. With no spread measured,
// the band is the figure +- 12 % (+- 40 steps), room for a change of rounding elsewhere.
constexpr Band kTankDivergenceBand{0.035, 0.045};
// Closed box: |E_end - E_0| = 1.35286 J (bound 2 dt max|P| = 2.66e-3 J), the same to ten digits
// over 1 and 2 ranks and --skin 0.15, 0.2, 0.25; band +- 3.5 %.
constexpr Band kEnergyDriftBand{1.30, 1.40};

std::string snapshot_name(int index) {
  char name[64];
  std::snprintf(name, sizeof name, "snapshot_%05d.h5", index);
  return name;
}

TEST(HybridTankTest, HydrostaticAtRest) {
  const Case c = parse_case(std::string(HYBRIDSPH_SOURCE_DIR) + "/cases/hydrostatic_2d.yaml",
                            {"method.reading=paper", "time.end=0.5", "output.interval=0.25"});
  if (known_failure_mode())
    return testing::expect_diverged(c, "hybrid_tank", "[hybrid tank]", kTankDivergenceBand);
  const auto dir = run_in_temp_dir(c, "hybrid_tank");
  ASSERT_FALSE(dir.empty());  // the run's status: the same on every rank
  on_rank0([&] {
    const double eta = c.method.get<HybridParams>().eta, rho0 = c.material.rho0, g = 9.81;
    const double support = c.kernel.support * c.dx;
    const auto snap = read_snapshot(dir / snapshot_name(2), "fluid");
    const auto& x = snap.field("position");
    const auto& rho = snap.field("density");
    const auto& p = snap.field("pressure");
    double top = -1e300;
    for (std::int64_t i = 0; i < snap.count; ++i) top = std::max(top, x[3 * i + 1]);
    double max_compression = -1e300, max_full_error = 0.0, p_bottom = 0.0, y_bottom = 0.0;
    int n_bottom = 0;
    bool inside = true;
    for (std::int64_t i = 0; i < snap.count; ++i) {
      const double xi = x[3 * i], yi = x[3 * i + 1], err = (rho[i] - rho0) / rho0;
      max_compression = std::max(max_compression, err);
      if (yi < top - support) max_full_error = std::max(max_full_error, std::abs(err));
      if (yi < 2.0 * c.dx) {
        p_bottom += p[i];
        y_bottom += yi;
        ++n_bottom;
      }
      inside = inside && xi >= c.domain.lo[0] && xi <= c.domain.hi[0] && yi >= c.domain.lo[1];
    }
    ASSERT_GT(n_bottom, 0);
    p_bottom /= n_bottom;
    y_bottom /= n_bottom;
    const double p_ref = rho0 * g * (top - y_bottom);
    const std::string json = read_text(dir / "summary.json");
    std::cout << "[hybrid tank] t = " << snap.time << ": max compression " << max_compression
              << " (eta " << eta << "); max |rho - rho0| / rho0 below one support of the surface "
              << max_full_error << "; bottom pressure " << p_bottom << " Pa vs rho0 g (H - y) "
              << p_ref << " Pa (error " << (p_bottom - p_ref) / p_ref << "); clamped fraction "
              << "mean " << json_number(json, "clamp_fraction", "mean") << " max "
              << json_number(json, "clamp_fraction", "max") << "\n";
    EXPECT_LE(max_compression, eta);
    EXPECT_LE(max_full_error, eta);
    EXPECT_LT(std::abs(p_bottom - p_ref) / p_ref, 0.05);
    EXPECT_TRUE(inside) << "a fluid particle left the tank";
    std::filesystem::remove_all(dir);
  });
  MPI_Barrier(MPI_COMM_WORLD);
}

TEST(HybridEnergyTest, ClosedBoxBudget) {
  const double dt = 1e-4;
  const Case c = parse_case_text(R"(
dimension: 2
domain: {lo: [0, 0], hi: [0.3, 0.3]}
resolution: {dx: 0.01}
kernel: {type: cubic, support: 2.6}
fluid: [{box: {lo: [0, 0], hi: [0.15, 0.15]}}]
walls: {sides: [x-, x+, y-, y+], layers: 3}
material: {rho0: 1000}
method: {type: hybrid, reading: paper, clamp: true}
time: {end: 10, dt: 1.0e-4, max_steps: 2000}
output: {interval: 0.01, fields: [velocity, acceleration]}
effects: {gravity: [0, -9.81]}
)",
                                 "closed_box.yaml");
  const auto dir = run_in_temp_dir(c, "hybrid_energy");
  ASSERT_FALSE(dir.empty());  // the run's status: the same on every rank
  on_rank0([&] {
    const std::string json = read_text(dir / "summary.json");
    const double e0 = json_number(json, "energy", "initial_total");
    const double e1 = json_number(json, "energy", "total");
    const double heat = json_number(json, "energy", "heat");
    const int snapshots = static_cast<int>(json_number(json, "", "snapshots"));
    double max_power = 0.0;
    for (int s = 0; s < snapshots; ++s) {
      const auto snap = read_snapshot(dir / snapshot_name(s), "fluid");
      const auto& v = snap.field("velocity");
      const auto& a = snap.field("acceleration");
      const double m = 1000.0 * 0.01 * 0.01;  // lattice masses differ from this by < 1 %
      double power = 0.0;
      for (std::size_t k = 0; k < v.size(); ++k) power += m * a[k] * v[k];
      max_power = std::max(max_power, std::abs(power));
    }
    const double bound = 2.0 * dt * max_power;
    std::cout << "[hybrid energy] E0 " << e0 << " J, E_end " << e1 << " J, drift " << e1 - e0
              << " J (heat " << heat << " J); bound 2 dt max|P| = " << bound << " J\n";
    if (known_failure_mode())
      EXPECT_PRED_FORMAT2(in_band, std::abs(e1 - e0), kEnergyDriftBand);
    else
      EXPECT_LE(std::abs(e1 - e0), bound);
    std::filesystem::remove_all(dir);
  });
  MPI_Barrier(MPI_COMM_WORLD);
}

}  // namespace
}  // namespace hybridsph
