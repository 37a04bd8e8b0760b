// Scene: the particles a case describes (fluid blocks on a lattice, boundary particles on the
// named walls) and the numbers the case resolves to (counts, sound speed, time step).
#pragma once

#include "hybridsph/case.hpp"
#include "hybridsph/particles.hpp"

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace hybridsph {

/// The fluid particles an obstacle took from a fluid block: no fluid is placed inside an
/// obstacle nor within `nearest - dx/2` of its surface (a site inside several obstacles counts
/// for the first).
struct ObstacleCut {
  std::size_t obstacle = 0, block = 0;  ///< indices of obstacles[] and fluid[]
  std::int64_t removed = 0;             ///< the block's particles the obstacle took
  std::int64_t sites = 0;               ///< the block's particles without any obstacle
  double share() const { return sites > 0 ? static_cast<double>(removed) / sites : 0.0; }
};

/// "obstacles[1] took 152 of the 1800 particles of fluid[0] (8.44 %)".
std::string describe(const ObstacleCut& cut);

/// What a case resolves to before any particle moves (printed by --validate, stored in the
/// summary).
struct Resolved {
  std::int64_t n_fluid = 0, n_wall = 0;
  double support = 0.0;            ///< support radius H [m]
  double smoothing = 0.0;          ///< classical smoothing length h (H/2, or H/3 for quintic)
  double expected_neighbours = 0;  ///< lattice neighbours within H of an interior particle
  double fluid_height = 0.0;       ///< extent of the fluid along gravity [m]
  double initial_speed = 0.0;      ///< fastest initial fluid block [m/s]
  double free_fall_speed = 0.0;    ///< sqrt(2 g H) from gravity and the fluid height [m/s]
  double v_ref = 0.0;              ///< reference speed [m/s]
  double c0 = 0.0;                 ///< speed of sound [m/s] (liquid methods)
  /// A speed no particle of a healthy run reaches [m/s] (the watchdog's bound; 0: none). The
  /// method's room may set it; otherwise twice the larger of c0 and 10 v_ref.
  double speed_bound = 0.0;
  double dt = 0.0;      ///< fixed dt, or the CFL dt of the fluid at rest
  double cfl_dt = 0.0;  ///< the CFL dt of the fluid at rest (also with a fixed dt)
  /// Largest CFL step, a method's limit: infinite unless its room sets one (a method without
  /// a sound speed, whose CFL step would grow without bound in a fluid at rest).
  double dt_max = std::numeric_limits<double>::infinity();
  bool cfl = false;
  double fluid_mass = 0.0;
  /// Each obstacle and fluid block that overlap, in the order of obstacles then blocks.
  std::vector<ObstacleCut> obstacle_cuts;
};

Resolved resolve(const Case& c);

/// The same numbers without generating the scene (n_fluid, n_wall and fluid_mass stay 0):
/// support, speeds, c0 and dt, which depend on the case alone.
Resolved resolve_numbers(const Case& c);

/// The particle count of the scene estimated from volumes (one particle per dx^D: each block's
/// exact volume, or its quadrature; obstacles counted at their whole volume, an upper bound),
/// without generating it: cheap for any size, used to refuse a scene before anything is allocated.
double estimate_particles(const Case& c);

/// Memory per particle (fluid or wall) of a run: the largest peak resident set per particle,
/// gross (the process's baseline included), measured on the 3D dam break (docs/benchmarks.md,
/// "Sixth pass"): the hybrid's paper reading, 984 B at 96,350 particles (a quarter of it the
/// baseline) and 733 B at 537,728 (every other method and reading 391-585 B there); 1,000 B
/// leaves +36 % at the larger size for the pairs that the flow adds later. The estimate behind
/// the memory check of a run (--max-memory).
inline constexpr double kBytesPerParticle = 1000.0;

/// Memory per neighbour of a particle beyond the 32 of the measurement above: 8.1 B measured
/// (2D, 40,000 particles, support 2 against 10 dx: 304 neighbours), doubled.
inline constexpr double kBytesPerNeighbour = 16.0;

/// Memory per cell of the cell grid, on every rank whatever the rank count (the grid and its
/// per-cell arrays span the domain): measured 18 B on 1 rank and 34 B on 2 and 3 (2D, 9 and
/// 16 million cells, 100 particles), rounded up.
inline constexpr double kBytesPerCell = 40.0;

/// The estimate behind the memory check: the particles (kBytesPerParticle, plus
/// kBytesPerNeighbour for neighbours beyond 32), shared by the ranks, and the cell grid
/// (kBytesPerCell), on every rank. Cheap for any size: nothing is generated.
struct MemoryEstimate {
  double particles = 0;  ///< fluid and wall (estimate_particles())
  double cells = 0;      ///< of the grid over the domain and its walls
  double per_particle = kBytesPerParticle;
  double per_rank = 0;  ///< bytes
};
MemoryEstimate estimate_memory(const Case& c, int ranks);

/// Warnings about resolved numbers (a fixed dt above the CFL step), formatted like the parser's.
std::vector<std::string> resolved_warnings(const Case& c, const Resolved& r);

/// One generated particle. Ids are sequential per kind in generation order, which is the same
/// on every rank.
struct SeedParticle {
  std::array<double, 3> x, v;
  double mass, density, pressure;
  std::int64_t id;
  Kind kind;
};

/// Calls `emit` for every particle of the scene, fluid first, in a fixed order; `cuts`, if
/// given, receives the fluid the obstacles took (ObstacleCut, those that took any).
void generate_scene(const Case& c, const std::function<void(const SeedParticle&)>& emit,
                    std::vector<ObstacleCut>* cuts = nullptr);

/// Wall thickness in lattice layers: the case's `walls.layers`, or else the fewest that give a
/// particle at the wall face a full support. The layers' sites lie at (l - 1/2) dx behind the
/// face, so a particle on the face sees layer l if (l - 1/2) dx < H: ceil(H/dx - 1/2) layers
/// (2 for the cubic kernel's H = 2 dx, 3 for H = 2.6 dx).
int wall_layers(const Case& c);

/// Whether the walls are at least wall_layers()'s default thick: a piece of rest lattice to every
/// fluid particle, so the lattice mass is right; thinner walls get Akinci et al. (2012)'s
/// volume-weighted mass at start-up.
bool walls_cover_support(const Case& c);

/// The lattice fluid blocks are filled on (the case's, or the method's default).
LatticeKind fluid_lattice(const Case& c);

/// sum_j W(|x_j|) over a rest lattice of one particle per dx^D, in units of dx (W of support
/// `support_over_dx`), the site itself included.
double lattice_kernel_sum(int dim, LatticeKind lattice, KernelKind kind, double support_over_dx);

/// Lattice neighbours of a site within the support radius.
double lattice_neighbours(int dim, LatticeKind lattice, double support_over_dx);

}  // namespace hybridsph
