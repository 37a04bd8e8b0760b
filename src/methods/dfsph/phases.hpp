// Divergence-free SPH (Bender & Koschier 2015, "Divergence-free smoothed particle
// hydrodynamics", SCA; the 2017 TVCG version "Divergence-free SPH for incompressible and
// viscous fluids"), written after SPlisHSPlasH's TimeStepDFSPH. Two solvers act on the
// velocities only, at the positions of the step's neighbour search, with the kernel values
// cached in the neighbour list:
//
//   divergence-free solver (DfsphDivergencePhase, hook pre-force: right after the neighbour
//     search at the new positions, before the non-pressure forces): corrects v so that the
//     density does not change, D rho / Dt = 0;
//   constant-density solver (DfsphDensityPhase, hook pressure-solve: after viscosity and gravity):
//     predicts v* = v + dt a_nonp and corrects it so that the density predicted for the end of
//     the step, rho* = rho + dt D rho / Dt (v*), is rho0; it then sets a so that the stepper's
//     symplectic Euler update (v += dt a, x += dt v) reproduces the corrected v*.
//
// With the volumes V_j = m_j / rho0 (walls: m_b = rho0 Psi_b, so V_b = Psi_b, Akinci et al.
// 2012) and grad W_ij = grad_i W(x_i - x_j), for every fluid particle i:
//   rho_i   = sum_j m_j W_ij (i, fluid and walls)                         summation density
//   alpha_i = 1 / (|sum_j V_j grad W_ij|^2 + sum_{j fluid} V_i V_j |grad W_ij|^2)   (the paper's
//             factor, its rho_i^2 / m^2 folded into the volumes; walls enter the first sum only,
//             they do not move)
//   div_i   = sum_j V_j (v_i - v_j) . grad W_ij (walls: v_j = 0) = (D rho_i / Dt) / rho0
//   a_i(P)  = - sum_j V_j (P_i + P_j) grad W_ij   (fluid and walls)
// where P = p / rho0 is the pressure per rest density: the symmetric pressure force with
// rho_i ~ rho_j ~ rho0. Each solver is a Jacobi iteration on P with the velocity
// v = v_base + dt a(P) recomputed from the accumulated P:
//   residual r_i: density:    max(rho_i / rho0 + dt div_i(v) - 1, 0)      (only compression)
//                 divergence: max(div_i(v), 0), 0 with fewer than min_neighbours neighbours
//                             (SPlisHSPlasH: no divergence solve under particle deficiency)
//   update     P_i += omega alpha_i r_i / dt^2  (density),  P_i += omega alpha_i r_i / dt  (div.)
//   error      e_i = r_i (density),  e_i = dt r_i (divergence: the density change over a step)
// until the average error over all fluid particles is at most the target (density_error,
// divergence_error) and at least min_iterations, at most max_iterations passes were made
// (SPlisHSPlasH's divergence solver makes at least 1: measured with 1 here, the tank of
// DfsphTest.HydrostaticTank ended at -3.6 % instead of -1.2 %, so both solvers keep 2).
//
// Two readings differ from SPlisHSPlasH, both measured on the 2D tank at rest of
// tests/physics/test_dfsph.cpp at dx = 0.01 m (0.4 m of water, support 2.6 dx, 0.3 s):
//   - Walls. SPlisHSPlasH's Akinci boundary adds V_b P_i grad W_ib (P_i alone) to the force.
//     Next to a wall that continues the fluid's lattice, sum_j V_j grad W_ij ~ 0, so the
//     particle's own P_i then pushes it towards the wall (2 P_i from the fluid side, P_i from the
//     wall side): the bottom layer sank to y = 0.003 m (rest 0.005) and needed twice the
//     hydrostatic pressure, the bottom pressure came out +37 % (+129 % with the warm start).
//     Here a wall particle carries the pressure extrapolated from the fluid around it (Adami, Hu
//     & Adams 2012, JCP 231, 7057, as this code's PCISPH does), recomputed every pass (one pass
//     behind the fluid, so that one halo refresh carries both):
//       P_b = max(0, (sum_f P_f W_bf + g . sum_f (x_b - x_f) W_bf) / sum_f W_bf),
//     g only in the density solver. Walls still enter the density with their mass rho0 Psi_b.
//   - Relaxation. SPlisHSPlasH takes omega = 1. With it the one-sided residual lets the
//     iteration overshoot and never take pressure back within a step: the pressure drifted
//     (bottom pressure +21 % at 0.1 s, -12 % at 0.3 s; largest speed 0.028 m/s). With omega = 0.5
//     (the relaxation of IISPH, Ihmsen et al. 2014) it stays at -1.1 % of rho0 g (H - y)
//     (largest speed 0.007 m/s). The default is omega = 0.8 (2026-12-17, issue 8): at dx = 0.02 m
//     (DfsphTest.HydrostaticTank) -1.2 % with 23 passes per step against -1.0 % with 44 at 0.5;
//     1.0 gives -4.0 %. docs/method.md, "DFSPH", lists the other variants measured.
//
// Walls that hold (issue 10; docs/method.md, "Walls"): with method.wall_force (default) the
// room adds Monaghan's (1994) wall force (methods/shared/boundary.hpp) in the force hook, so
// that it is one of the non-pressure forces v* includes, and the density phase limits the next
// step (time_step_limit(); a phase's limit replaces the stepper's CFL estimate, so the CFL
// estimate cfl min(h / |v|, sqrt(h / |a|)) is taken here too, from the step's end velocity).
// With A(r) = max(wall_step dx, wall_approach (r - 0.75 dx)) and r_min a fluid particle's
// distance to its nearest wall particle, the step ends before the straight path x_i + v t comes
// within r_min - A(r_min) of any wall particle b closing in on it (u = -(v_i . x_ib) / r > 0,
// r - dt u < 1.5 dx): the distance to the nearest wall particle shrinks by at most A(r_min) per
// step, so the force's stiff core (r < dx) is crossed in at least 1 / wall_step steps, and
// further out the particle closes by at most the fraction wall_approach (0.2) of its distance to
// the core's 0.75 dx (issue 10's bound). Head-on this is dt <= A(r) / u, the per-pair limit of
// 2026-12-17, and it is never shorter than that; a pair the path passes sideways (fluid sliding
// along a wall) limits less or not at all (2026-12-18, branch wallnormal: the 3D dam break at
// density_error 1e-3 and cfl 0.4 took 923 steps instead of 1096). Without any limit DFSPH's
// step (no sound speed) let a falling sheet into the core in one step and the explicit update
// threw it out (thin sheet: diverged at step 8). wall_approach 0 is the limit of 2026-12-17
// (wall_step dx / u alone); 0.3 let the thin sheet's energy rise by 2.8 %, 0.5 diverged
// (docs/method.md, "DFSPH's step limit"). The limit is saved in checkpoints.
// Both the wall limit and the force criterion look at where the step ends (2026-12-22, issue 8):
// the step is fixed before its phases run, so a limit taken at the step's start positions, and
// from its accelerations alone, describes the step already under way and reaches the next one
// a step late. A spray particle sliding along a wall at 6 m/s was carried to 0.82 dx of a wall
// particle that way and thrown back at 20 m/s (docs/method.md, "A step late").
//
// Warm start (SPlisHSPlasH's USE_WARMSTART / USE_WARMSTART_V): each solver starts from half of
// its last step's P, where that particle's residual at the base velocity is positive, else 0;
// the density solver's P scaled by (dt_last / dt)^2 (P dt^2 is kept, a displacement), the
// divergence solver's by dt_last / dt (P dt is kept, an impulse). What is kept is the step's
// total P (SPlisHSPlasH keeps only the sum of its increments, without the warm start itself):
// the pressure field is then the step's whole pressure, which is what the output shows. The
// density solver's P lives in the pressure field (p = rho0 P), the divergence solver's in the
// div_pressure field, so both travel with their particle between ranks.
//
// Step 0 and the final evaluation: the divergence solve uses the dt of the step that moved the
// positions (Algorithm 1 of the paper: it completes that step), at step 0 the first step's dt.
// In the final evaluation no step follows (ctx.step_follows is false: the stepper writes the
// output and stops): the density phase keeps the pressure of the last step and leaves the
// accelerations alone.
//
// Determinism: every per-particle sum runs over its neighbour list in list order and writes only
// into that particle; fresh P and v reach the ghosts through ctx.refresh_ghosts; the global
// errors are reduced exactly (ExactErrorSum), so every rank count iterates the same number of
// times and gives bitwise the same result.
#pragma once

#include "hybridsph/phase.hpp"
#include "methods/shared/boundary.hpp"
#include "methods/shared/density.hpp"

#include <mpi.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

namespace hybridsph {

/// The radius of the wall force's core, in its range r0: issue 10's bound (a quarter spacing in
/// front of the face) is r = 0.75 r0 from the nearest wall particle.
inline constexpr double kWallCore = 0.75;

struct DfsphSettings {
  double rho0 = 1000.0;
  double density_error = 1e-4;     ///< target average (rho* - rho0) / rho0 (SPlisHSPlasH 0.01 %)
  double divergence_error = 1e-3;  ///< target average dt (D rho / Dt) / rho0 (0.1 %)
  int min_iterations = 2;          ///< both solvers (SPlisHSPlasH's divergence solver: 1; above)
  int max_iterations = 100;
  /// Particles with fewer neighbours (fluid and walls) get no divergence correction.
  std::size_t min_neighbours = 0;
  std::array<double, 3> gravity{0.0, 0.0, 0.0};  ///< body acceleration (wall pressure)
  double warm_start = 0.5;  ///< fraction of the last step's P each solver starts from
  double relaxation = 0.8;  ///< Jacobi relaxation omega (IISPH: 0.5; SPlisHSPlasH's DFSPH: 1)
  /// With the wall force (range wall_range > 0): the next step is at most the time in which a
  /// fluid particle's straight path comes max(wall_step, wall_approach (r_min / wall_range -
  /// kWallCore)) wall_range closer to a wall particle than its nearest one, r_min, is now
  /// (step_limit()), so that the force's stiff core is resolved; then the CFL estimate
  /// cfl min(h / |v|, sqrt(h / |a|)) is taken here too (a phase's limit replaces the stepper's).
  double wall_range = 0.0;
  /// The wall force's strength D (m^2/s^2): the force criterion takes it where the step ends.
  double wall_strength = 0.0;
  double wall_step = 0.05;
  double wall_approach = 0.2;  ///< 0: the pair's step is wall_step r0 / u alone
  double cfl = 0.25;
  double smoothing = 0.0;
};

/// A global average and maximum of non-negative per-particle errors that do not depend on the
/// rank count. MPI_Allreduce(MPI_SUM) on doubles adds the ranks' partial sums in an order that
/// depends on the number of ranks (and the MPI library), and double addition is not
/// associative: the average, and with it the solver's iteration count, could then differ in
/// the last bit between 1, 2 and 3 ranks, and the trajectories with it. So each error is
/// rounded to a multiple of 2^-32 (capped at 1, i.e. 100 %) and summed as a 64-bit integer,
/// an exact (associative) sum for up to 2^31 particles; the maximum is reduced by MPI_MAX,
/// which is exact. A particle at the cap keeps the solver iterating (converged() below), so the
/// cap never hides an error.
class ExactErrorSum {
 public:
  static constexpr int kBits = 32;
  static constexpr double kCap = 1.0;
  static constexpr double kScale = static_cast<double>(std::int64_t{1} << kBits);  ///< 2^kBits

  void add(double e) {
    // llround(ldexp(c, kBits)) without the two library calls (1.4 % of a DFSPH run's
    // instructions, docs/benchmarks.md "DFSPH's pair loops"): the scaling
    // by a power of two is exact, and so is y - floor(y) for 0 <= y <= 2^32, so rounding half
    // up gives llround's integer bit for bit.
    const double y = std::min(std::max(e, 0.0), kCap) * kScale;
    const auto t = static_cast<std::int64_t>(y);
    sum_[0] += y - static_cast<double>(t) >= 0.5 ? t + 1 : t;
    sum_[1] += 1;
    max_ = std::max(max_, e);
  }
  /// Collective: the sums and the maximum over all ranks, in one reduction (a solver pass
  /// makes one: DFSPH's iterations were two collectives each). The maximum is non-negative (it
  /// starts at 0), so its IEEE bit pattern as an integer orders as the value does, and travels
  /// in the same int64 buffer under an integer MAX: exact, like the sums.
  void reduce(MPI_Comm comm) {
    std::int64_t buf[3] = {sum_[0], sum_[1], std::bit_cast<std::int64_t>(max_)};
    MPI_Allreduce(MPI_IN_PLACE, buf, 3, MPI_INT64_T, sum_sum_max(), comm);
    sum_[0] = buf[0];
    sum_[1] = buf[1];
    max_ = std::bit_cast<double>(buf[2]);
  }
  double average() const {
    return sum_[1] > 0
               ? std::ldexp(static_cast<double>(sum_[0]), -kBits) / static_cast<double>(sum_[1])
               : 0.0;
  }
  double max() const { return max_; }
  bool converged(double target) const { return average() <= target && max_ < kCap; }

 private:
  std::int64_t sum_[2] = {0, 0};  ///< sum of the rounded errors (units of 2^-32), count
  double max_ = 0.0;

  /// (sum, count, max) triples of int64: sums of the first two, max of the third.
  static void combine(void* in, void* inout, int* len, MPI_Datatype*) {
    const auto* a = static_cast<const std::int64_t*>(in);
    auto* b = static_cast<std::int64_t*>(inout);
    for (int k = 0; k + 2 < *len; k += 3) {
      b[k] += a[k];
      b[k + 1] += a[k + 1];
      b[k + 2] = std::max(b[k + 2], a[k + 2]);
    }
  }
  static MPI_Op sum_sum_max() {
    static const MPI_Op op = [] {
      MPI_Op o;
      MPI_Op_create(&combine, /*commute=*/1, &o);
      return o;
    }();
    return op;
  }
};

/// The state both DFSPH phases share within a step (factors, scratch) and between steps (the
/// last steps' dt for the warm start).
template <int D>
class DfsphSolver {
 public:
  explicit DfsphSolver(const DfsphSettings& s) : s_(s) {}
  const DfsphSettings& settings() const { return s_; }

  /// The state kept between steps (the warm start's dt ratios), for checkpoints.
  std::map<std::string, double> saved_state() const {
    return {{"dfsph.last_dt", last_dt_},
            {"dfsph.last_divergence_dt", last_divergence_dt_},
            {"dfsph.dt_limit", std::isfinite(dt_limit_) ? dt_limit_ : 0.0}};
  }
  void restore_state(const std::map<std::string, double>& state) {
    if (auto it = state.find("dfsph.last_dt"); it != state.end()) last_dt_ = it->second;
    if (auto it = state.find("dfsph.last_divergence_dt"); it != state.end())
      last_divergence_dt_ = it->second;
    if (auto it = state.find("dfsph.dt_limit"); it != state.end())
      dt_limit_ = it->second > 0.0 ? it->second : std::numeric_limits<double>::infinity();
  }
  /// The limit on the next step (the same on every rank; infinite: none).
  double time_step_limit() const { return dt_limit_; }

  /// First phase: density and factors at the new positions, then the divergence solve.
  void divergence_phase(StepContext<D>& ctx) {
    auto& p = ctx.particles;
    list_fluid(p);
    check_summed_density(ctx.neighbours);  // p.rho: the summation density
    ExactErrorSum compression;  // the state's average compression (actual, not predicted)
    for (const std::uint32_t i : fluid_) compression.add(p.rho[i] / s_.rho0 - 1.0);
    compression.reduce(ctx.comm);

    // The step that moved the positions (at step 0: the first one).
    const double dt = last_dt_ > 0 ? last_dt_ : ctx.dt;
    const double warm = last_divergence_dt_ > 0 ? last_divergence_dt_ / dt : 1.0;
    const Result r = solve(ctx, /*density=*/false, dt, warm);
    last_divergence_dt_ = dt;
    ctx.counters.max["dfsph_divergence_iterations"] = r.iterations;
    ctx.counters.max["dfsph_divergence_error"] = r.average;
    ctx.counters.max["dfsph_actual_density_error"] = compression.average();
  }

  /// Last phase: the constant-density solve on v* = v + dt a_nonp; a from the result.
  void density_phase(StepContext<D>& ctx) {
    if (!ctx.step_follows) return;  // the final evaluation: the last step's pressure stays
    auto& p = ctx.particles;
    const double dt = ctx.dt;
    // p.a keeps the non-pressure acceleration through the solve; solve() adds a(P) at its end.
    keep_velocity(p);
    for (const std::uint32_t i : fluid_) p.v[i] += dt * p.a[i];
    ctx.refresh_ghosts({Field::Velocity});
    const double warm = last_dt_ > 0 ? (last_dt_ / dt) * (last_dt_ / dt) : 1.0;
    const Result r = solve(ctx, /*density=*/true, dt, warm);
    // The stepper's v += dt a does the update.
    for (std::size_t fi = 0; fi < fluid_.size(); ++fi) p.v[fluid_[fi]] = v_start_[fi];
    // The ghosts keep the predicted velocities: nothing reads them before the next halo build.
    last_dt_ = dt;
    dt_limit_ = step_limit(ctx, dt);
    ctx.counters.max["dfsph_density_iterations"] = r.iterations;
    ctx.counters.max["dfsph_density_error"] = r.average;
    ctx.counters.max["dfsph_density_error_max"] = r.max;
  }

 private:
  struct Result {
    int iterations = 0;
    double average = 0.0, max = 0.0;
  };

  /// The next step's limit (settings: wall_range): the CFL estimate from the step's end
  /// velocity v = v_i + dt a_i and the larger of |a_i| and the wall force at the step's end
  /// position x = x_i + dt v, and the wall limit on the straight path x + v t from there. With
  /// A(r) = max(wall_step r0, wall_approach (r - 0.75 r0)), r_min fluid particle i's distance
  /// to its nearest wall partner and R = r_min - A(r_min), the step is at most the time t_b at
  /// which the path reaches |x_ib + v t| = R (x_ib = x - x_b), for every wall partner b with
  /// closing speed u = -(v . x_ib) / r > 0 and r - dt u < 1.5 r0 (the pairs of the limit before):
  ///   t_b = (r^2 - R^2) / (r u + sqrt(r^2 u^2 - |v|^2 (r^2 - R^2))),
  /// none where the path passes b farther than R (negative root). So within a step i's distance
  /// to the nearest wall particle (the distance to the union of the force's cores, plus 0.75 r0)
  /// shrinks by at most A(r_min). Head-on (v along x_bi) t_b = A(r) / u, the per-pair limit
  /// before, and t_b is never shorter than it (r - A(r) grows with r, and r(t) is convex):
  /// only the pairs the path passes sideways are relaxed, e.g. flow sliding along a wall
  /// past the wall particles ahead at about its distance to the wall. No wall normal: each wall
  /// particle is a sphere, so corners and obstacle edges are what their particles make them.
  /// R <= 0 (i within wall_step r0 of a wall particle): the limit before, A(r) / u.
  double step_limit(const StepContext<D>& ctx, double dt) const {
    const auto& p = ctx.particles;
    const auto& nl = ctx.neighbours;
    const double r0 = s_.wall_range;
    const double closing = s_.wall_step * r0, core = kWallCore * r0;
    const auto allowed = [&](double r) { return std::max(closing, s_.wall_approach * (r - core)); };
    double vmax = 0.0, amax = 0.0, limit = std::numeric_limits<double>::infinity();
    std::vector<std::uint32_t> walls;  // one particle's wall partners, in list order
    for (std::size_t fi = 0; fi < fluid_.size(); ++fi) {
      const std::uint32_t i = fluid_[fi];
      const Vec<D> v = p.v[i] + dt * p.a[i];
      vmax = std::max(vmax, v.norm());
      amax = std::max(amax, p.a[i].norm());
      if (r0 <= 0.0 || !near_wall_[fi]) continue;  // no wall partner: no wall limit
      // Where this step ends (the stepper's x += dt v, bitwise): the next step's path starts
      // there. From x_i instead, the limit described the path of the step already fixed.
      const Vec<D> x = p.x[i] + dt * v;
      walls.clear();
      double r2_min = std::numeric_limits<double>::infinity();
      nl.for_each(i, [&](std::uint32_t b, std::size_t) {
        if (p.kind[b] == Kind::Fluid) return;
        walls.push_back(b);
        r2_min = std::min(r2_min, (x - p.x[b]).squaredNorm());
      });
      if (walls.empty()) continue;
      const double r_min = std::sqrt(r2_min);
      const double reach = r_min - allowed(r_min);  // R
      const double v2 = v.squaredNorm();
      // The force criterion on the wall force where the step ends (exact: the walls do not
      // move): |a| of this step misses a particle that this step carries into the force's
      // stiff core, whose next step would otherwise be set before its force is known.
      Vec<D> a_wall = Vec<D>::Zero();
      for (const std::uint32_t b : walls) {
        const Vec<D> xib = x - p.x[b];
        const double r2 = xib.squaredNorm();
        if (r2 < r0 * r0 && r2 > 0.0)
          a_wall += wall_repulsion_pair(r2, r0 * r0, s_.wall_strength).scale * xib;
        const double r = std::sqrt(r2);
        const double s = -v.dot(xib);  // r u
        if (s <= 0.0 || r <= 0.0 || r - dt * s / r >= 1.5 * r0) continue;
        if (reach <= 0.0) {
          limit = std::min(limit, allowed(r) * r / s);
          continue;
        }
        const double c = r * r - reach * reach;  // >= 0: r >= r_min > R
        const double disc = s * s - v2 * c;
        if (disc >= 0.0) limit = std::min(limit, c / (s + std::sqrt(disc)));
      }
      amax = std::max(amax, a_wall.norm());
    }
    const double h = s_.smoothing;
    if (vmax > 0.0) limit = std::min(limit, s_.cfl * h / vmax);
    if (amax > 0.0) limit = std::min(limit, s_.cfl * std::sqrt(h / amax));
    // The MIN over ranks here (the stepper's own reduction then changes nothing): the limit is
    // state a checkpoint saves, which must be the same on every rank.
    MPI_Allreduce(MPI_IN_PLACE, &limit, 1, MPI_DOUBLE, MPI_MIN, ctx.comm);
    return limit;
  }

  /// fluid_: the local fluid particles in storage order, for this step (particles migrate only
  /// between steps, and the divergence phase runs first).
  void list_fluid(const Particles<D>& p) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < p.n_local; ++i) n += p.kind[i] == Kind::Fluid ? 1 : 0;
    size_for(fluid_, n);
    std::size_t k = 0;
    for (std::size_t i = 0; i < p.n_local; ++i)
      if (p.kind[i] == Kind::Fluid) fluid_[k++] = static_cast<std::uint32_t>(i);
  }
  /// v_start_: the local fluid's p.v.
  void keep_velocity(const Particles<D>& p) {
    size_for(v_start_, fluid_.size());
    for (std::size_t fi = 0; fi < fluid_.size(); ++fi) v_start_[fi] = p.v[fluid_[fi]];
  }
  /// Sizes a scratch array to n entries, every one of which its user then writes: it grows
  /// without copying its old entries (freed first) and with 1/32 room, as the fluid count of a
  /// rank changes between steps (std::vector's own growth would double it).
  template <class T>
  static void size_for(std::vector<T>& a, std::size_t n) {
    if (n > a.capacity()) {
      a = std::vector<T>();
      a.reserve(n + n / 32);
    }
    a.resize(n);
  }

  /// One solver: Jacobi iterations on P (p.p or p.p_div, in Pa on entry and exit) with the
  /// velocity recomputed from the base velocity (p.v on entry) and the accumulated P.
  Result solve(StepContext<D>& ctx, bool density, double dt, double warm_scale) {
    auto& p = ctx.particles;
    const std::size_t n = p.n_local;
    std::vector<double>& P = density ? p.p : p.p_div;
    const double update = density ? 1.0 / (dt * dt) : 1.0 / dt;
    const double target = density ? s_.density_error : s_.divergence_error;
    // The base velocity: the density solve's is v_start_ + dt a (the predictor: density_phase()
    // set p.v to it and keeps a and v_start_), the divergence solve's the velocity on entry,
    // kept in v_start_ (free until density_phase()). apply_pressure() forms it.
    if (!density) keep_velocity(p);

    // Warm start where the base velocity compresses (SPlisHSPlasH's warmstart*Solve). The
    // divergence solve's first residual loop also sums the factors alpha_ (one pair loop less
    // per step than a loop of their own; the density solve of the step reuses them).
    if (density)
      residuals(ctx, true, dt);
    else
      residuals</*kFactors=*/true>(ctx, false, dt);
    const double warm = s_.warm_start * warm_scale / s_.rho0;
    for (std::size_t i = 0; i < n; ++i)  // walls 0; wall_pressure() sets those near fluid
      if (p.kind[i] != Kind::Fluid) P[i] = 0.0;
    for (std::size_t fi = 0; fi < fluid_.size(); ++fi) {
      const std::uint32_t i = fluid_[fi];
      P[i] = residual_[fi] > 0.0 ? warm * P[i] : 0.0;
    }
    if (!density) wall_geometry(ctx);  // once per step: the density solve reuses it
    publish_pressure(ctx, P, density);
    apply_pressure(ctx, P, dt, density);
    ExactErrorSum error = residuals(ctx, density, dt);

    Result r;
    const double step = s_.relaxation * update;
    while ((!error.converged(target) || r.iterations < s_.min_iterations) &&
           r.iterations < s_.max_iterations) {
      // The walls' P from the P every particle (local or ghost) had after the last pass, then
      // the fluid's update: one refresh sends both (the walls lag one pass behind the fluid).
      wall_pressure(ctx, P, density);
      for (std::size_t fi = 0; fi < fluid_.size(); ++fi)
        P[fluid_[fi]] += step * alpha_[fi] * residual_[fi];
      ctx.refresh_ghosts({density ? Field::Pressure : Field::DivPressure});
      apply_pressure(ctx, P, dt, density);
      error = residuals(ctx, density, dt);
      ++r.iterations;
    }
    // The density solve's a(P) to p.a: recomputed from the P of the last apply_pressure() (P
    // has not changed since, on any particle), bitwise the a(P) that pass found. One more pair
    // loop per step instead of 24 B per fluid particle kept through both solves (issue 8).
    // (a = (v - v_start) / dt, no pair loop, agrees to rounding, but the tank of
    // DfsphTest.HydrostaticTank is sensitive to rounding: its bottom pressure at t = 0.3 s went
    // from +0.66 % to -2.31 % of hydrostatic with it, docs/method.md "DFSPH"; not kept.)
    if (density)
      for (const std::uint32_t i : fluid_) p.a[i] += pressure_acceleration(p, ctx.neighbours, P, i);
    for (std::size_t i = 0; i < n; ++i) P[i] *= s_.rho0;  // back to Pa
    r.average = error.average();
    r.max = error.max();
    return r;
  }

  /// The fluid's P to the ghosts, then the walls' P (Adami et al. 2012) to the ghosts (the
  /// warm start; the passes fold both into one refresh).
  void publish_pressure(StepContext<D>& ctx, std::vector<double>& P, bool density) {
    const Field field = density ? Field::Pressure : Field::DivPressure;
    ctx.refresh_ghosts({field});  // fluid P, which the walls extrapolate
    wall_pressure(ctx, P, density);
    ctx.refresh_ghosts({field});  // wall P, for the force
  }

  /// P_b = max(0, (sum_f P_f W_bf + g . sum_f (x_b - x_f) W_bf) / sum_f W_bf) over the fluid
  /// neighbours f of each local wall particle b (0 without any), the walls at rest; g only in
  /// the density solver (the divergence solver's P balances no body force). The positions do
  /// not move within a step, so wall_geometry() sums what does not depend on P once per step,
  /// in the divergence solve (the density solve reuses it; once per solve, it was 2 % of a
  /// DFSPH run): the walls with fluid partners, their sum_f W_bf and g . sum_f (x_b - x_f) W_bf.
  /// The divergence solve adds +0 instead of the body term, bitwise the body term it summed
  /// with g = 0 (+0 + -0 is +0).
  void wall_geometry(StepContext<D>& ctx) {
    const auto& p = ctx.particles;
    const auto& nl = ctx.neighbours;
    Vec<D> g;
    for (int a = 0; a < D; ++a) g[a] = s_.gravity[a];
    walls_.clear();
    wall_den_.clear();
    wall_body_.clear();
    wall_start_.assign(1, 0);
    wall_w_.clear();
    std::vector<double> r2, w, dw;
    for (std::size_t b = 0; b < p.n_local; ++b) {
      if (p.kind[b] == Kind::Fluid) continue;
      // W_bf of the wall's fluid partners, as the neighbour list would cache it (the same
      // r^2, SmoothingKernel::values, rounded to PairReal): the list caches no W for DFSPH.
      r2.clear();
      nl.for_each(b, [&](std::uint32_t j, std::size_t) {
        if (p.kind[j] == Kind::Fluid) r2.push_back((p.x[j] - p.x[b]).squaredNorm());
      });
      if (r2.empty()) continue;
      w.resize(r2.size());
      dw.resize(r2.size());
      ctx.kernel.values(r2.data(), w.data(), dw.data(), r2.size());
      double body = 0.0, den = 0.0;
      std::size_t f = 0;
      nl.for_each(b, [&](std::uint32_t j, std::size_t) {
        if (p.kind[j] != Kind::Fluid) return;
        const double wbf = static_cast<double>(static_cast<PairReal>(w[f++]));
        body += g.dot(p.x[b] - p.x[j]) * wbf;
        den += wbf;
      });
      if (den > 0.0) {
        walls_.push_back(static_cast<std::uint32_t>(b));
        wall_den_.push_back(den);
        wall_body_.push_back(body);
        for (const double v : w) wall_w_.push_back(static_cast<PairReal>(v));
        wall_start_.push_back(wall_w_.size());
      }
    }
  }
  void wall_pressure(StepContext<D>& ctx, std::vector<double>& P, bool density) const {
    const auto& p = ctx.particles;
    const auto& nl = ctx.neighbours;
    for (std::size_t w = 0; w < walls_.size(); ++w) {
      const std::uint32_t b = walls_[w];
      double num = 0.0;
      const PairReal* wbf = wall_w_.data() + wall_start_[w];
      nl.for_each(b, [&](std::uint32_t j, std::size_t) {
        if (p.kind[j] == Kind::Fluid) num += P[j] * static_cast<double>(*wbf++);
      });
      P[b] = std::max(0.0, (num + (density ? wall_body_[w] : 0.0)) / wall_den_[w]);
    }
  }

  /// a_i(P) = - sum_j V_j (P_i + P_j) grad W_ij of local fluid particle i.
  Vec<D> pressure_acceleration(const Particles<D>& p, const NeighbourList<D>& nl,
                               const std::vector<double>& P, std::uint32_t i) const {
    const double inv_rho0 = 1.0 / s_.rho0;
    Vec<D> acc = Vec<D>::Zero();
    nl.for_each(i, [&](std::uint32_t j, std::size_t k) {
      acc -= (p.m[j] * inv_rho0 * (P[i] + P[j]) * nl.g(k)) * Vec<D>(p.x[i] - p.x[j]);
    });
    return acc;
  }

  /// v_i = v_base,i + dt a_i(P) (the base: see solve()) for the local fluid; the ghosts'
  /// velocities refreshed. a_i(P) itself is not kept (solve() recomputes the last one).
  void apply_pressure(StepContext<D>& ctx, const std::vector<double>& P, double dt, bool density) {
    auto& p = ctx.particles;
    for (std::size_t fi = 0; fi < fluid_.size(); ++fi) {
      const std::uint32_t i = fluid_[fi];
      const Vec<D> acc = pressure_acceleration(p, ctx.neighbours, P, i);
      // The base velocity (see solve()), bitwise the p.v the predictor wrote.
      const Vec<D> base = density ? Vec<D>(v_start_[fi] + dt * p.a[i]) : v_start_[fi];
      p.v[i] = base + dt * acc;
    }
    ctx.refresh_ghosts({Field::Velocity});
  }

  /// residual_i of every local fluid particle at the current velocities (see the header), and
  /// the global error. With kFactors, the same pair loop also sets alpha_ of every local fluid
  /// particle (0 for a particle without neighbours; see the header).
  template <bool kFactors = false>
  ExactErrorSum residuals(StepContext<D>& ctx, bool density, double dt) {
    const auto& p = ctx.particles;
    const auto& nl = ctx.neighbours;
    const double inv_rho0 = 1.0 / s_.rho0;
    size_for(residual_, fluid_.size());
    if constexpr (kFactors) {
      size_for(alpha_, fluid_.size());
      size_for(near_wall_, fluid_.size());
    }
    ExactErrorSum error;
    for (std::size_t fi = 0; fi < fluid_.size(); ++fi) {
      const std::uint32_t i = fluid_[fi];
      const double Vi = p.m[i] * inv_rho0;
      double div = 0.0, sum_sq = 0.0;
      Vec<D> sum = Vec<D>::Zero();
      [[maybe_unused]] std::uint8_t walled = 0;  // a wall among the pairs (kFactors)
      nl.for_each(i, [&](std::uint32_t j, std::size_t k) {
        const Vec<D> xij = p.x[i] - p.x[j];
        const double vg = p.m[j] * inv_rho0 * nl.g(k);  // V_j grad W_ij = vg x_ij
        // Walls at rest: their v is exactly 0, so v_i - v_b = v_i without a branch per pair.
        div += vg * Vec<D>(p.v[i] - p.v[j]).dot(xij);
        if constexpr (kFactors) {
          sum += vg * xij;
          if (p.kind[j] == Kind::Fluid)
            sum_sq += Vi * p.m[j] * inv_rho0 * (nl.g(k) * nl.g(k)) * xij.squaredNorm();
          else
            walled = 1;
        }
      });
      if constexpr (kFactors) {
        near_wall_[fi] = walled;
        const double denom = sum.squaredNorm() + sum_sq;
        alpha_[fi] = denom > 0.0 ? 1.0 / denom : 0.0;
      }
      double r;
      if (density) {
        r = std::max(p.rho[i] * inv_rho0 + dt * div - 1.0, 0.0);
        error.add(r);
      } else {
        r = nl.count(i) >= s_.min_neighbours ? std::max(div, 0.0) : 0.0;
        error.add(dt * r);
      }
      residual_[fi] = r;
    }
    error.reduce(ctx.comm);
    return error;
  }

  DfsphSettings s_;
  double last_dt_ = 0.0;             ///< the last step taken (0 before the first)
  double last_divergence_dt_ = 0.0;  ///< the dt of the last divergence solve
  double dt_limit_ = std::numeric_limits<double>::infinity();  ///< step_limit() of the last step
  // Valid within a step (particles migrate only between steps): the local fluid particles, and
  // per local fluid particle, indexed by its position fi in fluid_ (the walls need none).
  std::vector<std::uint32_t> fluid_;
  std::vector<double> alpha_, residual_;
  /// Whether the particle has a wall among its pairs this step (set with alpha_): step_limit()
  /// looks for wall partners only there (the search over every fluid particle's pairs was
  /// 2-3 % of a DFSPH run on the 3D dam break).
  std::vector<std::uint8_t> near_wall_;
  std::vector<Vec<D>> v_start_;
  std::vector<std::uint32_t> walls_;          ///< local walls with fluid partners
  std::vector<double> wall_den_, wall_body_;  ///< their sum_f W_bf, g . sum_f x_bf W_bf
  std::vector<std::size_t> wall_start_;       ///< walls_[w]'s W_bf: wall_w_[wall_start_[w]..]
  std::vector<PairReal> wall_w_;              ///< W_bf per fluid partner, in list order
};

/// First phase of a DFSPH step: density, factors, divergence-free solve (corrects v).
template <int D>
class DfsphDivergencePhase : public Phase<D> {
 public:
  explicit DfsphDivergencePhase(std::shared_ptr<DfsphSolver<D>> solver)
      : solver_(std::move(solver)) {}
  std::string name() const override { return "dfsph-divergence"; }
  /// W only in the summation density (summed by the list) and the walls' W_bf (computed once
  /// per step by wall_geometry()): no W per pair.
  bool cached_w() const override { return false; }
  bool summed_density() const override { return true; }
  /// The walls' pressure sums over their fluid partners only (wall_pressure()).
  bool wall_fluid_partners_only() const override { return true; }
  /// Positions fresh, before any force: it corrects the velocities the forces then see.
  Hook hook() const override { return Hook::PreForce; }
  /// The solves send their own fresh P and v to the ghosts (ctx.refresh_ghosts).
  FieldSet reads() const override { return {}; }
  FieldSet fields() const override {
    return {Field::Density, Field::Pressure, Field::DivPressure, Field::Acceleration};
  }
  /// The viscosity after this phase reads the neighbours' density.
  FieldSet refresh_after() const override { return {Field::Density}; }
  void run(StepContext<D>& ctx) override { solver_->divergence_phase(ctx); }
  /// The solver's state between steps (the density phase shares the solver: saved once here).
  std::map<std::string, double> saved_state() const override { return solver_->saved_state(); }
  void restore_state(const std::map<std::string, double>& state) override {
    solver_->restore_state(state);
  }

 private:
  std::shared_ptr<DfsphSolver<D>> solver_;
};

/// Last phase of a DFSPH step: constant-density solve (sets a).
template <int D>
class DfsphDensityPhase : public Phase<D> {
 public:
  explicit DfsphDensityPhase(std::shared_ptr<DfsphSolver<D>> solver) : solver_(std::move(solver)) {}
  std::string name() const override { return "dfsph-density"; }
  /// W only in the summation density (summed by the list) and the walls' W_bf (computed once
  /// per step by wall_geometry()): no W per pair.
  bool cached_w() const override { return false; }
  bool summed_density() const override { return true; }
  bool wall_fluid_partners_only() const override { return true; }
  /// Every non-pressure force of the step known (v* = v + dt a_nonp).
  Hook hook() const override { return Hook::PressureSolve; }
  FieldSet reads() const override { return {}; }
  FieldSet fields() const override {
    return {Field::Density, Field::Pressure, Field::Acceleration};
  }
  void run(StepContext<D>& ctx) override { solver_->density_phase(ctx); }
  /// With the wall force: the step that resolves it (DfsphSettings::wall_range).
  double time_step_limit() const override { return solver_->time_step_limit(); }

 private:
  std::shared_ptr<DfsphSolver<D>> solver_;
};

}  // namespace hybridsph
