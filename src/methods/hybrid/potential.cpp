// The hybrid pressure potential: eqs. (10)-(15), (19), (21) of the paper, and the calibration
// of its units. Derivations are in docs/method.md; comments here say why, not what.
#include "methods/hybrid/potential.hpp"

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace hybridsph::hybrid {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = std::numbers::pi;

// The constants of (10)-(11): V = A [2/(R-a)^2 - B/(R-b) + C].
double amplitude(const PotentialShape& s) {
  return 5.25 / (6.0 * kPi * s.h);
}  // A
double core(const PotentialShape& s) {
  return 0.9 * s.eps;
}  // a
double well_pole(const PotentialShape& s) {
  return 0.85 * s.eps;
}  // b
double well_strength(const PotentialShape& s) {
  return 3.5 * kPi * kPi / s.zeta;
}  // B
double level(const PotentialShape& s) {
  return 3.0 * kPi * kPi * s.alpha;
}  // C

// g(R) = -V'(R) / A: positive (repulsive) inside the minimum.
double bracket(double R, const PotentialShape& s) {
  const double x = R - core(s);
  const double y = R - well_pole(s);
  return 4.0 / (x * x * x) - well_strength(s) / (y * y);
}

double bracket_dR(double R, const PotentialShape& s) {
  const double x = R - core(s);
  const double y = R - well_pole(s);
  return -12.0 / (x * x * x * x) + 2.0 * well_strength(s) / (y * y * y);
}

// dF/dR from the formula valid inside the support, also used as the one-sided (R -> h-)
// derivative at R = h, where a lattice shell enters the cut-off under compression.
double force_dR_inside(double R, const PotentialShape& s) {
  return amplitude(s) * (bracket_dR(R, s) * (s.h - R) - bracket(R, s));
}

// log(1 + y) - y without the cancellation of log1p(y) - y for small y.
double log1p_minus_x(double y) {
  if (std::abs(y) < 1e-3) {
    const double y2 = y * y;
    return y2 * (-0.5 + y * (1.0 / 3.0 + y * (-0.25 + y * (0.2 - y / 6.0))));
  }
  return std::log1p(y) - y;
}

[[noreturn]] void refuse(const std::string& parameter, const std::string& why) {
  throw std::invalid_argument(parameter + ": " + why);
}

std::string str(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

void check_dim(int dim);

// Sites of `lattice` (nearest distance 1) with 0 < |r| <= radius, each with its squared norm,
// which is an integer for all three lattices: n^2 (Cubic), i^2 + i j + j^2 (hexagonal, with
// r = i a1 + j a2), (n1^2 + n2^2 + n3^2) / 2 for n1 + n2 + n3 even (FCC, r = n / sqrt(2)).
struct Site {
  int m2;
  std::array<double, 3> r;
};

std::vector<Site> sites_within(int dim, Lattice lattice, double radius, bool with_boundary) {
  check_dim(dim);
  const double r2 = radius * radius;
  const double edge = with_boundary ? r2 * (1 + 1e-12) : r2 * (1 - 1e-12);
  std::vector<Site> out;
  auto keep = [&](int m2, double x, double y, double z) {
    if (m2 > 0 && m2 < edge) out.push_back({m2, {x, y, z}});
  };
  if (dim == 1 || lattice == Lattice::Cubic) {
    const int N = static_cast<int>(std::floor(radius)) + 1;
    const int ny = dim >= 2 ? N : 0;
    const int nz = dim >= 3 ? N : 0;
    for (int i = -N; i <= N; ++i)
      for (int j = -ny; j <= ny; ++j)
        for (int k = -nz; k <= nz; ++k) keep(i * i + j * j + k * k, i, j, k);
  } else if (dim == 2) {
    // |i a1 + j a2|^2 = i^2 + i j + j^2 >= (3/4) max(|i|, |j|)^2
    const int N = static_cast<int>(std::floor(radius * 2.0 / std::sqrt(3.0))) + 2;
    for (int i = -N; i <= N; ++i)
      for (int j = -N; j <= N; ++j)
        keep(i * i + i * j + j * j, i + 0.5 * j, 0.5 * std::sqrt(3.0) * j, 0.0);
  } else {
    const int N = static_cast<int>(std::floor(radius * std::sqrt(2.0))) + 1;
    const double c = 1.0 / std::sqrt(2.0);
    for (int i = -N; i <= N; ++i)
      for (int j = -N; j <= N; ++j)
        for (int k = -N; k <= N; ++k)
          if (((i + j + k) % 2) == 0) keep((i * i + j * j + k * k) / 2, c * i, c * j, c * k);
  }
  return out;
}

// Lattice shells: squared norm (nearest distance 1) -> number of sites, 0 < |r| <= radius.
std::map<int, int> lattice_shells(int dim, Lattice lattice, double radius, bool with_boundary) {
  std::map<int, int> shells;
  for (const Site& site : sites_within(dim, lattice, radius, with_boundary)) ++shells[site.m2];
  return shells;
}

void check_dim(int dim) {
  if (dim < 1 || dim > 3) refuse("dim", "must be 1, 2 or 3, got " + std::to_string(dim));
}

// The lattice problem of calibrate(): nearest distance s, cut-off h = S s.
struct ScaledLattice {
  int dim;
  double S;  // h / s: support_over_dx / nearest_over_dx
  double eps, zeta, alpha;
  std::map<int, int> inside;  // shells with |n| < S: the only ones that feel a force

  PotentialShape shape(double s) const { return {S * s, eps, zeta, alpha}; }

  // Phi(s) = sum_j force(|r_j|) |r_j|: 2 D s^D times the virial pressure.
  double phi(double s) const {
    const PotentialShape sh = shape(s);
    double sum = 0;
    for (const auto& [m2, count] : inside) {
      const double R = std::sqrt(static_cast<double>(m2)) * s;
      sum += count * force(R, sh) * R;
    }
    return sum;
  }

  // dPhi/ds with R = m s and h = S s moving together.
  double phi_ds(double s) const {
    const PotentialShape sh = shape(s);
    double sum = 0;
    for (const auto& [m2, count] : inside) {
      const double m = std::sqrt(static_cast<double>(m2));
      const double R = m * s;
      sum += count * (force(R, sh) * m + (force_dR(R, sh) * m + force_dh(R, sh) * S) * R);
    }
    return sum;
  }
};

// -V dP/dV = -(s/D) dP/ds for P = q^D Phi / (2 D s^D), the volume per particle being
// (s / q)^D with q = nearest_over_dx.
double modulus_from_phi(int dim, double q, double s, double phi, double phi_ds) {
  const double D = dim;
  const double dP_ds = phi_ds / (2 * D * std::pow(s, D)) - phi / (2 * std::pow(s, D + 1));
  return -std::pow(q, D) * (s / D) * dP_ds;
}

// Bisection to adjacent doubles on [lo, hi] with phi(lo) > 0 > phi(hi).
template <class F>
double bisect(F&& phi, double lo, double hi) {
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    (phi(mid) > 0 ? lo : hi) = mid;
  }
  return std::abs(phi(lo)) < std::abs(phi(hi)) ? lo : hi;
}

}  // namespace

void validate(const PotentialShape& shape) {
  if (!(shape.h > 0) || !std::isfinite(shape.h))
    refuse("h", "must be positive, got " + str(shape.h));
  if (!(shape.eps > 0) || !std::isfinite(shape.eps))
    refuse("eps", "must be positive, got " + str(shape.eps));
  if (!(shape.zeta > 0) || !std::isfinite(shape.zeta))
    refuse("zeta", "must be positive, got " + str(shape.zeta));
  if (!std::isfinite(shape.alpha)) refuse("alpha", "must be finite");
}

double potential(double R, const PotentialShape& s) {
  if (R <= core(s)) return kInf;
  if (R >= s.h) return 0.0;
  const double x = R - core(s);
  return amplitude(s) * (2.0 / (x * x) - well_strength(s) / (R - well_pole(s)) + level(s));
}

double bracket_force(double R, const PotentialShape& s) {
  if (R <= core(s)) return kInf;
  return amplitude(s) * bracket(R, s);
}

double force(double R, const PotentialShape& s) {
  if (R <= core(s)) return kInf;
  if (R >= s.h) return 0.0;
  return amplitude(s) * bracket(R, s) * (s.h - R);
}

double force_dR(double R, const PotentialShape& s) {
  if (R <= core(s)) return -kInf;
  if (R >= s.h) return 0.0;
  return force_dR_inside(R, s);
}

double force_dh(double R, const PotentialShape& s) {
  if (R <= core(s)) return kInf;
  if (R >= s.h) return 0.0;
  // F = A(h) g(R) (h - R) with A ~ 1/h: dF/dh = A g (1 - (h - R)/h) = A g R / h.
  return amplitude(s) * bracket(R, s) * R / s.h;
}

double pair_energy(double R, const PotentialShape& s) {
  if (R <= core(s)) return kInf;
  if (R >= s.h) return 0.0;
  // integral_R^h A [4 (h-r)/(r-a)^3 - B (h-r)/(r-b)^2] dr, written without cancellation:
  //   A [ 2 (h-R)^2 / ((h-a)(R-a)^2) + B (log(1+y) - y) ],  y = (h-R)/(R-b).
  const double a = core(s);
  const double x = R - a;
  const double gap = s.h - R;
  const double y = gap / (R - well_pole(s));
  return amplitude(s) *
         (2.0 * gap * gap / ((s.h - a) * x * x) + well_strength(s) * log1p_minus_x(y));
}

double zero_force_distance(const PotentialShape& s) {
  validate(s);
  const double a = core(s);
  const double b = well_pole(s);
  const double B = well_strength(s);
  // Root of q(R) = 4 (R-b)^2 - B (R-a)^3, the bracket times (R-a)^3 (R-b)^2; q(a) > 0 and q
  // has exactly one root above a (q is concave then convex there and decreasing at a).
  auto q = [&](double R) { return 4.0 * (R - b) * (R - b) - B * (R - a) * (R - a) * (R - a); };
  double hi = a + 1.0;
  while (q(hi) > 0) hi = a + 2.0 * (hi - a);
  return bisect(q, a, hi);
}

double nearest_over_dx(int dim, Lattice lattice) {
  check_dim(dim);
  if (lattice == Lattice::Cubic || dim == 1) return 1.0;
  if (dim == 2) return std::sqrt(2.0 / std::sqrt(3.0));  // hexagonal cell sqrt(3)/2 a^2 = dx^2
  return std::pow(2.0, 1.0 / 6.0);                       // FCC: a = 4^(1/3) dx / sqrt(2)
}

std::array<std::array<double, 3>, 3> primitive_vectors(int dim, Lattice lattice) {
  check_dim(dim);
  std::array<std::array<double, 3>, 3> a{};
  if (lattice == Lattice::Cubic || dim == 1) {
    for (int i = 0; i < dim; ++i) a[i][i] = 1.0;
  } else if (dim == 2) {
    a[0] = {1.0, 0.0, 0.0};
    a[1] = {0.5, 0.5 * std::sqrt(3.0), 0.0};
  } else {
    const double c = 1.0 / std::sqrt(2.0);
    a[0] = {0.0, c, c};
    a[1] = {c, 0.0, c};
    a[2] = {c, c, 0.0};
  }
  return a;
}

std::vector<std::array<double, 3>> lattice_sites(int dim, Lattice lattice, double radius,
                                                 bool with_boundary) {
  std::vector<std::array<double, 3>> out;
  for (const Site& site : sites_within(dim, lattice, radius, with_boundary)) out.push_back(site.r);
  return out;
}

double virial_pressure(int dim, Lattice lattice, double nearest, const PotentialShape& shape) {
  check_dim(dim);
  if (!(nearest > 0)) refuse("spacing", "must be positive, got " + str(nearest));
  double sum = 0;
  for (const auto& [m2, count] : lattice_shells(dim, lattice, shape.h / nearest, false)) {
    const double R = std::sqrt(static_cast<double>(m2)) * nearest;
    sum += count * force(R, shape) * R;
  }
  const double volume = std::pow(nearest / nearest_over_dx(dim, lattice), dim);
  return sum / (2.0 * dim * volume);
}

double virial_pressure(int dim, double spacing, const PotentialShape& shape) {
  return virial_pressure(dim, Lattice::Cubic, spacing, shape);
}

Calibration calibrate(int dim, double support_over_dx, double eps, double zeta, double alpha,
                      double eta, Lattice lattice) {
  check_dim(dim);
  if (!(support_over_dx > 1.0) || !std::isfinite(support_over_dx))
    refuse("support_over_dx",
           "must exceed 1 (no lattice neighbour inside the support, so no zero-virial "
           "spacing), got " +
               str(support_over_dx));
  if (!(eta > 0.0 && eta < 1.0)) refuse("eta", "must lie in (0, 1), got " + str(eta));
  const PotentialShape probe{1.0, eps, zeta, alpha};
  validate(probe);

  const double q = nearest_over_dx(dim, lattice);
  const double S = support_over_dx / q;  // h / s
  if (!(S > 1.0))
    refuse("support_over_dx", "must exceed the nearest-neighbour distance " + str(q) +
                                  " dx of the lattice, got " + str(support_over_dx));
  ScaledLattice lat{dim, S, eps, zeta, alpha, lattice_shells(dim, lattice, S, false)};
  auto phi = [&](double s) { return lat.phi(s); };

  // For s > R0 every neighbour is cohesive (phi < 0); as s -> 0.9 eps the nearest neighbours
  // hit the core (phi -> +inf). Scan between for sign changes: exactly one is expected.
  const double a = core(probe);
  const double R0 = zero_force_distance(probe);
  const double lo = a * (1.0 + 1e-10);
  const double hi = R0 + 0.5 * (R0 - a);
  const int n_scan = 2000;
  int changes = 0;
  double bracket_lo = lo, bracket_hi = hi;
  double prev_s = lo, prev_phi = phi(lo);
  for (int k = 1; k <= n_scan; ++k) {
    const double sk = lo + (hi - lo) * k / n_scan;
    const double pk = phi(sk);
    if ((prev_phi > 0) != (pk > 0)) {
      ++changes;
      bracket_lo = prev_s;
      bracket_hi = sk;
    }
    prev_s = sk;
    prev_phi = pk;
  }
  if (changes == 0)
    refuse("eps", "no zero-virial lattice spacing for eps = " + str(eps) + ", zeta = " + str(zeta) +
                      ", support_over_dx = " + str(support_over_dx));
  if (changes > 1 || !(phi(bracket_lo) > 0))
    refuse("zeta", "the zero-virial lattice spacing is not unique for eps = " + str(eps) +
                       ", zeta = " + str(zeta) + ", support_over_dx = " + str(support_over_dx));

  Calibration cal;
  cal.lattice = lattice;
  cal.nearest_over_dx = q;
  cal.s = bisect(phi, bracket_lo, bracket_hi);
  cal.length_unit_over_dx = q / cal.s;
  cal.h = S * cal.s;
  cal.shape = lat.shape(cal.s);
  cal.zero_force_distance = R0;
  cal.bulk_modulus = modulus_from_phi(dim, q, cal.s, lat.phi(cal.s), lat.phi_ds(cal.s));
  if (!(cal.bulk_modulus > 0))
    refuse("zeta",
           "the zero-virial lattice is unstable (bulk modulus " + str(cal.bulk_modulus) + " <= 0)");

  // Held-fixed cut-off, compression side: shells exactly at h enter the sum.
  double phi_fixed = 0;
  for (const auto& [m2, count] : lattice_shells(dim, lattice, S, true)) {
    const double m = std::sqrt(static_cast<double>(m2));
    const double R = m * cal.s;
    phi_fixed += count * m * (force(R, cal.shape) + R * force_dR_inside(R, cal.shape));
  }
  cal.bulk_modulus_fixed_support = modulus_from_phi(dim, q, cal.s, lat.phi(cal.s), phi_fixed);

  for (const auto& [m2, count] : lat.inside) cal.neighbours += count;

  // A pair compressed by the volume fraction eta sits at s (1 - eta)^(1/D) (point 4).
  cal.xi = cal.s * std::pow(1.0 - eta, 1.0 / dim);
  if (!(cal.xi > a))
    refuse("eta", "the clamp distance xi = " + str(cal.xi) +
                      " lies inside the hard core 0.9 eps = " + str(a) +
                      " (potential units); lower eta or eps");
  cal.force_at_xi = force(cal.xi, cal.shape);
  return cal;
}

Calibration calibrate(int dim, double support_over_dx, double eps, double zeta, double alpha,
                      double eta) {
  return calibrate(dim, support_over_dx, eps, zeta, alpha, eta, kDefaultLattice);
}

PhononScan phonon_scan(int dim, Lattice lattice, const Calibration& cal, int grid) {
  check_dim(dim);
  if (!(cal.s > 0 && cal.bulk_modulus > 0)) refuse("calibration", "is not initialised");
  if (lattice != cal.lattice)
    refuse("lattice", "differs from the lattice the calibration made stress free");
  if (grid <= 0) grid = dim == 2 ? 128 : 40;
  if (grid > 4096) refuse("grid", "must not exceed 4096, got " + std::to_string(grid));

  // Per neighbour: position and the 3x3 force-constant block k_r e e^T + k_t (I - e e^T).
  struct Bond {
    Eigen::Vector3d r;
    Eigen::Matrix3d phi;
  };
  std::vector<Bond> bonds;
  for (const Site& site : sites_within(dim, lattice, cal.h / cal.s, false)) {
    const Eigen::Vector3d r = cal.s * Eigen::Vector3d(site.r[0], site.r[1], site.r[2]);
    const double R = r.norm();
    const Eigen::Vector3d e = r / R;
    const double k_r = -force_dR(R, cal.shape);
    const double k_t = -force(R, cal.shape) / R;
    bonds.push_back(
        {r, k_r * e * e.transpose() + k_t * (Eigen::Matrix3d::Identity() - e * e.transpose())});
  }

  // Reciprocal basis of the scaled primitive vectors: a_i . b_j = 2 pi delta_ij. The unused
  // rows are unit vectors, so that the 3x3 inverse exists in every dimension.
  const auto prim = primitive_vectors(dim, lattice);
  Eigen::Matrix3d A = Eigen::Matrix3d::Identity();
  for (int i = 0; i < dim; ++i)
    for (int c = 0; c < 3; ++c) A(i, c) = cal.s * prim[i][c];
  const Eigen::Matrix3d B = 2 * kPi * A.inverse().transpose();  // rows b_i

  // Eigenvalues (lowest, highest) of the leading dim x dim block. Closed forms: absolute
  // error ~ 1e-16 |M|, far below the tolerance on "non-negative" (1e-12 of the largest).
  auto eigenvalues = [dim](const Eigen::Matrix3d& M) -> std::array<double, 2> {
    if (dim == 1) return {M(0, 0), M(0, 0)};
    if (dim == 2) {
      const double mean = 0.5 * (M(0, 0) + M(1, 1));
      const double radius = std::hypot(0.5 * (M(0, 0) - M(1, 1)), M(0, 1));
      return {mean - radius, mean + radius};
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
    solver.computeDirect(M, Eigen::EigenvaluesOnly);
    return {solver.eigenvalues()[0], solver.eigenvalues()[2]};
  };

  PhononScan out;
  out.grid = grid;
  out.min_eigenvalue = kInf;
  out.max_eigenvalue = -kInf;
  out.min_over_k2 = kInf;
  const int n1 = grid, n2 = dim >= 2 ? grid : 1, n3 = dim >= 3 ? grid : 1;
  for (int i = 0; i < n1; ++i)
    for (int j = 0; j < n2; ++j)
      for (int l = 0; l < n3; ++l) {
        const int m[3] = {i, j, l};
        Eigen::Vector3d k = Eigen::Vector3d::Zero();
        for (int d = 0; d < dim; ++d)
          k += (static_cast<double>(m[d]) / grid) * B.row(d).transpose();
        Eigen::Matrix3d Dk = Eigen::Matrix3d::Zero();
        for (const Bond& b : bonds) Dk += (1.0 - std::cos(k.dot(b.r))) * b.phi;
        const auto [lowest, highest] = eigenvalues(Dk);
        if (lowest < out.min_eigenvalue) {
          out.min_eigenvalue = lowest;
          out.k_at_min = {k[0], k[1], k[2]};
        }
        out.max_eigenvalue = std::max(out.max_eigenvalue, highest);
        // Long waves: |k| of the image of the grid point nearest the zone centre in index
        // space (exact near k = 0, where lowest / |k|^2 tends to the softest sound speed^2).
        if (i || j || l) {
          Eigen::Vector3d k_near = Eigen::Vector3d::Zero();
          for (int d = 0; d < dim; ++d) {
            const int md = m[d] > grid / 2 ? m[d] - grid : m[d];
            k_near += (static_cast<double>(md) / grid) * B.row(d).transpose();
          }
          out.min_over_k2 = std::min(out.min_over_k2, lowest / k_near.squaredNorm());
        }
      }
  return out;
}

double min_phonon_eigenvalue(int dim, Lattice lattice, const Calibration& cal) {
  return phonon_scan(dim, lattice, cal).min_eigenvalue;
}

PhysicalScale physical_scale(const Calibration& cal, int dim, double dx, double rho0, double c0) {
  check_dim(dim);
  if (!(dx > 0)) refuse("dx", "must be positive, got " + str(dx));
  if (!(rho0 > 0)) refuse("rho0", "must be positive, got " + str(rho0));
  if (!(c0 > 0)) refuse("c0", "must be positive, got " + str(c0));
  if (!(cal.s > 0 && cal.bulk_modulus > 0)) refuse("calibration", "is not initialised");
  PhysicalScale ps;
  ps.length_unit = dx * cal.length_unit_over_dx;
  ps.force_scale = rho0 * c0 * c0 * std::pow(ps.length_unit, dim - 1) / cal.bulk_modulus;
  ps.energy_scale = ps.force_scale * ps.length_unit;
  return ps;
}

ClampResult clamp_pair(double R, double m_i, double m_j, double xi, const PotentialShape& shape,
                       HeatModel model) {
  if (!(m_i > 0)) refuse("m_i", "must be positive, got " + str(m_i));
  if (!(m_j > 0)) refuse("m_j", "must be positive, got " + str(m_j));
  if (!(xi > core(shape))) refuse("xi", "must lie outside the hard core 0.9 eps, got " + str(xi));

  ClampResult out;
  if (!(R < xi)) {
    out.pair_force = force(R, shape);
    return out;
  }
  out.clamped = true;
  out.core_overlap = R <= core(shape);
  // Mass-weighted split: the lighter particle moves more, the centre of mass stays put, and
  // the result does not depend on which particle of the pair the loop visits first.
  const double gap = xi - R;
  const double total = m_i + m_j;
  out.correction_i = -gap * (m_j / total);
  out.correction_j = gap * (m_i / total);
  out.pair_force = force(xi, shape);  // F_C, eq. (12)
  switch (model) {
    case HeatModel::WorkRemoved:
      out.heat = pair_energy(R, shape) - pair_energy(xi, shape);
      break;
    case HeatModel::Paper15:
      out.heat = (force(R, shape) - out.pair_force) * R;
      break;
  }
  return out;
}

}  // namespace hybridsph::hybrid
