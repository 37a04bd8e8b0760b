// Predictive-corrective incompressible SPH (Solenthaler & Pajarola 2009, "Predictive-
// Corrective Incompressible SPH", ACM TOG 28(3), 40).
//
// Each step, with the non-pressure accelerations already in `a` (the pipeline runs viscosity
// and gravity before this phase), the pressure is found by a predictor-corrector loop
// (the paper's Algorithm 1):
//   1. predict v*_i = v_i + dt (a_nonp,i + a_p,i) and x*_i = x_i + dt v*_i (exactly the
//      symplectic-Euler update of the stepper, so the prediction is the step itself);
//   2. predict the density rho*_i = sum_j m_j W(x*_i - x*_j) at the predicted positions;
//   3. correct the pressure p_i += delta (rho*_i - rho0), clamped at p_i >= 0 (free surface);
//   4. recompute the pressure acceleration a_p,i from p;
// until the largest compression (rho*_i - rho0) / rho0 over all fluid on all ranks is below
// the target (and at least min_iterations, at most max_iterations passes were made).
//
// delta (the paper's pressure scaling factor) comes from a prototype particle with a full
// neighbourhood on the rest lattice: delta = 1 / (beta (|sum_j grad W_ij|^2 +
// sum_j |grad W_ij|^2)), beta = 2 (dt m / rho0)^2. Its geometric part is computed once; beta
// scales with the step's dt, which the stepper knows before the phases run. Each step starts
// from p = 0 as in the paper: warm-starting from the last step's pressure makes the few
// corrector passes act as an integral controller and a tank at rest rings (measured).
//
// The pressure force is the symmetric one, a_p,i = -sum_j m_j (p_i + p_j) / rho0^2 grad W_ij,
// with rho_i ~ rho_j ~ rho0 as in the derivation of delta. Boundary particles enter the
// density with their (Akinci et al. 2012) mass and the force with the pressure of Adami, Hu &
// Adams (2012, JCP 231, 7057), extrapolated from the fluid around them:
//   p_b = (sum_f p_f W_bf + rho0 g . sum_f (x_b - x_f) W_bf) / sum_f W_bf,
// recomputed after every correction. Why not mirroring (p_b = p_i, as SymmetricPressureForce
// does): a fluid particle next to a wall whose summation density falls below rho0 gets
// p_i = 0 from the free-surface clamp, so the mirrored wall stops pushing while its neighbours'
// pressure still drives it into the wall; in a 2D tank at rest the bottom layer then rattles
// with growing amplitude (about 1 m/s within 0.05 s, measured), with the extrapolated wall
// pressure it settles to hydrostatic.
//
// Determinism: sums run over each particle's neighbour list in order and write only into that
// particle; the predicted displacements and pressures reach the ghosts through
// ctx.refresh_ghosts, and the global error through an MPI_Allreduce (MAX, exact), so every
// rank count iterates the same number of times and gives bitwise the same result.
#pragma once

#include "hybridsph/phase.hpp"
#include "methods/shared/boundary.hpp"

#include <mpi.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

namespace hybridsph {

struct PcisphSettings {
  double rho0 = 1000.0;
  double density_error = 0.01;  ///< target max (rho* - rho0) / rho0
  int min_iterations = 3;
  int max_iterations = 50;
  double mass = 0.0;                             ///< fluid particle mass (of the prototype)
  double dx = 0.0;                               ///< rest lattice spacing (of the prototype)
  std::array<double, 3> gravity{0.0, 0.0, 0.0};  ///< body acceleration (wall pressure)
};

template <int D>
class PcisphPressure : public Phase<D> {
 public:
  PcisphPressure(const PcisphSettings& s, const SmoothingKernel<D>& kernel)
      : s_(s), grad_sum_(prototype_gradient_sum(kernel, s.dx)) {}

  std::string name() const override { return "pcisph"; }
  /// The predictor needs every non-pressure force of the step (the paper's Algorithm 1).
  Hook hook() const override { return Hook::PressureSolve; }
  /// wall_pressure() sums over each wall particle's fluid neighbours; the kernel is evaluated
  /// at the predicted positions, never read from the cache.
  bool wall_neighbours() const override { return true; }
  /// The walls' pressure sums over their fluid partners only (extrapolated_wall_pressure).
  bool wall_fluid_partners_only() const override { return true; }
  bool cached_w() const override { return false; }
  bool cached_g() const override { return false; }
  /// The loop sends its own fresh p and x* - x to the ghosts (ctx.refresh_ghosts); the values
  /// a halo build would carry are stale, so none are declared here.
  FieldSet reads() const override { return {}; }
  FieldSet fields() const override {
    return {Field::Density, Field::Pressure, Field::Displacement, Field::Acceleration};
  }

  /// The paper's pressure scaling factor delta for a step dt.
  double delta(double dt) const {
    const double beta = 2.0 * std::pow(dt * s_.mass / s_.rho0, 2);
    return 1.0 / (beta * grad_sum_);
  }

  void run(StepContext<D>& ctx) override {
    auto& p = ctx.particles;
    const std::size_t n = p.n_local;
    const double dt = ctx.dt;
    // The final evaluation of a run (no step follows) keeps the pressure of the last step and
    // only recomputes the density, for output and diagnostics.
    if (!ctx.step_follows) {
      evaluate_only(ctx);
      return;
    }
    const double d = delta(dt);
    // p.a holds the non-pressure acceleration throughout the loop. The pressure acceleration
    // a_p (step 4 of the last pass) is not kept: each pass computes it from the pressure the
    // last pass left (a_p = 0 in the first), as the particle's prediction needs it, and the
    // end adds it to p.a. The same sums of the same values as keeping it (24 B per particle).
    for (std::size_t i = 0; i < n; ++i) p.p[i] = 0.0;  // the paper's start (see the header)

    int iterations = 0;
    double error = std::numeric_limits<double>::infinity();
    while ((error > s_.density_error || iterations < s_.min_iterations) &&
           iterations < s_.max_iterations) {
      // 1. (with 4. of the last pass) Predicted displacement x* - x; boundary particles stay
      // where they are.
      for (std::size_t i = 0; i < n; ++i) {
        if (p.kind[i] != Kind::Fluid) {
          p.dr[i] = Vec<D>::Zero();
          continue;
        }
        const Vec<D> a_pres = iterations > 0 ? pressure_acceleration(p, ctx, i) : Vec<D>::Zero();
        p.dr[i] = dt * (p.v[i] + dt * (p.a[i] + a_pres));
      }
      ctx.refresh_ghosts({Field::Displacement});

      // 2.-3. Predicted density, its error and the pressure correction.
      error = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        if (p.kind[i] != Kind::Fluid) continue;
        const double rho_star = density_at(p, ctx, i, /*predicted=*/true);
        error = std::max(error, (rho_star - s_.rho0) / s_.rho0);
        p.p[i] = std::max(0.0, p.p[i] + d * (rho_star - s_.rho0));
      }
      MPI_Allreduce(MPI_IN_PLACE, &error, 1, MPI_DOUBLE, MPI_MAX, ctx.comm);
      ctx.refresh_ghosts({Field::Pressure});  // fluid p, which the walls extrapolate
      wall_pressure(p, ctx);
      ctx.refresh_ghosts({Field::Pressure});  // wall p, for the force
      // 4. The pressure acceleration at the current positions: in the next pass's 1. or below.
      ++iterations;
    }

    for (std::size_t i = 0; i < n; ++i) {
      if (p.kind[i] == Kind::Fluid) p.a[i] += pressure_acceleration(p, ctx, i);
      p.rho[i] = density_at(p, ctx, i, /*predicted=*/false);  // output: rho at x
    }
    ctx.counters.max["pcisph_iterations"] = iterations;
    ctx.counters.max["pcisph_density_error"] = error;
  }

 private:
  /// The final evaluation (no step follows): the density at x for output and diagnostics, the
  /// pressure of the last step kept. No counters: they describe the steps' corrector loops.
  void evaluate_only(StepContext<D>& ctx) {
    auto& p = ctx.particles;
    for (std::size_t i = 0; i < p.n_local; ++i) p.rho[i] = density_at(p, ctx, i, false);
  }

  /// |sum_j grad W_0j|^2 + sum_j |grad W_0j|^2 for a particle at a site of the rest lattice of
  /// spacing dx with every site within the support filled (the first term is zero by symmetry).
  static double prototype_gradient_sum(const SmoothingKernel<D>& W, double dx) {
    const double H = W.support();
    const int reach = static_cast<int>(std::ceil(H / dx));
    Vec<D> sum = Vec<D>::Zero();
    double sum_sq = 0.0;
    std::array<int, D> k;
    k.fill(-reach);
    for (;;) {
      Vec<D> x;
      for (int a = 0; a < D; ++a) x[a] = k[a] * dx;
      const double r = x.norm();
      if (r > 0.0 && r < H) {
        const Vec<D> g = W.gradW(Vec<D>(-x), r);  // grad_0 W(x_0 - x_j), x_0 = 0
        sum += g;
        sum_sq += g.squaredNorm();
      }
      int a = 0;
      while (a < D && ++k[a] > reach) k[a++] = -reach;
      if (a == D) break;
    }
    return sum.squaredNorm() + sum_sq;
  }

  /// rho_i = sum_j m_j W_ij (i included), at x or at the predicted positions x + dr.
  double density_at(const Particles<D>& p, const StepContext<D>& ctx, std::size_t i,
                    bool predicted) const {
    double sum = p.m[i] * ctx.kernel.W(0.0);
    ctx.neighbours.for_each(i, [&](std::uint32_t j, std::size_t) {
      const Vec<D> xij =
          predicted ? Vec<D>(p.x[i] + p.dr[i] - p.x[j] - p.dr[j]) : Vec<D>(p.x[i] - p.x[j]);
      sum += p.m[j] * ctx.kernel.W(xij.norm());
    });
    return sum;
  }

  void wall_pressure(Particles<D>& p, const StepContext<D>& ctx) const {
    Vec<D> g;
    for (int a = 0; a < D; ++a) g[a] = s_.gravity[a];
    extrapolated_wall_pressure(p, ctx.neighbours, ctx.kernel, s_.rho0, g);
  }
  Vec<D> pressure_acceleration(const Particles<D>& p, const StepContext<D>& ctx,
                               std::size_t i) const {
    return symmetric_pressure_acceleration(p, ctx.neighbours, ctx.kernel, s_.rho0, i);
  }

  PcisphSettings s_;
  double grad_sum_;
};

}  // namespace hybridsph
