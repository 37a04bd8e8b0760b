// Liquid readings of the paper's hybrid model (issue 7; docs/method.md, "Liquid readings"),
// built by the hybrid room (method.cpp) from method.reading.
//
// The paper's reading (hybrid.hpp: the pair potential carries the pressure) is a Cauchy elastic
// solid: a pair force that depends on pair distance only has a shear modulus tied to its bulk
// modulus (measured in docs/method.md, "Liquid readings"). A liquid needs the bulk part of
// the pressure force to depend on density, or to come from a density constraint. The two
// readings here keep the rest of the paper:
//
//   eos         p = K (rho~ / rho0 - 1), K = rho0 c0^2, on the displacement density (16)/(19),
//               with the symmetric SPH pressure force (Monaghan 1992; as WCSPH, Becker &
//               Teschner 2007); the pair potential (10)-(11) kept only as
//                 - a short-range core: its repulsive branch, inside its minimum, with the
//                   length unit chosen so that the minimum sits at `core` dx (below the rest
//                   spacing: it never acts at rest), and
//                 - cohesion: its attractive branch, scaled so that the surface tension of the
//                   model (Kirkwood-Buff integral over a flat interface) is the material's
//                   (the pairwise cohesion of Tartakovsky & Meakin 2005 and Akinci et al. 2013);
//               the clamp (Algorithm 1) on the core's contact distance, with its heat; and the
//               damped viscosity (20)-(21) when the case names it.
//   projection  the clamp grown into a unilateral density constraint C_i = rho*_i / rho0 - 1 <= eta
//               on the density at the positions the step reaches, solved by Jacobi projection
//               with the local Lagrange-multiplier denominator of position-based fluids
//               (Macklin & Mueller 2013, eqs. 8-12), written as a pressure so that the symmetric
//               force keeps momentum (as in PCISPH, Solenthaler & Pajarola 2009, and DFSPH,
//               Bender & Koschier 2015); walls by Adami, Hu & Adams (2012)'s pressure; the
//               potential as cohesion only; the work the constraint removes booked as heat.
#pragma once

#include "hybridsph/phase.hpp"
#include "methods/hybrid/method.hpp"  // HybridParams, which phases.hpp uses
#include "methods/hybrid/phases.hpp"
#include "methods/hybrid/potential.hpp"
#include "methods/shared/boundary.hpp"
#include "methods/shared/newmark.hpp"

#include <mpi.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace hybridsph {

/// The paper's pair potential cut into a short-range core and a cohesion of surface-tension
/// strength (eos and projection readings). Built on the paper's calibration (HybridModel): the
/// same shape (10)-(11), the same force scale F0.
struct LiquidPairs {
  hybrid::PotentialShape shape{};  ///< the calibrated shape (10)-(11), potential units
  bool use_core = true;
  bool clamp = true;
  double F0 = 0.0;           ///< force scale of the calibration [N, N/m]
  double l = 0.0;            ///< the calibration's length unit [m] (cohesion)
  double lc = 0.0;           ///< the core's length unit [m]: zero-force distance R0 at r_core
  double r_core = 0.0;       ///< core contact distance [m]: the core acts only for R < r_core
  double xi = 0.0;           ///< clamp distance [m]: r_core (1 - eta)^(1/D)
  double force_c = 0.0;      ///< the core force at xi (the clamp's cap F_C)
  double R0 = 0.0;           ///< zero-force distance of the shape [potential units]
  double support = 0.0;      ///< cut-off [m]
  double kappa = 0.0;        ///< cohesion / calibrated potential
  double gamma_paper = 0.0;  ///< surface tension of the uncut calibrated potential [N/m]

  LiquidPairs(const HybridModel& model, int dim, double dx, double core_over_dx,
              double surface_tension, double eta, bool with_core, bool with_clamp)
      : shape(model.cal.shape), use_core(with_core), clamp(with_clamp && with_core) {
    F0 = model.scale.force_scale;
    l = model.scale.length_unit;
    R0 = model.cal.zero_force_distance;
    support = shape.h * l;
    r_core = core_over_dx * dx;
    lc = r_core / R0;
    xi = r_core * std::pow(1.0 - eta, 1.0 / dim);
    force_c = F0 * hybrid::force(xi / lc, shape);
    // Surface tension of a flat interface of the rest density n = 1/dx^D with a step profile,
    // gamma = -(n^2 / 4) int d^D r u(r) |r_z| (Kirkwood & Buff 1949, pair correlation 1):
    // 2D -n^2 int r^2 u dr, 3D -(pi n^2 / 2) int r^3 u dr, u the cohesive branch's energy.
    if (dim >= 2 && surface_tension > 0.0) {
      const double n = 1.0 / std::pow(dx, dim);
      const int steps = 4000;
      double integral = 0.0;
      for (int k = 0; k < steps; ++k) {
        const double r = (k + 0.5) * support / steps;
        const double u = cohesion_energy_unit(r);
        integral += (dim == 2 ? r * r : r * r * r) * u * (support / steps);
      }
      gamma_paper = dim == 2 ? -n * n * integral : -0.5 * std::numbers::pi * n * n * integral;
      kappa = gamma_paper > 0.0 ? surface_tension / gamma_paper : 0.0;
    }
  }
  /// The calibrated potential's energy restricted to its cohesive branch (kappa = 1): U(R) for
  /// R beyond the minimum, U(R0) inside it (no force there).
  double cohesion_energy_unit(double R) const {
    if (R >= support) return 0.0;
    const double Rp = std::max(R / l, R0);
    return F0 * l * hybrid::pair_energy(Rp, shape);
  }
  double core_force(double R) const {
    if (!use_core || R >= r_core) return 0.0;
    if (clamp && R < xi) return force_c;
    const double Rp = R / lc;
    if (Rp <= hybrid::core_radius(shape))
      throw std::runtime_error(
          "hybrid (eos): two particles reached the hard core of the potential; reduce time.cfl");
    return std::max(0.0, F0 * hybrid::force(Rp, shape));
  }
  double core_energy(double R) const {
    if (!use_core || R >= r_core) return 0.0;
    const double U0 = hybrid::pair_energy(R0, shape);
    if (clamp && R < xi)
      return F0 * lc * (hybrid::pair_energy(xi / lc, shape) - U0) + force_c * (xi - R);
    return F0 * lc * (hybrid::pair_energy(R / lc, shape) - U0);
  }
  double cohesion_force(double R) const {
    if (kappa == 0.0 || R >= support || R <= R0 * l) return 0.0;
    return kappa * F0 * hybrid::force(R / l, shape);  // < 0: attractive
  }
  double force(double R) const { return core_force(R) + cohesion_force(R); }
  double energy(double R) const { return core_energy(R) + kappa * cohesion_energy_unit(R); }
};

/// The pair forces of the liquid readings: a_i += sum_j F(R_ij) e_ij / m_i with F the core
/// plus the cohesion (LiquidPairs), fluid and walls alike (the walls' cohesion is wetting).
template <int D>
class LiquidPairForce : public Phase<D> {
 public:
  explicit LiquidPairForce(std::shared_ptr<const LiquidPairs> pairs) : pairs_(std::move(pairs)) {}
  std::string name() const override { return pairs_->use_core ? "core+cohesion" : "cohesion"; }
  bool wall_neighbours() const override { return false; }  // fluid i only
  bool cached_w() const override { return false; }
  bool cached_g() const override { return false; }
  FieldSet fields() const override { return {Field::Acceleration}; }
  void run(StepContext<D>& ctx) override {
    auto& p = ctx.particles;
    const auto& nl = ctx.neighbours;
    energy_ = 0.0;
    for (std::size_t i = 0; i < p.n_local; ++i) {
      if (p.kind[i] != Kind::Fluid) continue;
      Vec<D> force = Vec<D>::Zero();
      nl.for_each(i, [&](std::uint32_t j, std::size_t) {
        const Vec<D> rij = p.x[i] - p.x[j];
        const double R = rij.norm();
        if (R <= 0.0) return;
        const double f = pairs_->force(R);
        if (f != 0.0) force += (f / R) * rij;
        energy_ += (p.kind[j] == Kind::Fluid ? 0.5 : 1.0) * pairs_->energy(R);
      });
      p.a[i] += force / p.m[i];
    }
  }
  double potential_energy() const override { return energy_; }

 private:
  std::shared_ptr<const LiquidPairs> pairs_;
  double energy_ = 0.0;
};

/// eos reading: the density (16) at the positions moved by the Newmark displacement (19), with
/// a_(n+1), not known before the pressure, predicted by a_n (dr = v dt + a_n dt^2 / 2 for any
/// beta1, as the gas flavour does), and the pressure p = K (rho / rho0 - 1), K = rho0 c0^2,
/// negative values set to 0 (a free surface carries no tension; cohesion is the potential's).
///
/// The displacement lives in p.a_prev, in place of the a_n it is made from (issue 8: no
/// displacement array, 24 B per particle, walls and ghosts included): a_n is read by nothing
/// else of the step, and the stepper's integrate() writes the step's a there before anything
/// reads a_prev again (the next step, a migration, a checkpoint). So for the rest of the step
/// a_prev holds dr (0 for walls), on the ghosts too.
template <int D>
class EosDisplacementPressure : public Phase<D> {
 public:
  EosDisplacementPressure(double rho0, double K, double beta1)
      : rho0_(rho0), K_(K), beta1_(beta1) {}
  std::string name() const override { return "density(newmark)+eos"; }
  /// A wall's density (its own list) is read by no phase of the eos reading (the pressure
  /// force and the viscosity give a wall the fluid particle's values); the kernel is
  /// evaluated at the displaced positions, not cached.
  bool wall_neighbours() const override { return false; }
  bool cached_w() const override { return false; }
  bool cached_g() const override { return false; }
  FieldSet fields() const override {
    return {Field::Density, Field::Pressure, Field::AccelPrev, Field::Acceleration};
  }
  FieldSet refresh_after() const override { return {Field::Density, Field::Pressure}; }
  void run(StepContext<D>& ctx) override {
    auto& p = ctx.particles;
    std::vector<Vec<D>>& dr = p.a_prev;  // a_n in, dr out (see above)
    for (std::size_t i = 0; i < p.n_local; ++i)
      dr[i] = p.kind[i] == Kind::Fluid
                  ? hybrid::newmark_displacement(p.v[i], dr[i], dr[i], ctx.dt, beta1_)
                  : Vec<D>::Zero();
    ctx.refresh_ghosts({Field::AccelPrev});
    const auto& W = ctx.kernel;
    const auto& nl = ctx.neighbours;
    const double w0 = W.W(0.0);
    for (std::size_t i = 0; i < p.n_local; ++i) {
      const Vec<D> yi = p.x[i] + dr[i];
      double rho = p.m[i] * w0;
      nl.for_each(i, [&](std::uint32_t j, std::size_t) {
        rho += p.m[j] * W.W((yi - p.x[j] - dr[j]).norm());
      });
      p.rho[i] = rho;
      p.p[i] = p.kind[i] == Kind::Fluid ? std::max(0.0, K_ * (rho / rho0_ - 1.0)) : 0.0;
    }
  }

 private:
  double rho0_, K_, beta1_;
};

struct ProjectionSettings {
  double rho0 = 1000.0;
  double eta = 0.01;  ///< the constraint: (rho* - rho0) / rho0 <= eta
  int min_iterations = 2;
  int max_iterations = 50;
  double omega = 0.5;  ///< Jacobi under-relaxation (Macklin & Mueller 2013 use a relaxation eps)
  std::array<double, 3> gravity{0.0, 0.0, 0.0};
};

/// projection reading: runs after every other force. Each pass predicts x* = x + dt (v + dt a)
/// (the stepper's own update), the density rho*_i = sum_j m_j W(x*_i - x*_j) ((16) at the
/// displacement of the step), and raises the pressure of every compressed particle by the
/// Newton step of its constraint C_i = rho*_i / rho0 - 1:
///     p_i <- max(0, p_i + omega rho0 C_i / (dt^2 G_i)),
///     G_i = |sum_j (m_j / rho0) grad W_ij|^2 + sum_(j fluid) |(m_j / rho0) grad W_ij|^2
/// (Macklin & Mueller 2013's lambda_i = -C_i / sum_k |grad_k C_i|^2, as a pressure
/// p = -rho0 lambda / dt^2 so that a_i = -sum_j m_j (p_i + p_j) / rho0^2 grad W_ij is their
/// position correction over dt^2), until max C <= eta on all ranks. Heat: the work the
/// constraint force does over the step, -m_i a_c,i . dt v_(n+1),i, is booked as internal
/// energy (it stops approaching particles: removed kinetic energy). The fraction of particles
/// with an active constraint (p > 0) is published as clamp_fraction: it is the clamp grown up.
template <int D>
class ProjectionPressure : public Phase<D> {
 public:
  explicit ProjectionPressure(const ProjectionSettings& s) : s_(s) {}
  std::string name() const override { return "projection"; }
  bool cached_w() const override { return false; }  // reads no cached kernel value
  bool cached_g() const override { return false; }
  Hook hook() const override { return Hook::PressureSolve; }
  FieldSet reads() const override { return {}; }
  FieldSet fields() const override {
    return {Field::Density, Field::Pressure, Field::Displacement, Field::Acceleration,
            Field::Energy};
  }
  void run(StepContext<D>& ctx) override {
    auto& p = ctx.particles;
    const std::size_t n = p.n_local;
    const double dt = ctx.dt;
    if (!ctx.step_follows) {  // the final evaluation (no step follows): see PCISPH
      for (std::size_t i = 0; i < n; ++i) p.rho[i] = density_at(p, ctx, i, false);
      return;
    }
    a_nonp_.assign(p.a.begin(), p.a.begin() + static_cast<std::ptrdiff_t>(n));
    a_pres_.assign(n, Vec<D>::Zero());
    G_.assign(n, 0.0);
    const double inv_rho0 = 1.0 / s_.rho0;
    for (std::size_t i = 0; i < n; ++i) {
      p.p[i] = 0.0;
      if (p.kind[i] != Kind::Fluid) continue;
      Vec<D> sum = Vec<D>::Zero();
      double sq = 0.0;
      ctx.neighbours.for_each(i, [&](std::uint32_t j, std::size_t) {
        const Vec<D> xij = p.x[i] - p.x[j];
        const double r = xij.norm();
        if (r <= 0.0) return;
        const Vec<D> g = (p.m[j] * inv_rho0) * ctx.kernel.gradW(xij, r);
        sum += g;
        if (p.kind[j] == Kind::Fluid) sq += g.squaredNorm();
      });
      G_[i] = sum.squaredNorm() + sq;
    }
    int iterations = 0;
    double error = std::numeric_limits<double>::infinity();
    while ((error > s_.eta || iterations < s_.min_iterations) && iterations < s_.max_iterations) {
      for (std::size_t i = 0; i < n; ++i)
        p.dr[i] = p.kind[i] == Kind::Fluid ? Vec<D>(dt * (p.v[i] + dt * (a_nonp_[i] + a_pres_[i])))
                                           : Vec<D>::Zero();
      ctx.refresh_ghosts({Field::Displacement});
      error = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        if (p.kind[i] != Kind::Fluid) continue;
        const double C = density_at(p, ctx, i, true) * inv_rho0 - 1.0;
        error = std::max(error, C);
        if (G_[i] > 0.0)
          p.p[i] = std::max(0.0, p.p[i] + s_.omega * s_.rho0 * C / (dt * dt * G_[i]));
      }
      MPI_Allreduce(MPI_IN_PLACE, &error, 1, MPI_DOUBLE, MPI_MAX, ctx.comm);
      ctx.refresh_ghosts({Field::Pressure});
      wall_pressure(p, ctx);
      ctx.refresh_ghosts({Field::Pressure});
      pressure_acceleration(p, ctx);
      ++iterations;
    }
    double heat = 0.0, active = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      p.rho[i] = density_at(p, ctx, i, false);
      if (p.kind[i] != Kind::Fluid) continue;
      p.a[i] = a_nonp_[i] + a_pres_[i];
      const Vec<D> v_next = p.v[i] + dt * p.a[i];
      const double q = -p.m[i] * a_pres_[i].dot(dt * v_next);
      p.u[i] += q / p.m[i];
      heat += q;
      if (p.p[i] > 0.0) active += 1.0;
    }
    ctx.counters.max["projection_iterations"] = iterations;
    ctx.counters.sum["projection_passes"] = iterations / static_cast<double>(mpi_size(ctx.comm));
    ctx.counters.max["projection_density_error"] = error;
    ctx.counters.sum["projection_heat"] = heat;
    ctx.counters.sum["clamp_fraction"] = fluid_fraction(active, ctx.fluid);
  }

 private:
  static int mpi_size(MPI_Comm comm) {
    int size = 1;
    MPI_Comm_size(comm, &size);
    return size;
  }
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
  void pressure_acceleration(const Particles<D>& p, const StepContext<D>& ctx) {
    symmetric_pressure_acceleration(p, ctx.neighbours, ctx.kernel, s_.rho0, a_pres_);
  }

  ProjectionSettings s_;
  std::vector<Vec<D>> a_nonp_, a_pres_;
  std::vector<double> G_;
};

}  // namespace hybridsph
