// Shock tubes and a blast with the compressible SPH of method gas, against the exact Riemann
// solution (tests/support/riemann.hpp, Toro 2009 ch. 4):
//   - Sod equal-mass tube (cases/sod_equal_mass.yaml, SWIFT's SodShock_1D setup, parameters
//     (resolution_eta, CFL) and measure): 400 k particles left, 50 k right on [-0.5, 0.5] with
//     reflecting walls, L1(rho) at t = 0.15
//     = mean |rho - rho_exact| over the particles within 0.5 of the interface, at or below
//     SWIFT/SPHENIX's for k = 1, 2, 4 (default set) and 8 (label slow), the observed order
//     log2(L1(k) / L1(2k)) at least 0.8, the total energy conserved, the shock in place;
//   - Toro's test 3 (Toro 2009, table 4.1: left (1, 0, 1000), right (1, 0, 0.01), t = 0.012):
//     the star pressure and velocity within 3 % of the exact solver's (p* = 460.894,
//     u* = 19.5975), the star densities within 3 % too;
//   - the paper's setup (cases/sod_paper.yaml, fixed h): energy and shock checks;
//   - 2D: Sod across a periodic strip (cases/sod_2d.yaml: star pressure, shock) and the
//     Sedov-Taylor blast (cases/sedov_2d.yaml: shock radius against the self-similar R(t));
//   - the hybrid flavour (known failure, its own ctest entry).
//
// SWIFT/SPHENIX numbers: SWIFT's examples/HydroTests/SodShock_1D with the SPHENIX scheme
// (Borrow et al. 2022, MNRAS 511, 2367; SWIFT: Schaller et al. 2024, MNRAS 530, 2378), L1(rho)
// measured as above at the same particle numbers, as quoted in issue 10: 3.02e-3, 1.70e-3,
// 1.09e-3, 7.15e-4 for k = 1, 2, 4, 8. The bounds come from there and from the issue's targets,
// never from this code's output: if the physics misses them, this test fails.
#include "hybridsph/case.hpp"
#include "hybridsph/output.hpp"
#include "hybridsph/scene.hpp"
#include "hybridsph/simulation.hpp"
#include "support/known_failure.hpp"
#include "support/riemann.hpp"
#include "support/run_support.hpp"

#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace hybridsph {
namespace {

using testing::Band;
using testing::in_band;
using testing::known_failure_mode;
using testing::shared_temp_dir;

constexpr double kGamma = 1.4;
constexpr double kTime = 0.15;
const riemann::GasState kLeft{1.0, 0.0, 1.0};
const riemann::GasState kRight{0.125, 0.0, 0.1};

/// SWIFT/SPHENIX L1(rho) on SodShock_1D (issue 10; see the file's head), by k.
const std::map<int, double> kSwiftL1{{1, 3.02e-3}, {2, 1.70e-3}, {4, 1.09e-3}, {8, 7.15e-4}};
/// The issue's target for the observed order of convergence.
constexpr double kMinOrder = 0.8;
// Energy: the momentum and energy equations conserve E = sum m (v^2/2 + u) exactly in time-
// continuous form and the mirror walls do no work; symplectic Euler adds a first-order error,
// largest at the shock. 1 % over the run is the bound for "conserved up to the time error".
constexpr double kEnergyBound = 1.0e-2;
// Shock position: within 3 smoothing lengths h of the shocked gas (H / 2) of the exact one.
constexpr double kShockLengths = 3.0;

int rank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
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

struct TubeRun {
  SnapshotData first, last;
  double wall = 0.0;
  bool ok = false;
};

/// Runs the case on all ranks; rank 0 reads the first and the last snapshot.
TubeRun run_tube(const std::string& case_name, const std::vector<std::string>& overrides,
                 const std::string& tag) {
  const Case c =
      parse_case(std::string(HYBRIDSPH_SOURCE_DIR) + "/cases/" + case_name + ".yaml", overrides);
  const auto dir = shared_temp_dir(tag);
  RunOptions options;
  options.progress = false;
  options.output_dir = dir;
  const double wall0 = MPI_Wtime();
  const int status = run_case(MPI_COMM_WORLD, c, options);
  EXPECT_EQ(status, 0);
  TubeRun r;
  r.wall = MPI_Wtime() - wall0;
  r.ok = status == 0;
  if (rank() == 0 && r.ok) {
    r.first = read_snapshot(dir / "snapshot_00000.h5", "fluid");
    r.last = read_snapshot(dir / "snapshot_00001.h5", "fluid");
    std::filesystem::remove_all(dir);
  }
  MPI_Barrier(MPI_COMM_WORLD);
  return r;
}

std::string number(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

/// The overrides of cases/sod_equal_mass.yaml for 400 k / 50 k particles. The mass is the
/// case file's rule, rho dx / s with s the summation density of a uniform chain at the case's
/// H / dx (kernel.support, after `extra`; so that the uniform states start at their
/// densities); `plain_mass`: rho dx.
std::vector<std::string> sod_resolution(int k, std::vector<std::string> extra = {},
                                        bool plain_mass = false) {
  const double dx_l = 1.0 / (800.0 * k);
  const Case c =
      parse_case(std::string(HYBRIDSPH_SOURCE_DIR) + "/cases/sod_equal_mass.yaml", extra);
  const double s =
      plain_mass ? 1.0
                 : lattice_kernel_sum(1, LatticeKind::Cubic, KernelKind::Cubic, c.kernel.support);
  const double m = dx_l / s;
  std::vector<std::string> o{"resolution.dx=" + number(8 * dx_l), "fluid[0].dx=" + number(dx_l),
                             "fluid[0].mass=" + number(m), "fluid[1].mass=" + number(m)};
  o.insert(o.end(), extra.begin(), extra.end());
  return o;
}

struct SodResult {
  double l1 = 0.0;  ///< mean |rho - exact| over the particles within 0.5 of the interface
  double energy_drift = 0.0;
  double shock = 0.0, shock_exact = 0.0, h_shocked = 0.0;
  double time = 0.0, wall = 0.0;
  std::int64_t particles = 0;
};

/// Speed of the right-moving shock (Toro 2009, ch. 4: S_R from the star pressure).
double shock_speed(const riemann::StarState& star) {
  const double cr = riemann::sound_speed(kRight, kGamma);
  return kRight.u + cr * std::sqrt((kGamma + 1) / (2 * kGamma) * star.p / kRight.p +
                                   (kGamma - 1) / (2 * kGamma));
}

SodResult measure_sod(const TubeRun& run, double x_half = 0.5) {
  SodResult r;
  r.wall = run.wall;
  if (rank() != 0 || !run.ok) return r;
  const auto& last = run.last;
  r.time = last.time;
  r.energy_drift = (total_energy(last) - total_energy(run.first)) / total_energy(run.first);
  const auto& pos = last.field("position");
  const auto& rho = last.field("density");
  const auto& pr = last.field("pressure");
  std::vector<double> x;
  std::vector<std::int64_t> in_range;
  for (std::int64_t i = 0; i < last.count; ++i)
    if (std::abs(pos[3 * i]) <= x_half) {
      x.push_back(pos[3 * i]);
      in_range.push_back(i);
    }
  const auto exact = riemann::exact_profile(kLeft, kRight, kGamma, 0.0, last.time, x);
  double sum = 0.0;
  for (std::size_t k = 0; k < x.size(); ++k) sum += std::abs(rho[in_range[k]] - exact[k].rho);
  r.l1 = x.empty() ? 0.0 : sum / static_cast<double>(x.size());
  if (const char* dump = std::getenv("HYBRIDSPH_SOD_DUMP")) {  // x rho rho_exact p u alpha H
    std::ofstream out(dump);
    const auto& u = last.field("internal_energy");
    const auto& vel = last.field("velocity");
    for (std::size_t k = 0; k < x.size(); ++k) {
      const auto i = in_range[k];
      out << x[k] << " " << rho[i] << " " << exact[k].rho << " " << pr[i] << " " << exact[k].p
          << " " << vel[3 * i] << " " << u[i] << "\n";
    }
  }
  r.particles = static_cast<std::int64_t>(x.size());
  // Shock: the rightmost particle whose pressure is above the middle of the jump p* -> p_R.
  const auto star = riemann::solve_star(kLeft, kRight, kGamma);
  const double p_mid = 0.5 * (star.p + kRight.p);
  r.shock = -1e300;
  std::int64_t at = 0;
  for (std::int64_t i = 0; i < last.count; ++i)
    if (pos[3 * i] > 0.0 && pr[i] > p_mid && pos[3 * i] > r.shock) {
      r.shock = pos[3 * i];
      at = i;
    }
  r.shock_exact = shock_speed(star) * last.time;
  const auto& H = last.field("support_radius");
  r.h_shocked = 0.5 * H[at];
  return r;
}

void print_sod(const std::string& name, const SodResult& r) {
  if (rank() != 0) return;
  std::cout << "[sod] " << name << ": t = " << r.time << ", " << r.particles
            << " particles, L1(rho) = " << r.l1 << "; energy drift " << r.energy_drift
            << "; shock at " << r.shock << " (exact " << r.shock_exact << ", h " << r.h_shocked
            << "); wall " << r.wall << " s\n";
}

SodResult sod(int k, const std::vector<std::string>& extra = {}, const std::string& label = "",
              bool plain_mass = false) {
  const auto run =
      run_tube("sod_equal_mass", sod_resolution(k, extra, plain_mass), "sod" + std::to_string(k));
  SodResult r = measure_sod(run);
  print_sod("sod_equal_mass k = " + std::to_string(k) + label, r);
  return r;
}

/// `l1_band`: a registered known failure's measured band for L1(rho), asserted instead of
/// SWIFT/SPHENIX's bound (tests/support/known_failure.hpp).
void expect_sod(int k, const SodResult& r, std::optional<Band> l1_band = std::nullopt) {
  if (rank() != 0) return;
  EXPECT_NEAR(r.time, kTime, 1e-9);
  if (l1_band)
    EXPECT_PRED_FORMAT2(in_band, r.l1, *l1_band);
  else
    EXPECT_LE(r.l1, kSwiftL1.at(k)) << "k = " << k << ": L1(rho) above SWIFT/SPHENIX's";
  EXPECT_LT(std::abs(r.energy_drift), kEnergyBound) << "k = " << k << ": energy not conserved";
  EXPECT_LT(std::abs(r.shock - r.shock_exact), kShockLengths * r.h_shocked)
      << "k = " << k << ": shock misplaced";
}

void expect_order(int k, const SodResult& coarse, const SodResult& fine) {
  if (rank() != 0) return;
  const double order = std::log2(coarse.l1 / fine.l1);
  std::cout << "[sod] observed order k = " << k << " -> " << 2 * k << ": " << order << "\n";
  EXPECT_GE(order, kMinOrder) << "k = " << k << " -> " << 2 * k;
}

// k = 1 against SWIFT's 3.02e-3 (a known failure at 3.107e-3 with H = 2.4 dx and cfl 0.25,
// before the case took SWIFT's resolution_eta and CFL: docs/method.md).
TEST(SodTest, EqualMassK1BelowSwift) {
  expect_sod(1, sod(1));
}

TEST(SodTest, EqualMassK2BelowSwift) {
  const SodResult r1 = sod(1), r2 = sod(2);
  expect_sod(2, r2);
  expect_order(1, r1, r2);
  if (rank() == 0) {
    EXPECT_LT(std::abs(r1.energy_drift), kEnergyBound);
  }
}

// k = 4 and 8 (1800 and 3600 particles, about a minute each on 2 ranks here): label slow.
TEST(SodTest, EqualMassBelowSwiftFine) {
  const SodResult r2 = sod(2), r4 = sod(4), r8 = sod(8);
  expect_sod(4, r4);
  expect_sod(8, r8);
  expect_order(2, r2, r4);
  expect_order(4, r4, r8);
}

// The other readings kept as options, printed for the comparison in docs/method.md (no
// literature bound for them; conservation asserted): the Cullen & Dehnen and Morris & Monaghan
// switches, fixed h (no switch), masses rho dx, the hybrid flavour without chi, and the
// previous setup (H = 2.4 dx, cfl 0.25: Price's eta = 1.2 instead of SWIFT's parameters).
// Label slow; one test per k (k = 1, 2, 4), each its own ctest entry.
void other_readings(int k) {
  std::vector<SodResult> r;
  r.push_back(sod(k, {"method.av_switch=cullen_dehnen"}, " (Cullen & Dehnen switch)"));
  r.push_back(sod(k, {"method.av_switch=morris_monaghan"}, " (Morris & Monaghan switch)"));
  r.push_back(sod(k, {"method.smoothing=fixed"}, " (fixed h)"));
  r.push_back(sod(k, {}, " (masses rho dx)", true));
  r.push_back(sod(k, {"method.flavour=hybrid", "method.chi=false"}, " (hybrid flavour, chi off)"));
  r.push_back(
      sod(k, {"kernel.support=2.4", "time.cfl=0.25"}, " (previous setup: H = 2.4 dx, cfl 0.25)"));
  if (rank() != 0) return;
  for (const auto& x : r) EXPECT_LT(std::abs(x.energy_drift), kEnergyBound);
}

TEST(SodTest, OtherReadingsPrintedK1) {
  other_readings(1);
}

TEST(SodTest, OtherReadingsPrintedK2) {
  other_readings(2);
}

TEST(SodTest, OtherReadingsPrintedK4) {
  other_readings(4);
}

TEST(SodTest, PaperSetup) {
  const auto run = run_tube("sod_paper", {}, "sod_paper");
  const SodResult r = measure_sod(run, 0.4);
  print_sod("sod_paper (L1 over [-0.4, 0.4])", r);
  if (rank() != 0) return;
  EXPECT_NEAR(r.time, kTime, 1e-9);
  EXPECT_LT(std::abs(r.energy_drift), kEnergyBound) << "total energy not conserved";
  EXPECT_LT(std::abs(r.shock - r.shock_exact), kShockLengths * r.h_shocked) << "shock misplaced";
}

// The hybrid's compressible reading (docs/method.md, open point 9) on the equal-mass tube:
// what must hold for any reading (energy conservation, shock position) and the same L1 bound.
// A registered known failure (ctest test_sod_hybrid_np2, HYBRIDSPH_KNOWN_FAILURE=1): chi of
// eq. (21) switches the viscosity off and noise grows, so L1(rho) is asserted in its measured
// band instead; the other checks run as usual.
// Band: L1(rho) = 8.21453e-3 measured at commit 0e083b0 (src as in 83c45d1) with
// `mpiexec -n 2 test_sod --gtest_filter=SodTest.HybridFlavour`; the same to all printed digits
// with hybridsph on the same case on 1, 2 and 3 ranks and --skin 0.15, 0.25, 0.3 (summation
// order); band +- 5 %.
constexpr Band kHybridL1Band{7.8e-3, 8.6e-3};

TEST(SodTest, HybridFlavour) {
  const SodResult r = sod(1, {"method.flavour=hybrid"}, " (hybrid flavour)");
  expect_sod(1, r, known_failure_mode() ? std::optional<Band>(kHybridL1Band) : std::nullopt);
}

// --- Toro's test 3 ------------------------------------------------------------------------

/// Toro (2009) table 4.1, test 3, on [-0.5, 0.5] with the interface at 0 (Toro's x0 = 0.5 on
/// [0, 1]), t = 0.012; equal densities, hence equal masses and spacing: 200 particles per side
/// (default set), 800 (label slow).
constexpr const char* kToro3 = R"(
name: toro3
dimension: 1
domain: {lo: [-0.5], hi: [0.5]}
walls: {sides: [x-, x+]}
resolution: {dx: 0.000625}
kernel: {type: cubic, support: 2.4}
fluid:
  - box: {lo: [-0.5], hi: [0.0]}
    density: 1.0
    pressure: 1000.0
    mass: 0.000625
  - box: {lo: [0.0], hi: [0.5]}
    density: 1.0
    pressure: 0.01
    mass: 0.000625
material: {rho0: 1.0}
method: {type: gas, gamma: 1.4, smoothing: adaptive, av_switch: cullen_dehnen}
time: {end: 0.012, cfl: 0.25}
output: {interval: 0.0, fields: [velocity, density, pressure, internal_energy, mass,
                                 support_radius]}
)";

void toro3(int per_side) {
  const auto dir = shared_temp_dir("toro3");
  // Masses rho dx / s, as cases/sod_equal_mass.yaml: the uniform states start at their densities.
  const double chain = lattice_kernel_sum(1, LatticeKind::Cubic, KernelKind::Cubic, 2.4);
  const std::string dx = number(0.5 / per_side), m = number(0.5 / per_side / chain);
  const Case c = parse_case_text(
      kToro3, "toro3.yaml", {"resolution.dx=" + dx, "fluid[0].mass=" + m, "fluid[1].mass=" + m});
  RunOptions options;
  options.progress = false;
  options.output_dir = dir;
  const double wall0 = MPI_Wtime();
  ASSERT_EQ(run_case(MPI_COMM_WORLD, c, options), 0);
  const double wall = MPI_Wtime() - wall0;
  if (rank() != 0) return;
  const auto s = read_snapshot(dir / "snapshot_00001.h5", "fluid");
  std::filesystem::remove_all(dir);
  const riemann::GasState left{1.0, 0.0, 1000.0}, right{1.0, 0.0, 0.01};
  const auto star = riemann::solve_star(left, right, kGamma);
  const double t = s.time;
  const double c_star_l = std::sqrt(kGamma * star.p / star.rho_l);
  const double x_tail = (star.u - c_star_l) * t, x_contact = star.u * t;
  const double cr = riemann::sound_speed(right, kGamma);
  const double x_shock = (right.u + cr * std::sqrt((kGamma + 1) / (2 * kGamma) * star.p / right.p +
                                                   (kGamma - 1) / (2 * kGamma))) *
                         t;
  // Plateau means over the exact star regions, each trimmed by a quarter of its width at both
  // ends (the smoothed fan tail, contact and shock).
  const auto& pos = s.field("position");
  const auto& p = s.field("pressure");
  const auto& v = s.field("velocity");
  const auto& rho = s.field("density");
  auto mean_over = [&](const std::vector<double>& f, int stride, double a, double b) {
    const double lo = a + 0.25 * (b - a), hi = b - 0.25 * (b - a);
    double sum = 0.0;
    int n = 0;
    for (std::int64_t i = 0; i < s.count; ++i)
      if (pos[3 * i] > lo && pos[3 * i] < hi) {
        sum += f[stride * i];
        ++n;
      }
    return n > 0 ? sum / n : NAN;
  };
  const double p_star = mean_over(p, 1, x_tail, x_shock);
  const double u_star = mean_over(v, 3, x_tail, x_shock);
  const double rho_l = mean_over(rho, 1, x_tail, x_contact);
  const double rho_r = mean_over(rho, 1, x_contact, x_shock);
  std::cout << "[toro3] " << per_side << " particles per side: p* " << p_star << " (exact "
            << star.p << "), u* " << u_star << " (exact " << star.u << "), rho*L " << rho_l
            << " (exact " << star.rho_l << "), rho*R " << rho_r << " (exact " << star.rho_r
            << "); wall " << wall << " s\n";
  EXPECT_NEAR(star.p, 460.894, 1e-3);  // Toro (2009), table 4.2
  EXPECT_NEAR(p_star / star.p, 1.0, 0.03) << "star pressure";
  EXPECT_NEAR(u_star / star.u, 1.0, 0.03) << "star velocity";
  EXPECT_NEAR(rho_l / star.rho_l, 1.0, 0.03) << "star density left of the contact";
  EXPECT_NEAR(rho_r / star.rho_r, 1.0, 0.03) << "star density right of the contact";
}

TEST(ToroTest, Test3StarState) {
  toro3(200);
}

TEST(ToroTest, Test3StarStateFine) {
  toro3(800);
}

// --- 2D: Sod across a periodic strip, Sedov-Taylor blast ----------------------------------

/// Runs a case of cases/ on all ranks; rank 0 gets its last snapshot (and the energy drift).
SnapshotData run_last(const std::string& case_name, double* drift,
                      const std::vector<std::string>& overrides = {}) {
  const auto run = run_tube(case_name, overrides, case_name);
  if (rank() != 0 || !run.ok) return {};
  *drift = (total_energy(run.last) - total_energy(run.first)) / total_energy(run.first);
  std::cout << "[" << case_name << "] wall " << run.wall << " s, " << run.last.count
            << " particles, energy drift " << *drift << "\n";
  return run.last;
}

// cases/sod_2d.yaml: the star pressure (mean over the exact star region trimmed by a quarter of
// its width at both ends) within 3 % of p* (the issue's tolerance for Toro 3), the shock within
// 3 smoothing lengths of the shocked gas, energy conserved to 1 %.
TEST(Sod2DTest, StarPressureAndShock) {
  double drift = 0.0;
  const SnapshotData s = run_last("sod_2d", &drift);
  if (rank() != 0) return;
  const auto star = riemann::solve_star(kLeft, kRight, kGamma);
  const double t = s.time;
  const double x_tail = (star.u - std::sqrt(kGamma * star.p / star.rho_l)) * t;
  const double x_shock = shock_speed(star) * t;
  const double lo = x_tail + 0.25 * (x_shock - x_tail), hi = x_shock - 0.25 * (x_shock - x_tail);
  const auto& pos = s.field("position");
  const auto& p = s.field("pressure");
  const auto& H = s.field("support_radius");
  double sum = 0.0, shock = -1e300, h = 0.0;
  int n = 0;
  for (std::int64_t i = 0; i < s.count; ++i) {
    const double x = pos[3 * i];
    if (x > lo && x < hi) {
      sum += p[i];
      ++n;
    }
    if (x > 0.0 && p[i] > 0.5 * (star.p + kRight.p) && x > shock) {
      shock = x;
      h = 0.5 * H[i];
    }
  }
  const double p_star = sum / n;
  std::cout << "[sod_2d] p* " << p_star << " (exact " << star.p << "), shock " << shock
            << " (exact " << x_shock << ", h " << h << ")\n";
  EXPECT_NEAR(p_star / star.p, 1.0, 0.03);
  EXPECT_LT(std::abs(shock - x_shock), kShockLengths * h);
  EXPECT_LT(std::abs(drift), kEnergyBound);
}

/// The Sedov-Taylor constant for n = 2, gamma = 5/3 (scripts/sedov_constant.py, which
/// reproduces Taylor's 1.033 for n = 3, gamma = 1.4).
constexpr double kSedovXi0 = 1.1538;

/// The radius of the peak of the azimuthally averaged density (bins of dx / 2 around the
/// origin).
double sedov_peak_radius(const SnapshotData& s, double dx) {
  const auto& pos = s.field("position");
  const auto& rho = s.field("density");
  std::map<int, std::pair<double, int>> bins;
  for (std::int64_t i = 0; i < s.count; ++i) {
    const double r = std::hypot(pos[3 * i], pos[3 * i + 1]);
    auto& b = bins[static_cast<int>(r / (0.5 * dx))];
    b.first += rho[i];
    ++b.second;
  }
  int best = 0;
  double best_rho = -1.0;
  for (const auto& [b, v] : bins)
    if (v.first / v.second > best_rho) {
      best_rho = v.first / v.second;
      best = b;
    }
  return (best + 0.5) * 0.5 * dx;
}

// cases/sedov_2d.yaml: the shock radius within 5 % of R(t) = xi0 (E t^2 / rho0)^(1/4) (the
// tolerance stated before the measurement: the density peak of an SPH shock lags the front by
// about one smoothing length, 1.2 dx = 0.024 = 7 % of R at this resolution), energy to 1 %.
void sedov(const std::vector<std::string>& overrides, double dx) {
  double drift = 0.0;
  const SnapshotData s = run_last("sedov_2d", &drift, overrides);
  if (rank() != 0) return;
  const double R_exact = kSedovXi0 * std::pow(1.0 * s.time * s.time / 1.0, 0.25);
  const double R = sedov_peak_radius(s, dx);
  std::cout << "[sedov_2d] dx " << dx << ": shock radius " << R << " (self-similar " << R_exact
            << ", error " << (R - R_exact) / R_exact << ")\n";
  EXPECT_NEAR(s.time, 0.1, 1e-9);
  EXPECT_NEAR(R / R_exact, 1.0, 0.05);
  EXPECT_LT(std::abs(drift), kEnergyBound);
}

TEST(SedovTest, ShockRadius2D) {
  sedov({}, 0.02);
}

}  // namespace
}  // namespace hybridsph
