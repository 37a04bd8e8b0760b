// The pressure potential of the hybrid model (paper section 4, eqs. 10-15, 19, 21), as pure
// numerics: no particles, no MPI. The solver's phases (pressure, clamp, density, viscosity)
// call these functions pair by pair.
//
// Everything in the first part works in the potential's own dimensionless length unit (the
// paper's Fig. 1: h = 3, eps = 0.6, zeta = 1.25, alpha = 1). `calibrate()` finds the
// nearest-neighbour distance `s` of a stress-free rest lattice (cubic or close packed, one
// particle per dx^D) in that unit, which fixes the physical length unit
// l = nearest_over_dx * dx / s, and `physical_scale()` turns the dimensionless force into
// newtons:
//
//     force_phys(R_phys) = F0 * force(R_phys / l),   energy_phys = F0 * l * energy,
//     F0 = rho0 c0^2 l^(D-1) / K.
//
// docs/method.md derives each formula and lists the readings chosen where the paper's printed
// equations do not close.
#pragma once

#include <array>
#include <vector>

namespace hybridsph::hybrid {

/// Parameters of one pair interaction, all lengths in potential units.
struct PotentialShape {
  double h;      ///< cut-off (the paper's support radius): force and pair energy vanish at h
  double eps;    ///< asymptotic factor: the hard core sits at 0.9 eps
  double zeta;   ///< depth factor (well depth grows as zeta shrinks)
  double alpha;  ///< dispersion coefficient: shifts the level of (10), never the force
};

/// Throws std::invalid_argument naming the first non-positive or non-finite parameter.
void validate(const PotentialShape& shape);

/// The hard core 0.9 eps: (10) and (11) diverge there; every function below returns +infinity
/// for the force and the energies at R <= core_radius().
inline double core_radius(const PotentialShape& shape) {
  return 0.9 * shape.eps;
}

/// Eq. (10) for one pair (the summand, without the sum), for core < R < h; 0 for R >= h (the
/// pair is then outside N(i)). Note the jump at h: (10) is a plotted level, not the energy
/// the force conserves (see pair_energy).
double potential(double R, const PotentialShape& shape);

/// -dV/dR of (10): the bracket of (11) without Gamma, with the sign made repulsive-positive.
double bracket_force(double R, const PotentialShape& shape);

/// The radial pair force actually used: bracket_force(R) * Gamma, Gamma = h - R, for R < h;
/// 0 for R >= h. Positive = repulsive. The force on particle i from j is
///     F_i = -force(R) * (r_j - r_i) / R,
/// i.e. i is pushed away from j when force > 0 (inside the minimum) and pulled towards j when
/// force < 0 (between the minimum and h). This is (11) with its printed minus sign read
/// for R_vec = r_i - r_j; with R_vec = r_j - r_i as printed it would attract at the core.
double force(double R, const PotentialShape& shape);

/// d force / dR (R < h; 0 beyond h). Used by the bulk-modulus formula.
double force_dR(double R, const PotentialShape& shape);

/// d force / dh at fixed R (R < h; 0 beyond h): how the force changes when the cut-off moves.
double force_dh(double R, const PotentialShape& shape);

/// The pair energy consistent with force(): U(R) = integral from R to h of force(r) dr, in
/// closed form, so that force = -dU/dR exactly and U(h) = 0. This, not (10), is the
/// potential energy in the energy budget.
double pair_energy(double R, const PotentialShape& shape);

/// The root R0 of the bracket of (11) (zero force, minimum of the pair energy), in
/// (0.9 eps, infinity); independent of h and alpha. About 0.7332 for Fig. 1's values.
double zero_force_distance(const PotentialShape& shape);

// --- calibration of the length and force units (docs/paper.md points 1, 2, 4) ------------------

/// The rest lattice the calibration makes stress free. Both kinds hold one particle per dx^D.
///   Cubic:       1D chain, 2D square, 3D simple cubic; nearest distance dx.
///   ClosePacked: 1D chain, 2D hexagonal (triangular), 3D face-centred cubic; nearest distance
///                dx sqrt(2/sqrt(3)) = 1.07457 dx (2D), dx 2^(1/6) = 1.12246 dx (3D; cubic
///                cell 4^(1/3) dx holding 4 particles).
/// The pair potential prefers close packing: the zero-virial square and simple cubic lattices
/// are unstable to shear (min_phonon_eigenvalue < 0), the close-packed ones are stable for
/// Fig. 1's parameters (docs/method.md, point 1).
enum class Lattice { Cubic, ClosePacked };

/// The lattice calibrate() assumes when none is named: ClosePacked (docs/method.md, point 1).
inline constexpr Lattice kDefaultLattice = Lattice::ClosePacked;

/// Nearest-neighbour distance of `lattice` at number density 1 / dx^D, in units of dx:
/// 1 (Cubic, and 1D), sqrt(2 / sqrt(3)) (2D ClosePacked), 2^(1/6) (3D ClosePacked).
double nearest_over_dx(int dim, Lattice lattice);

/// Primitive vectors of `lattice` with nearest-neighbour distance 1 (rows; the unused
/// components and rows are 0): the lattice is {sum_i n_i a_i, n integer}.
/// Cubic: unit vectors. 2D ClosePacked: (1, 0), (1/2, sqrt(3)/2). 3D ClosePacked (FCC):
/// (0, 1, 1)/sqrt(2), (1, 0, 1)/sqrt(2), (1, 1, 0)/sqrt(2).
std::array<std::array<double, 3>, 3> primitive_vectors(int dim, Lattice lattice);

/// Sites of `lattice` (nearest distance 1) with 0 < |r| < radius, as (x, y, z) with the unused
/// components 0; `with_boundary` also keeps |r| = radius (to relative 1e-12).
std::vector<std::array<double, 3>> lattice_sites(int dim, Lattice lattice, double radius,
                                                 bool with_boundary = false);

/// Virial pressure of an infinite simple cubic lattice of spacing `spacing` with the
/// cut-off shape.h held fixed: P = (1 / (2 D s^D)) sum_{j != 0, |r_j| < h} force(|r_j|) |r_j|.
/// Positive = compressed (the lattice pushes outwards).
double virial_pressure(int dim, double spacing, const PotentialShape& shape);

/// The same for `lattice` with nearest-neighbour distance `nearest` (potential units):
/// P = (1 / (2 D v)) sum_j force(|r_j|) |r_j|, v = (nearest / nearest_over_dx)^D the volume
/// per particle.
double virial_pressure(int dim, Lattice lattice, double nearest, const PotentialShape& shape);

/// The stress-free rest lattice and what follows from it, all in potential units.
struct Calibration {
  double s = 0;                           ///< zero-virial nearest-neighbour distance
  double length_unit_over_dx = 0;         ///< l / dx = nearest_over_dx / s
  double h = 0;                           ///< cut-off, (support_over_dx / nearest_over_dx) * s
  double bulk_modulus = 0;                ///< K = -V dP/dV at s, lattice and h dilated together
  double bulk_modulus_fixed_support = 0;  ///< same with h held fixed, on compression (info)
  double xi = 0;                          ///< clamp distance s (1 - eta)^(1/D)
  double force_at_xi = 0;                 ///< F_C of (12): force(xi) > 0
  double zero_force_distance = 0;         ///< R0 of the pair force (>= s)
  int neighbours = 0;                     ///< lattice neighbours strictly inside h
  PotentialShape shape{};                 ///< {h, eps, zeta, alpha}: pass to force(), pair_energy()
  Lattice lattice = Lattice::Cubic;       ///< the rest lattice that was made stress free
  /// Nearest-neighbour distance of that lattice in units of dx (nearest_over_dx(dim, lattice)):
  /// the solver places particles at this distance, one per dx^D.
  double nearest_over_dx = 1.0;
};

/// Finds the nearest-neighbour distance s at which `lattice` in `dim` dimensions, with
/// cut-off h = (support_over_dx / nearest_over_dx(dim, lattice)) * s (the physical support
/// support_over_dx * dx), has zero virial pressure, and the quantities derived from it.
/// Throws std::invalid_argument naming the parameter when the inputs are out of range, when
/// no (or no unique) zero-virial spacing exists, when that lattice has no positive bulk
/// modulus (K <= 0), or when the clamp distance xi <= 0.9 eps (it would never engage).
/// Shear stability is not checked here: see min_phonon_eigenvalue().
Calibration calibrate(int dim, double support_over_dx, double eps, double zeta, double alpha,
                      double eta, Lattice lattice);

/// Same, for kDefaultLattice (ClosePacked).
Calibration calibrate(int dim, double support_over_dx, double eps, double zeta, double alpha,
                      double eta);

// --- harmonic stability of the rest lattice ------------------------------------------------

/// The harmonic phonon spectrum of a calibrated rest lattice (unit masses, potential units).
/// Dynamical matrix D(k) = sum_j (1 - cos(k . r_j)) [k_r e_j e_j^T + k_t (I - e_j e_j^T)] over
/// the sites strictly inside h, with the radial stiffness k_r = U'' = -force_dR(R) and the
/// tangential one k_t = U'/R = -force(R)/R (h held fixed: the physical support does not move
/// with a phonon). Its eigenvalues are omega^2; a negative one is an unstable mode.
struct PhononScan {
  double min_eigenvalue = 0;  ///< min over the grid, k = 0 included (where all are 0)
  double max_eigenvalue = 0;  ///< max over the grid: omega_max^2, sets the stable time step
  /// min over k != 0 of (lowest eigenvalue) / |k|^2, |k| of the grid point's image nearest
  /// the zone centre in index space: > 0 means every long wave is stiff (positive shear
  /// modulus), < 0 an unstable long wave.
  double min_over_k2 = 0;
  std::array<double, 3> k_at_min{};  ///< a wave vector of min_eigenvalue (1 / potential units)
  int grid = 0;                      ///< points per reciprocal axis (grid^D points)
};

/// Scans the Brillouin zone on the grid k = sum_i (m_i / grid) b_i, m_i = 0 .. grid-1 (b_i the
/// reciprocal basis of primitive_vectors scaled by cal.s), which contains the zone-boundary
/// points for even `grid`. Requires lattice == cal.lattice (the spectrum of a lattice that is
/// not the stress-free one is not its stability criterion). grid <= 0: 128 (2D), 40 (1D, 3D).
PhononScan phonon_scan(int dim, Lattice lattice, const Calibration& cal, int grid = 0);

/// phonon_scan(dim, lattice, cal).min_eigenvalue: < 0 means the rest lattice is unstable.
/// Stable lattices give 0 up to rounding (the acoustic modes at k = 0).
double min_phonon_eigenvalue(int dim, Lattice lattice, const Calibration& cal);

/// The conversion from potential units to SI for one case.
struct PhysicalScale {
  double length_unit = 0;   ///< l [m] = dx * cal.length_unit_over_dx
  double force_scale = 0;   ///< F0 [N in 3D; N/m in 2D]: force_phys = F0 * force(R / l)
  double energy_scale = 0;  ///< F0 * l: energy_phys = energy_scale * pair_energy(R / l)
};

/// F0 chosen so that the physical bulk modulus of the rest lattice is rho0 c0^2:
/// K_phys = F0 l^(1-D) K  =>  F0 = rho0 c0^2 l^(D-1) / K.
PhysicalScale physical_scale(const Calibration& cal, int dim, double dx, double rho0, double c0);

// --- Algorithm 1: the incompressibility clamp (eqs. 12-15, docs/paper.md points 4, 5, 6) ------

/// Which energy the clamp turns into heat.
enum class HeatModel {
  WorkRemoved,  ///< default: U(R) - U(xi), the pair energy the position jump removes; closes
                ///< the budget E_kin + E_pot + Q exactly for an isolated pair
  Paper15,      ///< eq. (15) as printed: (F_p(R) - F_C) * R; does not close the budget
};

struct ClampResult {
  bool clamped = false;       ///< R < xi: the pair was put back at xi
  bool core_overlap = false;  ///< R <= 0.9 eps: energy unbounded, heat = +inf; dt too large
  /// Displacements along e = (r_j - r_i) / R: particle i moves by correction_i * e (<= 0,
  /// away from j), particle j by correction_j * e (>= 0). correction_j - correction_i = xi - R
  /// and m_i correction_i + m_j correction_j = 0 (the pair's centre of mass stays put).
  double correction_i = 0;
  double correction_j = 0;
  double heat = 0;        ///< energy to add to internal energy (potential units); split 1/2-1/2
  double pair_force = 0;  ///< the radial force to use for the pair: F_C if clamped, else force(R)
};

/// Algorithm 1 for one pair at distance R with masses m_i, m_j and clamp distance xi
/// (from calibrate()). Clamps exactly when R < xi, which on the repulsive branch is the paper's
/// test |F_p| > |F_C| (force decreases monotonically there).
ClampResult clamp_pair(double R, double m_i, double m_j, double xi, const PotentialShape& shape,
                       HeatModel model = HeatModel::WorkRemoved);

}  // namespace hybridsph::hybrid
