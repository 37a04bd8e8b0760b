// The hybrid pressure potential (paper eqs. 10-15, 19, 21) and the readings of
// docs/method.md, "Open points and the readings chosen", points 1-7, and the stability of the
// calibrated rest lattice (cubic vs close packed; point 1).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "methods/hybrid/method.hpp"

namespace hybridsph::hybrid {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kInfinity = std::numeric_limits<double>::infinity();
const PotentialShape kFig1{3.0, 0.6, 1.25, 1.0};  // the paper's Fig. 1

std::vector<PotentialShape> shapes() {
  return {kFig1, {3.0, 0.3, 0.5, 0.8}, {2.0, 0.6, 2.0, 2.25}, {1.5, 0.5, 1.0, 1.0}};
}

// R in (core, h) on a grid that crowds towards the core, where the force varies fastest.
std::vector<double> radii(const PotentialShape& s, int n = 200) {
  std::vector<double> out;
  const double a = core_radius(s);
  for (int k = 1; k < n; ++k) {
    const double t = static_cast<double>(k) / n;
    out.push_back(a + (s.h - a) * t * t);
  }
  return out;
}

double max_abs_force(const PotentialShape& s) {
  double m = 0;
  const double R0 = zero_force_distance(s);
  for (double R : radii(s))
    if (R > R0) m = std::max(m, std::abs(force(R, s)));  // the cohesive well: O(1) scale
  return m;
}

// ---------------------------------------------------------------------------------------
// Force, pair energy, potential (point 3 and the Gamma question)
// ---------------------------------------------------------------------------------------

TEST(HybridPotential, ZeroForceDistanceOfFig1) {
  // docs/paper.md point 1 quotes R ~ 0.733 for Fig. 1's values.
  const double R0 = zero_force_distance(kFig1);
  EXPECT_NEAR(R0, 0.7332, 5e-4);
  EXPECT_GT(bracket_force(R0 * (1 - 1e-9), kFig1), 0.0);
  EXPECT_LT(bracket_force(R0 * (1 + 1e-9), kFig1), 0.0);
  // Independent of h and alpha: only eps and zeta shape the bracket.
  EXPECT_DOUBLE_EQ(zero_force_distance({7.0, 0.6, 1.25, 2.0}), R0);
}

TEST(HybridPotential, ForceIsMinusDerivativeOfPairEnergy) {
  for (const PotentialShape& s : shapes()) {
    // Pure relative error is meaningless where the force vanishes (at R0 and at h), so the
    // tolerance is relative to max(|F(R)|, the depth of the cohesive well).
    const double scale = max_abs_force(s);
    for (double R : radii(s)) {
      const double d = 1e-5 * std::min(R - core_radius(s), s.h - R);
      const double fd = -(pair_energy(R + d, s) - pair_energy(R - d, s)) / (2 * d);
      const double f = force(R, s);
      EXPECT_NEAR(fd, f, 1e-6 * std::max(std::abs(f), scale)) << "R = " << R << " h = " << s.h;
    }
  }
}

TEST(HybridPotential, PairEnergyVanishesAtCutoffAndIsMinimalAtZeroForce) {
  for (const PotentialShape& s : shapes()) {
    EXPECT_EQ(pair_energy(s.h, s), 0.0);
    EXPECT_EQ(pair_energy(1.5 * s.h, s), 0.0);
    EXPECT_NEAR(pair_energy(s.h * (1 - 1e-9), s), 0.0, 1e-12);
    const double R0 = zero_force_distance(s);
    EXPECT_LT(pair_energy(R0, s), pair_energy(R0 - 1e-3, s));
    EXPECT_LT(pair_energy(R0, s), pair_energy(R0 + 1e-3, s));
    EXPECT_LT(pair_energy(R0, s), 0.0);  // a bound pair
  }
}

TEST(HybridPotential, PotentialDerivativeIsTheGammaFreeBracket) {
  for (const PotentialShape& s : shapes()) {
    for (double R : radii(s)) {
      const double d = 1e-5 * std::min(R - core_radius(s), s.h - R);
      const double fd = -(potential(R + d, s) - potential(R - d, s)) / (2 * d);
      const double b = bracket_force(R, s);
      const double scale = std::abs(bracket_force(0.5 * (zero_force_distance(s) + s.h), s));
      EXPECT_NEAR(fd, b, 1e-6 * std::max(std::abs(b), scale)) << "R = " << R;
      // (11): the force is the bracket times Gamma = h - R.
      EXPECT_NEAR(force(R, s), b * (s.h - R), 1e-14 * std::abs(b) * s.h);
    }
  }
}

TEST(HybridPotential, RepulsiveInsideMinimumCohesiveOutsideZeroBeyondCutoff) {
  for (const PotentialShape& s : shapes()) {
    const double R0 = zero_force_distance(s);
    for (double R : radii(s)) {
      if (R < R0 * (1 - 1e-9)) {
        EXPECT_GT(force(R, s), 0.0) << "R = " << R;
      } else if (R > R0 * (1 + 1e-9)) {
        EXPECT_LT(force(R, s), 0.0) << "R = " << R;
      }
    }
    EXPECT_EQ(force(s.h, s), 0.0);
    EXPECT_EQ(force(1.01 * s.h, s), 0.0);
    EXPECT_EQ(force(10 * s.h, s), 0.0);
    EXPECT_EQ(potential(s.h, s), 0.0);
  }
}

TEST(HybridPotential, HardCoreIsImpenetrable) {
  const double a = core_radius(kFig1);
  EXPECT_DOUBLE_EQ(a, 0.54);
  EXPECT_EQ(force(a, kFig1), std::numeric_limits<double>::infinity());
  EXPECT_EQ(pair_energy(0.5 * a, kFig1), std::numeric_limits<double>::infinity());
  EXPECT_GT(force(a * (1 + 1e-6), kFig1), 1e10);
}

TEST(HybridPotential, PrintedSignOfEq11AttractsAtCoreOurReadingRepels) {
  // Pair on a line: r_i = 0, r_j = R, R_vec = r_j - r_i = +R. Eq. (11) as printed:
  //   F_i = -A [3.5 pi^2/(zeta (R-0.85eps)^2) - 4/(R-0.9eps)^3] Gamma R_vec/R.
  const PotentialShape& s = kFig1;
  const double R = 0.6;  // inside the minimum
  const double A = 5.25 / (6 * kPi * s.h);
  const double printed = -A *
                         (3.5 * kPi * kPi / (s.zeta * std::pow(R - 0.85 * s.eps, 2)) -
                          4 / std::pow(R - 0.9 * s.eps, 3)) *
                         (s.h - R);
  EXPECT_GT(printed, 0.0);  // points towards j: attraction at the core (docs/paper.md point 3)
  const double ours = -force(R, s) * (+1.0);  // F_i = -force(R) (r_j - r_i)/R
  EXPECT_LT(ours, 0.0);                       // points away from j: repulsion
  EXPECT_NEAR(std::abs(ours), std::abs(printed), 1e-12 * std::abs(printed));
}

TEST(HybridPotential, ForceDerivativesMatchFiniteDifferences) {
  for (const PotentialShape& s : shapes()) {
    for (double R : radii(s, 40)) {
      const double d = 1e-6 * std::min(R - core_radius(s), s.h - R);
      const double fdR = (force(R + d, s) - force(R - d, s)) / (2 * d);
      EXPECT_NEAR(force_dR(R, s), fdR, 1e-6 * std::abs(fdR) + 1e-8);
      PotentialShape up = s, dn = s;
      const double dh = 1e-6 * (s.h - R);
      up.h += dh;
      dn.h -= dh;
      const double fdh = (force(R, up) - force(R, dn)) / (2 * dh);
      EXPECT_NEAR(force_dh(R, s), fdh, 1e-6 * std::abs(fdh) + 1e-8);
    }
  }
}

// ---------------------------------------------------------------------------------------
// Calibration (points 1, 2, 4)
// ---------------------------------------------------------------------------------------

const Lattice kLattices[] = {Lattice::Cubic, Lattice::ClosePacked};

const char* name(Lattice lattice) {
  return lattice == Lattice::Cubic ? "Cubic" : "ClosePacked";
}

// Sites of the lattice with nearest distance 1 and 0 < |r| < radius, built independently of the
// library (which uses primitive vectors and an even-sum rule): hexagonal as two rectangular
// sublattices (i, j sqrt3) and (i + 1/2, (j + 1/2) sqrt3); FCC as the cubic cell of side
// sqrt(2) with its four-point basis.
std::vector<Eigen::Vector3d> test_sites(int dim, Lattice lattice, double radius) {
  std::vector<Eigen::Vector3d> basis, out;
  Eigen::Vector3d cell = Eigen::Vector3d::Zero();
  if (dim == 1 || lattice == Lattice::Cubic) {
    basis = {Eigen::Vector3d::Zero()};
    for (int d = 0; d < dim; ++d) cell[d] = 1.0;
  } else if (dim == 2) {
    cell = {1.0, std::sqrt(3.0), 0.0};
    basis = {{0, 0, 0}, {0.5, 0.5 * std::sqrt(3.0), 0}};
  } else {
    const double c = std::sqrt(2.0);
    cell = {c, c, c};
    basis = {{0, 0, 0}, {0, c / 2, c / 2}, {c / 2, 0, c / 2}, {c / 2, c / 2, 0}};
  }
  const int N = static_cast<int>(radius) + 2;
  const int ny = dim >= 2 ? N : 0, nz = dim >= 3 ? N : 0;
  for (int i = -N; i <= N; ++i)
    for (int j = -ny; j <= ny; ++j)
      for (int k = -nz; k <= nz; ++k)
        for (const Eigen::Vector3d& b : basis) {
          const Eigen::Vector3d r = Eigen::Vector3d(i * cell[0], j * cell[1], k * cell[2]) + b;
          const double R = r.norm();
          if (R > 1e-9 && R < radius * (1 - 1e-12)) out.push_back(r);
        }
  return out;
}

struct LatticeSum {
  double sum = 0;      ///< sum_j force(|r_j|) |r_j|
  double sum_abs = 0;  ///< the same over |core term| + |well term| of each force
  int sites = 0;
};

// Sum of force(|r_j|) |r_j| over the lattice of nearest distance s, enumerated site by site
// (independently of the library's shell bookkeeping). Each force is also split into its
// core part A 4/(R-a)^3 Gamma and its well part -A B/(R-b)^2 Gamma: their magnitudes are the
// scale against which "zero" is judged (a single term can vanish on its own, e.g. in 1D with
// only nearest neighbours, where the rest spacing is the zero-force distance).
LatticeSum lattice_virial(int dim, Lattice lattice, double s, const PotentialShape& shape) {
  LatticeSum out;
  const double A = 5.25 / (6 * kPi * shape.h), a = 0.9 * shape.eps, b = 0.85 * shape.eps;
  const double B = 3.5 * kPi * kPi / shape.zeta;
  for (const Eigen::Vector3d& n : test_sites(dim, lattice, shape.h / s + 1.0)) {
    const double R = s * n.norm();
    out.sum += force(R, shape) * R;
    if (R < shape.h) {
      ++out.sites;
      const double core_part = A * 4 / std::pow(R - a, 3) * (shape.h - R) * R;
      const double well_part = A * B / std::pow(R - b, 2) * (shape.h - R) * R;
      out.sum_abs += core_part + well_part;
    }
  }
  return out;
}

// Virial pressure with the cut-off dilating with the lattice: h = (support / q) * nearest.
double scaled_pressure(int dim, Lattice lattice, double support, double nearest,
                       const Calibration& c) {
  PotentialShape sh = c.shape;
  sh.h = support / nearest_over_dx(dim, lattice) * nearest;
  return virial_pressure(dim, lattice, nearest, sh);
}

const double kSupports[] = {2.0, 2.6, 3.0, 4.0};

TEST(HybridLattice, NearestDistancesGiveOneParticlePerDxD) {
  EXPECT_EQ(nearest_over_dx(1, Lattice::Cubic), 1.0);
  EXPECT_EQ(nearest_over_dx(1, Lattice::ClosePacked), 1.0);  // 1D: both are the chain
  EXPECT_EQ(nearest_over_dx(2, Lattice::Cubic), 1.0);
  EXPECT_EQ(nearest_over_dx(3, Lattice::Cubic), 1.0);
  EXPECT_NEAR(nearest_over_dx(2, Lattice::ClosePacked), 1.0745699318, 1e-10);
  EXPECT_NEAR(nearest_over_dx(2, Lattice::ClosePacked), std::sqrt(2 / std::sqrt(3.0)), 1e-15);
  EXPECT_NEAR(nearest_over_dx(3, Lattice::ClosePacked), 1.1224620483, 1e-10);
  // FCC: cubic cell c = 4^(1/3) dx holds 4 particles, a = c / sqrt(2).
  EXPECT_NEAR(nearest_over_dx(3, Lattice::ClosePacked), std::cbrt(4.0) / std::sqrt(2.0), 1e-15);
  for (int dim = 1; dim <= 3; ++dim)
    for (Lattice L : kLattices) {
      // Volume of the primitive cell at nearest distance q = nearest_over_dx is dx^D = 1.
      const auto a = primitive_vectors(dim, L);
      // The primitive vectors in the leading dim x dim block of a 3 x 3 identity: the same
      // determinant, computed in closed form (a dynamic matrix's LU trips GCC 12's
      // -Wmaybe-uninitialized inside Eigen's AVX-512 code).
      Eigen::Matrix3d M = Eigen::Matrix3d::Identity();
      for (int i = 0; i < dim; ++i)
        for (int c = 0; c < dim; ++c) M(i, c) = a[i][c];
      EXPECT_NEAR(std::abs(M.determinant()) * std::pow(nearest_over_dx(dim, L), dim), 1.0, 1e-14)
          << "D = " << dim << " " << name(L);
      // The library's sites are the independent enumeration's (same norms, same count), and
      // the nearest distance is 1 with the coordination number of the lattice.
      std::vector<double> mine, theirs;
      for (const auto& r : lattice_sites(dim, L, 3.3))
        mine.push_back(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
      for (const Eigen::Vector3d& r : test_sites(dim, L, 3.3)) theirs.push_back(r.squaredNorm());
      std::sort(mine.begin(), mine.end());
      std::sort(theirs.begin(), theirs.end());
      ASSERT_EQ(mine.size(), theirs.size()) << "D = " << dim << " " << name(L);
      for (std::size_t i = 0; i < mine.size(); ++i) EXPECT_NEAR(mine[i], theirs[i], 1e-12);
      const int z = static_cast<int>(
          std::count_if(mine.begin(), mine.end(), [](double m2) { return m2 < 1 + 1e-9; }));
      EXPECT_NEAR(mine.front(), 1.0, 1e-12);
      const bool cp = L == Lattice::ClosePacked && dim > 1;
      EXPECT_EQ(z, dim == 1 ? 2 : cp ? (dim == 2 ? 6 : 12) : 2 * dim);
    }
}

TEST(HybridCalibration, RestLatticeHasZeroVirial) {
  for (int dim = 1; dim <= 3; ++dim)
    for (Lattice L : kLattices)
      for (double S : kSupports) {
        const Calibration c = calibrate(dim, S, 0.6, 1.25, 1.0, 0.01, L);
        const LatticeSum v = lattice_virial(dim, L, c.s, c.shape);
        const std::string where =
            "D = " + std::to_string(dim) + " " + name(L) + " S = " + std::to_string(S);
        EXPECT_LE(std::abs(v.sum), 1e-12 * v.sum_abs) << where;
        EXPECT_GT(v.sum_abs, 0.0);
        EXPECT_EQ(c.neighbours, v.sites) << where;
        EXPECT_NEAR(virial_pressure(dim, L, c.s, c.shape), 0.0, 1e-12 * c.bulk_modulus) << where;
        EXPECT_GT(c.s, 0.54);
        EXPECT_LE(c.s, c.zero_force_distance);
      }
}

TEST(HybridCalibration, RecordsTheLatticeAndItsPhysicalPlacement) {
  for (int dim = 1; dim <= 3; ++dim)
    for (Lattice L : kLattices)
      for (double S : kSupports) {
        const Calibration c = calibrate(dim, S, 0.6, 1.25, 1.0, 0.01, L);
        const double q = nearest_over_dx(dim, L);
        EXPECT_EQ(c.lattice, L);
        EXPECT_EQ(c.nearest_over_dx, q);
        // l = q dx / s: the nearest pair sits at q dx in metres, the support at S dx.
        EXPECT_DOUBLE_EQ(c.length_unit_over_dx, q / c.s);
        EXPECT_NEAR(c.h * c.length_unit_over_dx, S, 1e-13 * S);  // h_phys = S dx
        EXPECT_DOUBLE_EQ(c.shape.h, c.h);
        // xi in dx: the nearest distance of the lattice compressed by the volume fraction eta.
        EXPECT_NEAR(c.xi * c.length_unit_over_dx, q * std::pow(0.99, 1.0 / dim), 1e-14);
      }
}

// In 1D both lattice kinds are the chain. (The table of docs/method.md is the program's own
// output and is not pinned: the zero-virial, stability and modulus tests check each row's
// defining property instead.)
TEST(HybridCalibration, OneDimensionalLatticeKindsAreTheChain) {
  const Calibration a = calibrate(1, 2.6, 0.6, 1.25, 1.0, 0.01, Lattice::Cubic);
  const Calibration b = calibrate(1, 2.6, 0.6, 1.25, 1.0, 0.01, Lattice::ClosePacked);
  EXPECT_EQ(a.s, b.s);
  EXPECT_EQ(a.bulk_modulus, b.bulk_modulus);
}

TEST(HybridCalibration, DefaultLatticeIsClosePacked) {
  EXPECT_EQ(kDefaultLattice, Lattice::ClosePacked);
  HybridParams p;
  for (int dim = 1; dim <= 3; ++dim) {
    const Calibration a = calibrate(dim, 2.6, p);
    const Calibration b = calibrate(dim, 2.6, p.eps, p.zeta, p.alpha, p.eta);
    const Calibration c = calibrate(dim, 2.6, p, Lattice::ClosePacked);
    EXPECT_EQ(a.lattice, Lattice::ClosePacked);
    EXPECT_EQ(b.lattice, Lattice::ClosePacked);
    EXPECT_EQ(a.s, c.s);
    EXPECT_EQ(b.s, c.s);
    EXPECT_EQ(a.bulk_modulus, c.bulk_modulus);
  }
}

TEST(HybridCalibration, OneDimensionalNearestNeighbourLatticeSitsAtZeroForce) {
  // D = 1, support 2: the only neighbours are at +-s, so zero virial means force(s) = 0.
  const Calibration c = calibrate(1, 2.0, 0.6, 1.25, 1.0, 0.01);
  EXPECT_NEAR(c.s, zero_force_distance(kFig1), 1e-12);
  EXPECT_EQ(c.neighbours, 2);
}

TEST(HybridCalibration, BulkModulusPositiveAndEqualToMinusVdPdV) {
  for (int dim = 1; dim <= 3; ++dim)
    for (Lattice L : kLattices)
      for (double S : kSupports) {
        const Calibration c = calibrate(dim, S, 0.6, 1.25, 1.0, 0.01, L);
        EXPECT_GT(c.bulk_modulus, 0.0);
        const double d = 1e-5 * c.s;
        const double dP =
            scaled_pressure(dim, L, S, c.s + d, c) - scaled_pressure(dim, L, S, c.s - d, c);
        const double K_fd = -(c.s / dim) * dP / (2 * d);  // -V dP/dV, V ~ s^D
        EXPECT_NEAR(c.bulk_modulus, K_fd, 1e-6 * K_fd)
            << "D = " << dim << " " << name(L) << " S = " << S;
      }
}

TEST(HybridCalibration, DilationRaisesTensionCompressionRaisesPressure) {
  for (int dim = 1; dim <= 3; ++dim)
    for (Lattice L : kLattices)
      for (double S : kSupports) {
        const Calibration c = calibrate(dim, S, 0.6, 1.25, 1.0, 0.01, L);
        const double P0 = scaled_pressure(dim, L, S, c.s, c);
        for (double f : {1e-3, 1e-2, 3e-2}) {
          EXPECT_LT(scaled_pressure(dim, L, S, c.s * (1 + f), c), P0);
          EXPECT_GT(scaled_pressure(dim, L, S, c.s * (1 - f), c), P0);
          // The same with the cut-off held where the rest lattice put it.
          EXPECT_LT(virial_pressure(dim, L, c.s * (1 + f), c.shape), P0);
          EXPECT_GT(virial_pressure(dim, L, c.s * (1 - f), c.shape), P0);
        }
      }
}

TEST(HybridCalibration, FixedSupportModulusMatchesOneSidedDifference) {
  for (int dim = 1; dim <= 3; ++dim)
    for (Lattice L : kLattices)
      for (double S : kSupports) {
        const Calibration c = calibrate(dim, S, 0.6, 1.25, 1.0, 0.01, L);
        const double d = 1e-6 * c.s;
        auto P = [&](double sp) { return virial_pressure(dim, L, sp, c.shape); };
        // second-order one-sided difference from the compressed side
        const double dPds = (3 * P(c.s) - 4 * P(c.s - d) + P(c.s - 2 * d)) / (2 * d);
        const double K_fd = -(c.s / dim) * dPds;
        EXPECT_GT(c.bulk_modulus_fixed_support, 0.0);
        EXPECT_NEAR(c.bulk_modulus_fixed_support, K_fd, 1e-5 * K_fd)
            << "D " << dim << " " << name(L) << " S " << S;
      }
}

TEST(HybridCalibration, CubicVirialPressureOverloadIsTheCubicLattice) {
  const PotentialShape sh{2.1, 0.6, 1.25, 1.0};
  for (int dim = 1; dim <= 3; ++dim)
    EXPECT_EQ(virial_pressure(dim, 0.71, sh), virial_pressure(dim, Lattice::Cubic, 0.71, sh));
}

TEST(HybridCalibration, ClampDistanceFollowsEta) {
  for (int dim = 1; dim <= 3; ++dim)
    for (Lattice L : kLattices)
      for (double eta : {0.005, 0.01, 0.02}) {
        const Calibration c = calibrate(dim, 3.0, 0.6, 1.25, 1.0, eta, L);
        EXPECT_NEAR(c.xi, c.s * std::pow(1 - eta, 1.0 / dim), 1e-15);
        EXPECT_GT(c.xi, 0.54);
        EXPECT_DOUBLE_EQ(c.force_at_xi, force(c.xi, c.shape));
        EXPECT_GT(c.force_at_xi, 0.0);  // a compressed pair pushes apart
        // A volume compressed by eta has its nearest distance at xi (point 4).
        EXPECT_NEAR(std::pow(c.xi / c.s, dim), 1 - eta, 1e-14);
      }
}

TEST(HybridCalibration, RefusesClampInsideHardCore) {
  try {
    calibrate(1, 2.0, 0.6, 1.25, 1.0, 0.3);  // xi = 0.7 * 0.733 = 0.51 < 0.54
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("eta"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("hard core"), std::string::npos) << e.what();
  }
}

TEST(HybridCalibration, RefusesInputsWithoutZeroVirialSpacing) {
  auto message = [](auto&& call) {
    try {
      call();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  EXPECT_EQ(message([] { calibrate(2, 1.0, 0.6, 1.25, 1.0, 0.01); }).rfind("support_over_dx", 0),
            0u);
  // 1.05 dx exceeds the square lattice's nearest distance but not the hexagonal one's.
  EXPECT_EQ(message([] { calibrate(2, 1.05, 0.6, 1.25, 1.0, 0.01); }).rfind("support_over_dx", 0),
            0u);
  EXPECT_EQ(message([] { calibrate(2, 3.0, -0.6, 1.25, 1.0, 0.01); }).rfind("eps", 0), 0u);
  EXPECT_EQ(message([] { calibrate(2, 3.0, 0.6, 0.0, 1.0, 0.01); }).rfind("zeta", 0), 0u);
  EXPECT_EQ(message([] { calibrate(2, 3.0, 0.6, 1.25, 1.0, 0.0); }).rfind("eta", 0), 0u);
  EXPECT_EQ(message([] { calibrate(4, 3.0, 0.6, 1.25, 1.0, 0.01); }).rfind("dim", 0), 0u);
}

TEST(HybridCalibration, HybridParamsOverloadUsesTheUsersValues) {
  HybridParams p;
  p.eps = 0.5;
  p.zeta = 1.0;
  p.eta = 0.02;
  for (Lattice L : kLattices) {
    const Calibration a = calibrate(3, 2.5, p, L);
    const Calibration b = calibrate(3, 2.5, 0.5, 1.0, p.alpha, 0.02, L);
    EXPECT_EQ(a.s, b.s);
    EXPECT_EQ(a.xi, b.xi);
    EXPECT_EQ(a.shape.eps, 0.5);
    EXPECT_EQ(a.lattice, L);
  }
}

TEST(HybridCalibration, PhysicalBulkModulusIsRho0C0Squared) {
  // force_phys(R) = F0 force(R / l); dilate the physical lattice (and the support with it)
  // and measure -V dP/dV in SI units, V = spacing^D per particle.
  const double dx = 0.02, rho0 = 1000.0, c0 = 30.0;
  for (int dim = 1; dim <= 3; ++dim)
    for (Lattice L : kLattices)
      for (double S : kSupports) {
        const Calibration c = calibrate(dim, S, 0.6, 1.25, 1.0, 0.01, L);
        const PhysicalScale ps = physical_scale(c, dim, dx, rho0, c0);
        const double q = nearest_over_dx(dim, L);
        EXPECT_NEAR(ps.length_unit, q * dx / c.s, 1e-15);
        auto P_phys = [&](double spacing) {  // (volume per particle)^(1/D), metres
          PotentialShape sh = c.shape;
          sh.h = S * spacing / ps.length_unit;
          LatticeSum v = lattice_virial(dim, L, q * spacing / ps.length_unit, sh);
          return ps.force_scale * ps.length_unit * v.sum / (2 * dim * std::pow(spacing, dim));
        };
        const double d = 1e-5 * dx;
        const double K = -(dx / dim) * (P_phys(dx + d) - P_phys(dx - d)) / (2 * d);
        EXPECT_NEAR(K, rho0 * c0 * c0, 1e-6 * rho0 * c0 * c0)
            << "D = " << dim << " " << name(L) << " S = " << S;
        EXPECT_NEAR(P_phys(dx), 0.0, 1e-9 * rho0 * c0 * c0);
      }
}

// ---------------------------------------------------------------------------------------
// Harmonic stability of the rest lattice (point 1: which lattice to calibrate)
// ---------------------------------------------------------------------------------------

const double kPhononSupports[] = {2.0, 2.6, 3.0};

// Grids small enough for a unit test; even, so that the zone-boundary points are included.
int test_grid(int dim) {
  return dim == 2 ? 48 : 16;
}

TEST(HybridPhonons, SquareAndSimpleCubicRestLatticesAreUnstable) {
  // The diagnosis of the square block that does not stay at rest: zero virial, K > 0, yet
  // negative phonon branches. The minimum sits at the zone boundary (2D: k = (0, pi/s), rows
  // sliding against each other towards the hexagonal packing) and is about -5 % (2D) and
  // -10 % (3D) of the largest eigenvalue; long waves are unstable too (negative shear modulus).
  for (int dim = 2; dim <= 3; ++dim)
    for (double S : kPhononSupports) {
      const Calibration c = calibrate(dim, S, 0.6, 1.25, 1.0, 0.01, Lattice::Cubic);
      const PhononScan p = phonon_scan(dim, Lattice::Cubic, c, test_grid(dim));
      EXPECT_LT(p.min_eigenvalue, -(dim == 2 ? 0.04 : 0.08) * p.max_eigenvalue)
          << "D = " << dim << " S = " << S;
      EXPECT_LT(p.min_over_k2, 0.0);
      EXPECT_LT(min_phonon_eigenvalue(dim, Lattice::Cubic, c), 0.0);
    }
}

TEST(HybridPhonons, ClosePackedRestLatticesAreStable) {
  // Hexagonal (2D) and FCC (3D): every eigenvalue >= 0 over the zone (0 only at k = 0, the
  // acoustic modes; tolerance 1e-12 of the largest eigenvalue for rounding), and the long-wave
  // branch is stiff: lowest eigenvalue / |k|^2 bounded away from 0.
  for (int dim = 1; dim <= 3; ++dim)
    for (double S : kPhononSupports) {
      const Calibration c = calibrate(dim, S, 0.6, 1.25, 1.0, 0.01, Lattice::ClosePacked);
      const PhononScan p = phonon_scan(dim, Lattice::ClosePacked, c, test_grid(dim));
      EXPECT_GE(p.min_eigenvalue, -1e-12 * p.max_eigenvalue) << "D = " << dim << " S = " << S;
      EXPECT_GT(p.min_over_k2, 5.0) << "D = " << dim << " S = " << S;
      EXPECT_GT(p.max_eigenvalue, 0.0);
    }
}

TEST(HybridPhonons, ZoneBoundaryEigenvalueMatchesFrozenPhononEnergy) {
  // Independent of the dynamical matrix: displace the rows of the square lattice alternately,
  // u_j = eps e (-1)^(n_y), and sum the pair energies U directly. Per particle
  //   E(eps) - E(0) = (1/2) eps^2 e . D(k) e,   k = (0, pi / s),
  // and the scan's minimum is the lower of the two polarisations at that k.
  const Calibration c = calibrate(2, 2.6, 0.6, 1.25, 1.0, 0.01, Lattice::Cubic);
  const PhononScan p = phonon_scan(2, Lattice::Cubic, c, 48);
  EXPECT_NEAR(std::abs(p.k_at_min[0]) + std::abs(p.k_at_min[1]), kPi / c.s, 1e-12 / c.s);
  auto energy = [&](const Eigen::Vector3d& u) {  // per particle, particle 0 in an even row
    double e = 0;
    for (const Eigen::Vector3d& n : test_sites(2, Lattice::Cubic, c.h / c.s + 1)) {
      const int row =
          static_cast<int>(std::lround(std::abs(std::abs(p.k_at_min[0]) > 0 ? n[0] : n[1])));
      const Eigen::Vector3d du = (row % 2 ? -2.0 : 0.0) * u;
      e += 0.5 * pair_energy((c.s * n + du).norm(), c.shape);
    }
    return e;
  };
  const double E0 = energy(Eigen::Vector3d::Zero());
  const double eps = 1e-4 * c.s;
  double lowest = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& e : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0)})
    lowest = std::min(lowest, 2 * (energy(eps * e) - E0) / (eps * eps));
  EXPECT_NEAR(lowest, p.min_eigenvalue, 1e-4 * std::abs(p.min_eigenvalue));
  EXPECT_LT(lowest, 0.0);  // the frozen shear lowers the energy: unstable
}

TEST(HybridPhonons, RefusesALatticeTheCalibrationDidNotMakeStressFree) {
  const Calibration c = calibrate(2, 2.6, 0.6, 1.25, 1.0, 0.01, Lattice::ClosePacked);
  EXPECT_THROW(phonon_scan(2, Lattice::Cubic, c), std::invalid_argument);
  EXPECT_THROW(min_phonon_eigenvalue(2, Lattice::ClosePacked, Calibration{}),
               std::invalid_argument);
}

// A periodic 16 x 16 patch of the calibrated 2D rest lattice (support 2.6 dx, Fig. 1), unit
// masses, each coordinate displaced by a uniform random amount in [-1e-3 s, 1e-3 s], integrated
// with symplectic Euler (kick, drift; the solver's scheme) with the pair force and minimum-image
// distances. Returns E_pot(t) - E_rest sampled every 10 steps, and the initial excess.
struct PatchRun {
  double initial_excess = 0;       ///< E_pot(0) - E_rest > 0
  double rest_energy = 0;          ///< E_rest < 0
  double lowest = 0, highest = 0;  ///< min and max of E_pot(t) - E_rest over the run
  int steps = 0;
};

// Stops early once E_pot - E_rest < -stop_fraction |E_rest|.
PatchRun run_periodic_patch(Lattice lattice, int max_steps, double stop_fraction) {
  using V2 = Eigen::Vector2d;
  const Calibration c = calibrate(2, 2.6, 0.6, 1.25, 1.0, 0.01, lattice);
  const PhononScan ps = phonon_scan(2, lattice, c, 32);
  const int n = 16;
  const double s = c.s;
  const bool hex = lattice == Lattice::ClosePacked;
  const double row = hex ? 0.5 * std::sqrt(3.0) * s : s;
  const V2 box(n * s, n * row);
  std::vector<V2> x;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) x.emplace_back((i + (hex ? 0.5 * (j % 2) : 0.0)) * s, j * row);
  const int N = static_cast<int>(x.size());
  auto image = [&](V2 d) {
    for (int k = 0; k < 2; ++k) d[k] -= box[k] * std::round(d[k] / box[k]);
    return d;
  };
  auto energy = [&] {
    double e = 0;
    for (int i = 0; i < N; ++i)
      for (int j = i + 1; j < N; ++j) e += pair_energy(image(x[j] - x[i]).norm(), c.shape);
    return e;
  };
  PatchRun out;
  out.rest_energy = energy();
  std::mt19937 gen(20240611);
  for (V2& p : x)
    for (int k = 0; k < 2; ++k) p[k] += 1e-3 * s * (2.0 * (gen() / 4294967296.0) - 1.0);
  out.initial_excess = energy() - out.rest_energy;
  out.lowest = out.highest = out.initial_excess;
  std::vector<V2> v(N, V2::Zero()), a(N);
  const double dt = 0.1 / std::sqrt(ps.max_eigenvalue);  // omega_max dt = 0.1
  for (out.steps = 0; out.steps < max_steps;) {
    for (V2& ai : a) ai.setZero();
    for (int i = 0; i < N; ++i)
      for (int j = i + 1; j < N; ++j) {
        const V2 d = image(x[j] - x[i]);
        const double R = d.norm();
        if (R >= c.h) continue;
        const V2 F = force(R, c.shape) * d / R;  // on j; -F on i
        a[i] -= F;
        a[j] += F;
      }
    for (int i = 0; i < N; ++i) {
      v[i] += dt * a[i];
      x[i] += dt * v[i];
    }
    if (++out.steps % 10 == 0) {
      const double e = energy() - out.rest_energy;
      out.lowest = std::min(out.lowest, e);
      out.highest = std::max(out.highest, e);
      if (out.lowest < -stop_fraction * std::abs(out.rest_energy)) break;
    }
  }
  return out;
}

TEST(HybridDynamics, PeriodicHexagonalPatchStaysAtRestSquarePatchReleasesEnergy) {
  // Hexagonal: the perturbation only oscillates; E_pot stays within [0, initial excess] up to
  // the integrator's O(dt) energy error (measured: 0.12 .. 0.66 of the excess over 600 steps).
  const PatchRun hex = run_periodic_patch(Lattice::ClosePacked, 600, kInfinity);
  ASSERT_GT(hex.initial_excess, 0.0);
  EXPECT_EQ(hex.steps, 600);
  EXPECT_GE(hex.lowest, -0.05 * hex.initial_excess);
  EXPECT_LE(hex.highest, 1.1 * hex.initial_excess);
  // Square: the unstable modes grow from the same 1e-3 s noise and release pair energy, more
  // than 1 % of |E_rest| (about 1e3 times the initial excess) within 600 steps (measured: 4-5 %
  // by step 400; the solver's block released 4.4 %).
  const PatchRun sq = run_periodic_patch(Lattice::Cubic, 600, 0.01);
  ASSERT_GT(sq.initial_excess, 0.0);
  EXPECT_LT(sq.lowest, -0.01 * std::abs(sq.rest_energy)) << "after " << sq.steps << " steps";
  EXPECT_LT(sq.lowest, -100 * sq.initial_excess);
}

// ---------------------------------------------------------------------------------------
// Algorithm 1: clamp and heat (points 4, 5, 6)
// ---------------------------------------------------------------------------------------

Calibration fig1_3d() {
  return calibrate(3, 3.0, 0.6, 1.25, 1.0, 0.01);
}

TEST(HybridClamp, PairCloserThanXiEndsExactlyAtXi) {
  const Calibration c = fig1_3d();
  for (double R : {0.55, 0.6, 0.65, c.xi * (1 - 1e-9)})
    for (auto [mi, mj] : {std::pair{1.0, 1.0}, {1.0, 3.0}, {0.2, 0.05}}) {
      const ClampResult r = clamp_pair(R, mi, mj, c.xi, c.shape);
      ASSERT_TRUE(r.clamped);
      EXPECT_FALSE(r.core_overlap);
      EXPECT_NEAR(R + r.correction_j - r.correction_i, c.xi, 1e-15 * c.xi);
      EXPECT_LE(r.correction_i, 0.0);  // i moves away from j
      EXPECT_GE(r.correction_j, 0.0);
    }
}

TEST(HybridClamp, CorrectionKeepsCentreOfMass) {
  const Calibration c = fig1_3d();
  for (auto [mi, mj] : {std::pair{1.0, 1.0}, {1.0, 3.0}, {0.2, 0.05}, {7.0, 1e-3}}) {
    const ClampResult r = clamp_pair(0.6, mi, mj, c.xi, c.shape);
    EXPECT_NEAR(mi * r.correction_i + mj * r.correction_j, 0.0, 1e-16 * (mi + mj) * (c.xi - 0.6));
    // the lighter particle moves more
    EXPECT_NEAR(std::abs(r.correction_i) / std::abs(r.correction_j), mj / mi, 1e-12 * mj / mi);
  }
}

TEST(HybridClamp, HeatIsThePairEnergyTheJumpRemoves) {
  const Calibration c = fig1_3d();
  for (double R : {0.56, 0.6, 0.67}) {
    const ClampResult r = clamp_pair(R, 1.0, 2.0, c.xi, c.shape);
    const double removed = pair_energy(R, c.shape) - pair_energy(c.xi, c.shape);
    EXPECT_DOUBLE_EQ(r.heat, removed);
    // The integral of a decreasing force lies between its end-point rectangles.
    EXPECT_GT(r.heat, c.force_at_xi * (c.xi - R));
    EXPECT_LT(r.heat, force(R, c.shape) * (c.xi - R));
    // Budget of the isolated pair: potential energy lost == heat gained.
    EXPECT_NEAR(pair_energy(R, c.shape), pair_energy(c.xi, c.shape) + r.heat,
                1e-14 * std::abs(pair_energy(R, c.shape)));
    EXPECT_DOUBLE_EQ(r.pair_force, c.force_at_xi);
  }
}

TEST(HybridClamp, Paper15HeatAsPrintedDoesNotCloseTheBudget) {
  const Calibration c = fig1_3d();
  const double R = 0.6;
  const ClampResult r = clamp_pair(R, 1.0, 1.0, c.xi, c.shape, HeatModel::Paper15);
  EXPECT_DOUBLE_EQ(r.heat, (force(R, c.shape) - c.force_at_xi) * R);
  const double removed = pair_energy(R, c.shape) - pair_energy(c.xi, c.shape);
  EXPECT_GT(std::abs(r.heat - removed), 0.1 * removed);
}

TEST(HybridClamp, NoClampAtOrBeyondXi) {
  const Calibration c = fig1_3d();
  for (double R : {c.xi, c.xi * 1.001, c.s, 0.5 * (c.s + c.h), c.h, 2 * c.h}) {
    const ClampResult r = clamp_pair(R, 1.0, 2.0, c.xi, c.shape);
    EXPECT_FALSE(r.clamped) << "R = " << R;
    EXPECT_EQ(r.correction_i, 0.0);
    EXPECT_EQ(r.correction_j, 0.0);
    EXPECT_EQ(r.heat, 0.0);
    EXPECT_EQ(r.pair_force, force(R, c.shape));
  }
}

TEST(HybridClamp, CoreOverlapIsFlagged) {
  const Calibration c = fig1_3d();
  const ClampResult r = clamp_pair(0.5, 1.0, 1.0, c.xi, c.shape);
  EXPECT_TRUE(r.clamped);
  EXPECT_TRUE(r.core_overlap);
  EXPECT_TRUE(std::isinf(r.heat));
  EXPECT_NEAR(0.5 + r.correction_j - r.correction_i, c.xi, 1e-15);
  EXPECT_THROW(clamp_pair(0.6, 1.0, 1.0, 0.5, c.shape), std::invalid_argument);  // xi in core
  EXPECT_THROW(clamp_pair(0.6, 0.0, 1.0, c.xi, c.shape), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------
// Damped viscosity factor (21) and Newmark displacement (19) (point 7)
// ---------------------------------------------------------------------------------------

TEST(HybridViscosity, ChiTendsToOneAsVelocityDifferenceVanishes) {
  EXPECT_EQ(chi(0.0, 0.18, 1000, 1000, 0.05), 1.0);
  EXPECT_NEAR(chi(1e-12, 0.18, 1000, 1000, 0.05), 1.0, 1e-12);
  // First order: 1 - chi ~ 2 dv / (cbrt(h) sqrt(rho_i rho_j) R). At Sod-like SI values
  // (rho ~ 1, h ~ 0.01, R ~ 0.002) the denominator is ~1.5e-4: chi is far from 1 already at
  // dv ~ 1e-4 (docs/method.md, point 8: the exponent is not dimensionless).
  const double den = std::cbrt(0.01) * std::sqrt(1 * 0.125) * 0.002;
  for (double dv : {1e-6, 1e-8, 1e-10}) {
    const double gap = 1 - chi(dv, 0.01, 1, 0.125, 0.002);
    EXPECT_NEAR(gap, 2 * dv / den, 1e-2 * 2 * dv / den) << "dv = " << dv;
  }
}

TEST(HybridViscosity, ChiDecreasesWithVelocityDifference) {
  double previous = chi(0.0, 0.18, 1000, 990, 0.06);
  for (double dv = 0.01; dv < 100; dv *= 1.5) {
    const double now = chi(dv, 0.18, 1000, 990, 0.06);
    EXPECT_LT(now, previous) << "dv = " << dv;
    EXPECT_GT(now, 0.0);
    previous = now;
  }
  EXPECT_EQ(chi(-2.0, 0.18, 1000, 990, 0.06), chi(2.0, 0.18, 1000, 990, 0.06));  // |dv|
}

TEST(HybridViscosity, ChiIsEq21AsPrinted) {
  const double dv = 0.7, h = 0.18, ri = 1000, rj = 1010, R = 0.05;
  EXPECT_DOUBLE_EQ(chi(dv, h, ri, rj, R),
                   std::exp(-2 * dv / (std::cbrt(h) * std::sqrt(ri * rj) * R)));
}

TEST(HybridNewmark, BetaZeroIsTheTaylorStep) {
  const double v = 0.3, an = -9.81, anp1 = 4.0, dt = 1e-3;
  EXPECT_DOUBLE_EQ(newmark_displacement(v, an, anp1, dt, 0.0), v * dt + 0.5 * an * dt * dt);
  const Eigen::Vector3d V(0.3, -1, 2), A(1, -9.81, 0.5), B(5, 6, 7);
  const Eigen::Vector3d dr = newmark_displacement(V, A, B, dt, 0.0);
  EXPECT_NEAR((dr - (V * dt + 0.5 * A * dt * dt)).norm(), 0.0, 1e-18);
}

TEST(HybridNewmark, ConstantAccelerationIsExactForAnyBeta) {
  const Eigen::Vector2d v(0.3, -1.0), a(2.0, -9.81);
  const double dt = 2e-3;
  const Eigen::Vector2d exact = v * dt + 0.5 * a * dt * dt;
  for (double beta1 : {0.0, 0.5, 1.0, 1.5, 3.0}) {
    const Eigen::Vector2d dr = newmark_displacement(v, a, a, dt, beta1);
    EXPECT_NEAR((dr - exact).norm(), 0.0, 1e-16) << "beta1 = " << beta1;
  }
}

TEST(HybridNewmark, BetaOneIsExactForLinearAcceleration) {
  // a(t) = a0 + j t: r(dt) - r(0) = v dt + a0 dt^2/2 + j dt^3/6. Newmark gives
  // a0 dt^2/2 + beta1 j dt^3/6: the Taylor truncation (17)-(18) is beta1 = 1.
  const double v = 0.1, a0 = 1.0, j = 50.0, dt = 0.01;
  const double exact = v * dt + a0 * dt * dt / 2 + j * dt * dt * dt / 6;
  EXPECT_NEAR(newmark_displacement(v, a0, a0 + j * dt, dt, 1.0), exact, 1e-17);
  EXPECT_GT(std::abs(newmark_displacement(v, a0, a0 + j * dt, dt, 1.5) - exact), 1e-6);
}

TEST(HybridNewmark, BetaOneAndAHalfIsAverageAcceleration) {
  const double v = 0.1, an = 1.0, anp1 = 3.0, dt = 0.01;
  EXPECT_NEAR(newmark_displacement(v, an, anp1, dt, 1.5), v * dt + dt * dt * (an + anp1) / 4,
              1e-18);
}

}  // namespace
}  // namespace hybridsph::hybrid
