// The liquid test battery (issue 7): does a method make a liquid? One binary, run once per
// method or reading (tests/liquid/CMakeLists.txt passes the method as --set overrides in the
// environment variable HYBRIDSPH_LIQUID_SET, ';'-separated, e.g.
// "method.type=hybrid;method.reading=eos"), on 2 ranks. Every check asserts a number with its
// source; every run prints one "[liquid]" line with what it measured, including the clamped
// fraction per step (mean, max) when the method publishes it.
//
//   Liquid.SloshPeriod      2D tank W = 2 m, filled to H = 0.5 m, free surface tilted by 10 deg
//                           (a staircase of one-row boxes generated here on the method's own
//                           lattice); the centroid x_c(t) oscillates with the first sloshing mode;
//                           its period from the 1st and 3rd crossings of W/2 is within 5 % of
//                           linear theory T = 2 pi / sqrt(g k tanh(k H)), k = pi / W (Lamb 1932,
//                           art. 227). An elastic solid keeps its tilt: no crossing.
//   Liquid.ViscousSloshLevels  the same tank with a laminar viscosity nu = 0.2 m^2/s is flat at
//                           t = 3 s: surface heights (top particle in bins of 0.1 m) within
//                           2 dx. Linear theory: the mode decays at least as fast as
//                           exp(-2 nu k^2 t) (Lamb 1932, art. 348), 0.176 m -> 9 mm at 3 s.
//   Liquid.DamBreak         cases/dam_break_2d.yaml at dx = 0.04 m to T = 3: surge front
//                           Z = x_front / a (largest x of fluid below 5 cm) within 15 % of
//                           Martin & Moyce (1952) (data/reference/dam_break_surge_front.csv,
//                           both column widths pooled, linear interpolation) at every snapshot
//                           with T in [1, 3]; energy: E(t) - E(0) <= 2 dt max|P| + E_el, the
//                           bound of docs/method.md ("Energy bound of the liquid battery").
//   Liquid.HydrostaticTank  cases/hydrostatic_2d.yaml at dx = 0.025 m, each particle's mean over
//                           t in [1.5, 2] s: max compression <= eta; |rho - rho0| / rho0 <= eta
//                           more than one support below the surface; bottom pressure within 5 % of
//                           rho0 g (H - y), H = M / (rho0 W) the depth of the tank's mass at rest
//                           density.
// LiquidSlow.* (label slow): the dam break at the case's dx = 0.02 m, and the sloshing period at
// dx = 0.025 m.
// Registered known failures (tests/liquid/CMakeLists.txt; HYBRIDSPH_KNOWN_FAILURE=1): the checks
// listed for the method in kKnownFailures below assert their measured bands instead of their
// bounds (tests/support/known_failure.hpp); every other check runs as usual.
#include "hybridsph/case.hpp"
#include "hybridsph/output.hpp"
#include "hybridsph/scene.hpp"
#include "hybridsph/simulation.hpp"
#include "support/known_divergence.hpp"
#include "support/known_failure.hpp"
#include "support/mpi_checks.hpp"
#include "support/reference.hpp"
#include "support/run_support.hpp"

#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace hybridsph {
namespace {

using testing::Band;
using testing::in_band;
using testing::json_number;
using testing::known_failure_mode;
using testing::on_rank0;
using testing::read_text;
using testing::run_in_temp_dir;

constexpr double kG = 9.81;

int rank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

/// The method under test: HYBRIDSPH_LIQUID_SET, ';'-separated --set overrides.
std::vector<std::string> method_overrides() {
  std::vector<std::string> out;
  const char* env = std::getenv("HYBRIDSPH_LIQUID_SET");
  std::string s = env ? env : "method.type=wcsph";
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ';'))
    if (!item.empty()) out.push_back(item);
  return out;
}

std::string method_label() {
  const char* env = std::getenv("HYBRIDSPH_LIQUID_SET");
  return env ? env : "method.type=wcsph";
}

/// A check of the battery that fails for `method` (HYBRIDSPH_LIQUID_SET) for its stated
/// reason, with the band of its measured figure.
struct KnownFailure {
  const char* method;
  const char* check;
  Band band;
};

// Each band: measured on 2 ranks at commit 0e083b0 with `ctest --test-dir build/ha -R <entry> -V`
// (the "[liquid]" line prints the figure), centred on the measured value; the margin is stated.
const KnownFailure kKnownFailures[] = {
    // WCSPH tank: interior 0.03625, the same on 1, 2, 3 ranks; band +- 18 %.
    {"method.type=wcsph", "tank_interior", {0.030, 0.043}},
    // The paper's reading (an elastic solid, docs/method.md "Why the paper cannot be followed
    // for a liquid"); each figure the same on 1, 2 and 3 ranks. The tilted tank keeps its tilt:
    // smallest centroid offset 0.99871 of the initial one (at most 1 by construction; band: down
    // to 0.98, where a solid that sags rather than sloshes would still be).
    {"method.type=hybrid;method.reading=paper", "slosh_kept", {0.98, 1.0}},
    // Viscous tank: surface range 8.334 dx after 3 s (bound 2 dx); band +- 5 %.
    {"method.type=hybrid;method.reading=paper", "viscous_range_dx", {7.9, 8.8}},
    // Dam break: the watchdog stops it at t = 0.06229 s (step 317); band +- 12 %.
    {"method.type=hybrid;method.reading=paper", "dam_diverged", {0.055, 0.070}},
    // Tank: interior 0.2103 (bound 0.01), bottom pressure -0.0821 (bound |.| < 0.05); +- 7 %.
    {"method.type=hybrid;method.reading=paper", "tank_interior", {0.195, 0.225}},
    {"method.type=hybrid;method.reading=paper", "tank_bottom", {-0.088, -0.076}},
    // Slow variants: the watchdog stops the tilted tank at dx 0.025 m at t = 0.07472 s (step
    // 361) and the dam break at dx 0.02 m at t = 0.04514 s (step 460); bands +- 12 %.
    {"method.type=hybrid;method.reading=paper", "slosh_fine_diverged", {0.066, 0.084}},
    {"method.type=hybrid;method.reading=paper", "dam_fine_diverged", {0.040, 0.051}},
};

/// In known-failure mode, the band of `check` for the method under test, if it is a known
/// failure; otherwise (or in an ordinary run) none: the check asserts its bound.
std::optional<Band> known_band(const std::string& check) {
  if (!known_failure_mode()) return std::nullopt;
  bool registered = false;
  for (const auto& k : kKnownFailures) {
    if (method_label() != k.method) continue;
    registered = true;
    if (check == k.check) return k.band;
  }
  if (!registered)
    ADD_FAILURE() << "known-failure mode, but no known failure of " << method_label();
  return std::nullopt;
}

std::vector<std::string> with(std::vector<std::string> base, const std::vector<std::string>& more) {
  base.insert(base.end(), more.begin(), more.end());
  return base;
}

std::string snapshot_name(int index) {
  char name[64];
  std::snprintf(name, sizeof name, "snapshot_%05d.h5", index);
  return name;
}

int snapshot_count(const std::filesystem::path& dir) {
  return static_cast<int>(json_number(read_text(dir / "summary.json"), "", "snapshots"));
}

/// "clamp_fraction mean M max X" from the run's counters, or "n/a" when the method has none.
std::string clamp_record(const std::filesystem::path& dir) {
  const std::string json = read_text(dir / "summary.json");
  const double mean = json_number(json, "clamp_fraction", "mean");
  if (std::isnan(mean)) return "clamp_fraction n/a";
  std::ostringstream s;
  s << "clamp_fraction mean " << mean << " max " << json_number(json, "clamp_fraction", "max");
  return s.str();
}

// --- the tilted tank -------------------------------------------------------------------------

/// The tank's fluid as one box per lattice row, each row cut where the tilted surface
/// y_s(x) = H + (x - W/2) tan(theta) passes above its sites. The rows reproduce the lattice the
/// generator lays in a box [0, W] x [0, top] (src/scene.cpp, for_each_lattice: first site
/// `nearest - dx/2` inside the faces; hexagonal rows (sqrt(3)/2) a apart, odd rows shifted by
/// a/2), so the staircase is that lattice with the sites above the surface left out.
std::vector<FluidBlock> tilted_fill(LatticeKind lattice, int dim, double dx, double W, double H,
                                    double theta) {
  const bool hex = lattice == LatticeKind::ClosePacked && dim == 2;
  const double a = hex ? dx * std::sqrt(2.0 / std::sqrt(3.0)) : dx;  // nearest distance
  const double inset = a - 0.5 * dx;
  const double row = hex ? 0.5 * std::sqrt(3.0) * a : dx;
  const double t = std::tan(theta);
  std::vector<FluidBlock> blocks;
  for (int k = 0;; ++k) {
    const double y = inset + k * row;
    if (y > H + 0.5 * W * t) break;
    const double shift = hex && (k % 2) ? 0.5 * a : 0.0;
    // first site of the row under the surface
    int n0 = 0;
    while (inset + shift + n0 * a <= W - inset && y >= H + (inset + shift + n0 * a - 0.5 * W) * t)
      ++n0;
    const double x0 = inset + shift + n0 * a;
    if (x0 > W - inset) continue;
    FluidBlock b;
    b.box.lo = {x0 - inset, y - inset, 0.0};
    b.box.hi = {W, y + inset + 0.4 * row, 0.0};
    blocks.push_back(b);
  }
  return blocks;
}

Case tank_case(const std::vector<std::string>& overrides, double dx, double end, double interval,
               bool laminar) {
  const std::string yaml = std::string(R"(
name: slosh_2d
dimension: 2
domain: {lo: [0.0, 0.0], hi: [2.0, 1.0]}
resolution: {dx: 0.04}
kernel: {type: cubic, support: 2.6}
fluid:
  - box: {lo: [0.0, 0.0], hi: [2.0, 0.5]}
walls: {sides: [x-, x+, y-], layers: 3}
material: {rho0: 1000.0, viscosity: 1.0e-6}
method: {type: wcsph}
time: {end: 1.0, cfl: 0.25}
output: {interval: 0.02, fields: [velocity, density, pressure]}
effects:
  gravity: [0.0, -9.81]
)") + (laminar ? "  viscosity: {model: laminar}\n"
               : "  viscosity: {model: artificial, alpha: 0.05}\n");
  std::vector<std::string> set = overrides;
  set.push_back("resolution.dx=" + std::to_string(dx));
  set.push_back("time.end=" + std::to_string(end));
  set.push_back("output.interval=" + std::to_string(interval));
  if (laminar) set.push_back("material.viscosity=0.2");
  Case c = parse_case_text(yaml, "slosh_2d.yaml", set);
  // Set after parsing: the one-row boxes overlap as boxes (each is at least 2 (nearest - dx/2)
  // tall to hold its row), not in particles, which the check below confirms.
  c.fluid = tilted_fill(fluid_lattice(c), 2, c.dx, 2.0, 0.5, 10.0 * std::numbers::pi / 180.0);
  std::vector<std::array<double, 3>> xs;
  generate_scene(c, [&](const SeedParticle& s) {
    if (s.kind == Kind::Fluid) xs.push_back(s.x);
  });
  double closest = 1e300;
  for (std::size_t i = 0; i < xs.size(); ++i)
    for (std::size_t j = i + 1; j < xs.size(); ++j)
      closest = std::min(closest, std::hypot(xs[i][0] - xs[j][0], xs[i][1] - xs[j][1]));
  if (!(closest > 0.99 * c.dx))
    throw std::logic_error("tilted fill: two particles closer than the lattice spacing");
  return c;
}

/// Linear sloshing period of the first mode (Lamb 1932, art. 227).
double linear_period(double W, double H) {
  const double k = std::numbers::pi / W;
  return 2.0 * std::numbers::pi / std::sqrt(kG * k * std::tanh(k * H));
}

/// `name`: the checks' names in kKnownFailures are name + "_kept" (the smallest centroid offset
/// over the run / the initial one) and name + "_diverged" (the time the watchdog stops the run).
void slosh_period(double dx, double end, const std::string& name) {
  const Case c = tank_case(method_overrides(), dx, end, 0.01, false);
  if (const auto band = known_band(name + "_diverged"))
    return testing::expect_diverged(
        c, "liquid_slosh", "[liquid] " + method_label() + " slosh dx " + std::to_string(dx), *band);
  const auto dir = run_in_temp_dir(c, "liquid_slosh");
  ASSERT_FALSE(dir.empty()) << "the run failed";
  // rank 0's checks (tests/support/mpi_checks.hpp): a failed ASSERT never skips the barrier
  on_rank0([&] {
    const int n = snapshot_count(dir);
    std::vector<double> t, xc;
    for (int s = 0; s < n; ++s) {
      const auto snap = read_snapshot(dir / snapshot_name(s), "fluid");
      const auto& x = snap.field("position");
      double sum = 0.0;
      for (std::int64_t i = 0; i < snap.count; ++i) sum += x[3 * i];
      t.push_back(snap.time);
      xc.push_back(sum / static_cast<double>(snap.count) - 1.0);  // W / 2 = 1 m
    }
    std::vector<double> crossings;
    for (std::size_t s = 1; s < t.size(); ++s)
      if ((xc[s - 1] > 0) != (xc[s] > 0))
        crossings.push_back(t[s - 1] + (t[s] - t[s - 1]) * xc[s - 1] / (xc[s - 1] - xc[s]));
    const double T_lin = linear_period(2.0, 0.5);
    const double T = crossings.size() >= 3 ? crossings[2] - crossings[0] : NAN;
    double xmin = 0.0;
    for (double v : xc) xmin = std::min(xmin, v);
    // the smallest offset over the run as a fraction of the initial one (negative once the
    // centroid crossed the middle; near 1 for an elastic solid, which keeps its tilt)
    const double kept = *std::min_element(xc.begin(), xc.end()) / xc.front();
    std::cout << "[liquid] " << method_label() << " slosh dx " << dx << ": centroid offset "
              << xc.front() << " m at t = 0, lowest " << xmin << " m (smallest offset / initial "
              << kept << "); " << crossings.size() << " crossings; period " << T
              << " s vs linear theory " << T_lin << " s (error " << (T - T_lin) / T_lin << "); "
              << clamp_record(dir) << "\n";
    if (const auto band = known_band(name + "_kept")) {
      EXPECT_PRED_FORMAT2(in_band, kept, *band) << "the surface did not slosh";
      return;
    }
    ASSERT_GE(crossings.size(), 3u)
        << "the surface did not slosh (an elastic solid keeps its tilt)";
    EXPECT_LT(std::abs(T - T_lin) / T_lin, 0.05);
  });
  if (rank() == 0) std::filesystem::remove_all(dir);
  MPI_Barrier(MPI_COMM_WORLD);
}

TEST(Liquid, SloshPeriod) {
  slosh_period(0.04, 2.7, "slosh");
}

TEST(LiquidSlow, SloshPeriodFine) {
  slosh_period(0.025, 2.7, "slosh_fine");
}

TEST(Liquid, ViscousSloshLevels) {
  const double dx = 0.04;
  const Case c = tank_case(method_overrides(), dx, 3.0, 0.5, true);
  const auto dir = run_in_temp_dir(c, "liquid_viscous_slosh");
  ASSERT_FALSE(dir.empty()) << "the run failed";
  // rank 0's checks (tests/support/mpi_checks.hpp): a failed ASSERT never skips the barrier
  on_rank0([&] {
    const auto snap = read_snapshot(dir / snapshot_name(snapshot_count(dir) - 1), "fluid");
    const auto& x = snap.field("position");
    const int bins = 20;  // 0.1 m each, >= 2 dx
    std::vector<double> top(bins, -1e300);
    for (std::int64_t i = 0; i < snap.count; ++i) {
      const int b = std::clamp(static_cast<int>(x[3 * i] / (2.0 / bins)), 0, bins - 1);
      top[b] = std::max(top[b], x[3 * i + 1]);
    }
    const auto [lo, hi] = std::minmax_element(top.begin(), top.end());
    const double range = *hi - *lo;
    // first and last bin: the surface height against the walls
    const double tilt = std::atan((top.back() - top.front()) / 1.9) * 180.0 / std::numbers::pi;
    std::cout << "[liquid] " << method_label() << " viscous slosh (nu 0.2) at t = " << snap.time
              << ": surface range " << range << " m (" << range / dx << " dx), tilt " << tilt
              << " deg; " << clamp_record(dir) << "\n";
    if (const auto band = known_band("viscous_range_dx"))
      EXPECT_PRED_FORMAT2(in_band, range / dx, *band);
    else
      EXPECT_LE(range, 2.0 * dx);
  });
  if (rank() == 0) std::filesystem::remove_all(dir);
  MPI_Barrier(MPI_COMM_WORLD);
}

// --- dam break -------------------------------------------------------------------------------

using testing::martin_moyce;

double interpolate(const std::vector<std::pair<double, double>>& rows, double T) {
  for (std::size_t k = 1; k < rows.size(); ++k)
    if (T <= rows[k].first) {
      const auto [T0, Z0] = rows[k - 1];
      const auto [T1, Z1] = rows[k];
      return Z0 + (Z1 - Z0) * (T - T0) / (T1 - T0);
    }
  return NAN;
}

struct DamResult {
  double worst = 0.0;  ///< largest |Z / Z_MM - 1| over T in [T_lo, T_hi]
  double at_worst = 0.0;
};

/// Runs a dam break, checks the surge front against Martin & Moyce on [T_lo, T_hi] and (if
/// `energy`) the energy bound; prints the measured numbers. `name`: the checks' names in
/// kKnownFailures are name + "_front", name + "_energy" and name + "_diverged" (the run does not
/// survive: the time the watchdog stops it).
void dam_break(const std::vector<std::string>& set, double T_lo, double T_hi, bool energy,
               const std::string& tag, const std::string& name) {
  std::vector<std::string> all = set;
  all.push_back("output.fields=[velocity, acceleration, density, pressure]");
  const Case c = parse_case(std::string(HYBRIDSPH_SOURCE_DIR) + "/cases/dam_break_2d.yaml", all);
  const Resolved r = resolve(c);
  if (const auto band = known_band(name + "_diverged"))
    return testing::expect_diverged(c, "liquid_dam", "[liquid] " + method_label() + " " + tag,
                                    *band);
  const auto dir = run_in_temp_dir(c, "liquid_dam");
  ASSERT_FALSE(dir.empty()) << "the run failed (blew up?)";
  // rank 0's checks (tests/support/mpi_checks.hpp): a failed ASSERT never skips the barrier
  on_rank0([&] {
    const auto mm = martin_moyce();
    ASSERT_GT(mm.size(), 10u) << "reference data missing";
    const double scale = std::sqrt(2.0 * kG / 1.0);  // T = t sqrt(2 g / a), a = 1 m
    const int n = snapshot_count(dir);
    DamResult res;
    double max_power = 0.0, max_elastic = 0.0, Z_hi = NAN;
    int checked = 0;
    std::ostringstream series;
    for (int s = 0; s < n; ++s) {
      const auto snap = read_snapshot(dir / snapshot_name(s), "fluid");
      const auto& x = snap.field("position");
      const auto& v = snap.field("velocity");
      const auto& a = snap.field("acceleration");
      const auto& rho = snap.field("density");
      const auto& p = snap.field("pressure");
      double front = 0.0, power = 0.0, elastic = 0.0;
      const double m = r.fluid_mass / static_cast<double>(r.n_fluid);
      for (std::int64_t i = 0; i < snap.count; ++i) {
        if (x[3 * i + 1] < 0.05) front = std::max(front, x[3 * i]);
        for (int k = 0; k < 3; ++k) power += m * a[3 * i + k] * v[3 * i + k];
        const double eps = (rho[i] - c.material.rho0) / c.material.rho0;
        elastic += m * std::max(p[i], 0.0) * std::max(eps, 0.0) / c.material.rho0;
      }
      max_power = std::max(max_power, std::abs(power));
      max_elastic = std::max(max_elastic, elastic);
      const double T = snap.time * scale;
      if (T >= T_lo - 1e-9 && T <= T_hi + 1e-9) {
        const double Zmm = interpolate(mm, T);
        const double err = front / Zmm - 1.0;
        ++checked;
        if (std::abs(err) > std::abs(res.worst)) {
          res.worst = err;
          res.at_worst = T;
        }
        if (s % 5 == 0 || T >= T_hi - 0.05)
          series << " T " << T << " Z " << front << " (" << Zmm << ")";
        Z_hi = front;
      }
    }
    const std::string json = read_text(dir / "summary.json");
    const double e0 = json_number(json, "energy", "initial_total");
    const double e1 = json_number(json, "energy", "total");
    const double heat = json_number(json, "energy", "heat");
    const double kin = json_number(json, "energy", "kinetic");
    const double steps = json_number(json, "", "steps");
    const double wall = json_number(json, "", "wall_seconds");
    const double bound = 2.0 * r.dt * max_power + max_elastic;
    std::cout << "[liquid] " << method_label() << " " << tag << ": front" << series.str()
              << "; worst |Z/Z_MM - 1| " << res.worst << " at T " << res.at_worst << " over "
              << checked << " snapshots; Z at T_hi " << Z_hi << "; energy E0 " << e0 << " J E_end "
              << e1 << " J (heat " << heat << " J, kinetic " << kin << " J), rise " << e1 - e0
              << " J vs bound 2 dt max|P| + E_el = " << bound << " J; steps " << steps << ", wall "
              << wall << " s, " << (r.n_fluid + r.n_wall) * steps / wall << " particle-steps/s; "
              << clamp_record(dir) << "\n";
    EXPECT_GT(checked, 0);
    if (const auto band = known_band(name + "_front"))
      EXPECT_PRED_FORMAT2(in_band, res.worst, *band) << "signed worst Z / Z_MM - 1";
    else
      EXPECT_LE(std::abs(res.worst), 0.15) << "surge front vs Martin & Moyce (1952)";
    if (!energy) return;
    if (const auto band = known_band(name + "_energy"))
      EXPECT_PRED_FORMAT2(in_band, (e1 - e0) / std::abs(e0), *band) << "(E_end - E0) / |E0|";
    else
      EXPECT_LE(e1 - e0, bound) << "energy rose above the bound of docs/method.md";
  });
  if (rank() == 0) std::filesystem::remove_all(dir);
  MPI_Barrier(MPI_COMM_WORLD);
}

TEST(Liquid, DamBreak) {
  // T = 3 at t = 3 / sqrt(2 g) = 0.677 s
  dam_break(
      with(method_overrides(), {"resolution.dx=0.04", "time.end=0.68", "output.interval=0.02"}),
      1.0, 3.0, true, "dam break dx 0.04", "dam");
}

TEST(LiquidSlow, DamBreakFine) {
  dam_break(with(method_overrides(), {"time.end=0.68", "output.interval=0.02"}), 1.0, 3.0, true,
            "dam break dx 0.02", "dam_fine");
}

// --- hydrostatic tank ------------------------------------------------------------------------

TEST(Liquid, HydrostaticTank) {
  // Settled for 2 s; the checks use each particle's mean over [1.5, 2] s (51 snapshots): the
  // tank starts on an uncompressed lattice and rings acoustically (period 4 H / c0 ~ 0.06 s),
  // which a static pressure probe averages out.
  const Case c = parse_case(
      std::string(HYBRIDSPH_SOURCE_DIR) + "/cases/hydrostatic_2d.yaml",
      with(method_overrides(), {"resolution.dx=0.025", "time.end=2.0", "output.interval=0.01"}));
  const auto dir = run_in_temp_dir(c, "liquid_tank");
  ASSERT_FALSE(dir.empty()) << "the run failed";
  // rank 0's checks (tests/support/mpi_checks.hpp): a failed ASSERT never skips the barrier
  on_rank0([&] {
    const double eta = 0.01, rho0 = c.material.rho0;  // eta: the paper's 1 % (docs/paper.md)
    const double support = c.kernel.support * c.dx;
    const int n = snapshot_count(dir);
    std::vector<double> y, rho, p;
    int samples = 0;
    double time = 0.0, x_lo = 1e300, x_hi = -1e300, y_lo = 1e300;
    for (int s = 0; s < n; ++s) {
      const auto snap = read_snapshot(dir / snapshot_name(s), "fluid");
      if (snap.time < 1.5 - 1e-9) continue;
      const auto& xs = snap.field("position");
      const auto& rs = snap.field("density");
      const auto& ps = snap.field("pressure");
      y.resize(snap.count, 0.0);
      rho.resize(snap.count, 0.0);
      p.resize(snap.count, 0.0);
      for (std::int64_t i = 0; i < snap.count; ++i) {
        y[i] += xs[3 * i + 1];
        rho[i] += rs[i];
        p[i] += ps[i];
        x_lo = std::min(x_lo, xs[3 * i]);
        x_hi = std::max(x_hi, xs[3 * i]);
        y_lo = std::min(y_lo, xs[3 * i + 1]);
      }
      ++samples;
      time = snap.time;
    }
    ASSERT_GT(samples, 10);
    for (std::size_t i = 0; i < y.size(); ++i) {
      y[i] /= samples;
      rho[i] /= samples;
      p[i] /= samples;
    }
    double top = -1e300;
    for (double yi : y) top = std::max(top, yi);
    double max_compression = -1e300, max_interior = 0.0, p_bottom = 0.0, y_bottom = 0.0;
    int n_bottom = 0;
    for (std::size_t i = 0; i < y.size(); ++i) {
      const double err = (rho[i] - rho0) / rho0;
      max_compression = std::max(max_compression, err);
      if (y[i] < top - support) max_interior = std::max(max_interior, std::abs(err));
      if (y[i] < 2.0 * c.dx) {
        p_bottom += p[i];
        y_bottom += y[i];
        ++n_bottom;
      }
    }
    ASSERT_GT(n_bottom, 0);
    p_bottom /= n_bottom;
    y_bottom /= n_bottom;
    // rho0 g (H - y) with H = M / (rho0 W), the depth of the tank's mass at rest density: by
    // momentum balance the pressure at y_b carries the weight above it, g (M / W - rho0 y_b)
    // (to the 0.5 % compression). The top particle's centre lies about dx/2 below that surface.
    const Resolved r = resolve(c);
    const double W = c.domain.hi[0] - c.domain.lo[0];
    const double H = r.fluid_mass / (rho0 * W);
    const double p_ref = rho0 * kG * (H - y_bottom);
    std::cout << "[liquid] " << method_label() << " hydrostatic tank (H " << H
              << " m, top particle " << top << " m), mean over [1.5, " << time
              << "] s: max compression " << max_compression << ", interior max |rho - rho0|/rho0 "
              << max_interior << ", bottom pressure " << p_bottom << " Pa vs rho0 g (H - y) "
              << p_ref << " Pa (error " << (p_bottom - p_ref) / p_ref << "); " << clamp_record(dir)
              << "\n";
    if (const auto band = known_band("tank_compression"))
      EXPECT_PRED_FORMAT2(in_band, max_compression, *band);
    else
      EXPECT_LE(max_compression, eta);
    if (const auto band = known_band("tank_interior"))
      EXPECT_PRED_FORMAT2(in_band, max_interior, *band);
    else
      EXPECT_LE(max_interior, eta);
    if (const auto band = known_band("tank_bottom"))
      EXPECT_PRED_FORMAT2(in_band, (p_bottom - p_ref) / p_ref, *band);
    else
      EXPECT_LT(std::abs(p_bottom - p_ref) / p_ref, 0.05);
    // The walls are boundary particles outside the domain box: a fluid particle beyond a face
    // has entered the wall.
    const bool inside = x_lo >= c.domain.lo[0] && x_hi <= c.domain.hi[0] && y_lo >= c.domain.lo[1];
    EXPECT_TRUE(inside) << "a fluid particle left the tank: x in [" << x_lo << ", " << x_hi
                        << "], y >= " << y_lo;
  });
  if (rank() == 0) std::filesystem::remove_all(dir);
  MPI_Barrier(MPI_COMM_WORLD);
}

}  // namespace
}  // namespace hybridsph
