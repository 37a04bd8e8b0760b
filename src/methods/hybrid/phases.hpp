// The hybrid SPH / pressure-potential method (paper section 4), one phase per step of it:
//   PotentialPressure      pass 1 of Algorithm 1: the pair force (11) from the potential (10),
//                          capped at F_C (12) for pairs closer than xi, and the virial pressure
//   IncompressibilityClamp pass 2 of Algorithm 1: pairs closer than xi are put back at xi
//                          (mass-weighted, Jacobi), the removed pair energy becomes heat (15)
//   DisplacementDensity    (16) with the Newmark displacement (19)
// The damped viscosity (20)-(21) is shared with the other methods: methods/shared/viscosity.hpp.
// docs/method.md gives each equation as implemented and the readings chosen.
#pragma once

#include "hybridsph/phase.hpp"
#include "methods/hybrid/potential.hpp"
#include "methods/shared/newmark.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

namespace hybridsph {

/// What the hybrid phases share: the calibrated potential and its physical units.
struct HybridModel {
  hybrid::Calibration cal;
  hybrid::PhysicalScale scale;
  double nearest = 0.0;  ///< rest nearest-neighbour distance [m] of the fluid lattice
  double rho0 = 0.0;
  double xi = 0.0;       ///< clamp distance [m]
  double force_c = 0.0;  ///< F_C [N (3D), N/m (2D), N/m^2 (1D)]
  bool clamp = true;

  /// Calibrated on the lattice the fluid is filled on (docs/method.md, open points 1 and 2).
  HybridModel(int dim, double support_over_dx, double dx, double rho0_, double c0,
              const HybridParams& params, LatticeKind lattice)
      : cal(hybrid::calibrate(
            dim, support_over_dx, params,
            lattice == LatticeKind::Cubic ? hybrid::Lattice::Cubic : hybrid::Lattice::ClosePacked)),
        scale(hybrid::physical_scale(cal, dim, dx, rho0_, c0)),
        rho0(rho0_),
        clamp(params.clamp) {
    nearest = cal.nearest_over_dx * dx;
    xi = cal.xi * scale.length_unit;
    force_c = scale.force_scale * cal.force_at_xi;
  }
  /// Radial pair force [physical] at distance R [m], positive = repulsive; capped at F_C
  /// inside xi when the clamp is on (pass 1 of Algorithm 1: |F_p| > |F_C| -> F_p = F_C).
  double force(double R) const {
    if (clamp && R < xi) return force_c;
    const double Rp = R / scale.length_unit;
    if (Rp <= hybrid::core_radius(cal.shape))
      throw std::runtime_error(
          "hybrid: two particles reached the hard core of the potential (clamp off); reduce "
          "time.dt or time.cfl, or set method.clamp: true");
    return scale.force_scale * hybrid::force(Rp, cal.shape);
  }
  /// Pair energy consistent with force(): U(R) outside xi; inside xi, where the force is
  /// capped at F_C, its linear continuation U(xi) + F_C (xi - R), finite down to R = 0.
  double energy(double R) const {
    const double l = scale.length_unit;
    if (clamp && R < xi)
      return scale.energy_scale * hybrid::pair_energy(xi / l, cal.shape) + force_c * (xi - R);
    return scale.energy_scale * hybrid::pair_energy(R / l, cal.shape);
  }
};

/// Pass 1: a_i += sum_j F(R_ij) e_ij / m_i, e_ij = (x_i - x_j) / R_ij, over fluid and
/// boundary particles alike (the force does not depend on density or on the neighbour count).
/// Writes the virial pressure p_i = rho0 / (2 D m_i) sum_j F(R_ij) R_ij as the pressure field.
template <int D>
class PotentialPressure : public Phase<D> {
 public:
  explicit PotentialPressure(std::shared_ptr<const HybridModel> model)
      : owned_(std::move(model)), model_(*owned_) {}
  std::string name() const override { return "potential"; }
  bool cached_w() const override { return false; }  // reads no cached kernel value
  bool cached_g() const override { return false; }
  FieldSet fields() const override { return {Field::Acceleration, Field::Pressure}; }
  void run(StepContext<D>& ctx) override {
    auto& p = ctx.particles;
    const auto& nl = ctx.neighbours;
    energy_ = 0.0;
    for (std::size_t i = 0; i < p.n_local; ++i) {
      if (p.kind[i] != Kind::Fluid) continue;
      Vec<D> force = Vec<D>::Zero();
      double virial = 0.0;
      nl.for_each(i, [&](std::uint32_t j, std::size_t) {
        const Vec<D> rij = p.x[i] - p.x[j];
        const double R = rij.norm();
        const double f = model_.force(R);
        force += (f / R) * rij;
        virial += f * R;
        // Each fluid-fluid pair is seen from both ends: half its energy here. A wall particle
        // never runs this loop, so the fluid end carries the whole pair.
        energy_ += (p.kind[j] == Kind::Fluid ? 0.5 : 1.0) * model_.energy(R);
      });
      p.a[i] += force / p.m[i];
      p.p[i] = model_.rho0 * virial / (2.0 * D * p.m[i]);
    }
  }
  double potential_energy() const override { return energy_; }

 private:
  std::shared_ptr<const HybridModel> owned_;
  const HybridModel& model_;
  double energy_ = 0.0;
};

/// Pass 2 of Algorithm 1: every pair closer than xi is put back at xi, and its dynamics is
/// rectified: the relative velocity with which it approaches along the line of centres is
/// removed (an inelastic correction, docs/method.md open point 5). Each particle moves by its
/// mass-weighted share of xi - R and of that velocity (a wall does not move: the fluid particle
/// takes it all), accumulated over its pairs and applied after the loop (Jacobi), so the result
/// depends neither on particle order nor on rank count, and momentum is conserved. The energy
/// the correction removes becomes internal energy (docs/method.md on eq. 15): the kinetic
/// energy of the stopped approach, mu v_n^2 / 2 per pair (exact), and the work of the forces
/// of pass 1 and gravity over each particle's jump, m_i (a_i + g) . dx_i (to first order in
/// the jump; it is what the jump takes from the pair potential and gravity together, and can
/// be negative when a jump lifts a particle against gravity).
template <int D>
class IncompressibilityClamp : public Phase<D> {
 public:
  IncompressibilityClamp(std::shared_ptr<const HybridModel> model, const Vec<D>& gravity)
      : owned_(std::move(model)), model_(*owned_), gravity_(gravity) {}
  std::string name() const override { return "clamp"; }
  bool wall_neighbours() const override { return false; }  // fluid i only
  bool cached_w() const override { return false; }
  bool cached_g() const override { return false; }
  FieldSet fields() const override { return {Field::Energy, Field::Clamped}; }
  /// The moved positions and velocities must reach the ghosts before later phases read them.
  FieldSet refresh_after() const override { return {Field::Position, Field::Velocity}; }
  void run(StepContext<D>& ctx) override {
    auto& p = ctx.particles;
    const auto& nl = ctx.neighbours;
    const double xi = model_.xi;
    jumps_.clear();
    double pairs = 0.0, particles = 0.0, jump_heat = 0.0, stop_heat = 0.0, max_compression = 0.0;
    for (std::size_t i = 0; i < p.n_local; ++i) {
      p.clamped[i] = 0.0;
      if (p.kind[i] != Kind::Fluid) continue;
      Vec<D> dxi = Vec<D>::Zero(), dvi = Vec<D>::Zero();
      nl.for_each(i, [&](std::uint32_t j, std::size_t) {
        const Vec<D> rij = p.x[i] - p.x[j];
        const double R = rij.norm();
        max_compression = std::max(max_compression, 1.0 - R / model_.nearest);
        if (R >= xi) return;
        const bool wall = p.kind[j] != Kind::Fluid;
        // i's share of the pair's correction: all of it against a wall, m_j / (m_i + m_j)
        // otherwise; i's share of the heat: all of it against a wall, half otherwise.
        const double share = wall ? 1.0 : p.m[j] / (p.m[i] + p.m[j]);
        const double mu = wall ? p.m[i] : p.m[i] * p.m[j] / (p.m[i] + p.m[j]);
        const double heat_share = wall ? 1.0 : 0.5;
        const Vec<D> e = rij / R;  // from j to i
        dxi += (share * (xi - R)) * e;
        const Vec<D> vij = wall ? p.v[i] : Vec<D>(p.v[i] - p.v[j]);
        const double vn = vij.dot(e);  // < 0: approaching
        double dq_stop = 0.0;
        if (vn < 0.0) {
          dvi -= (share * vn) * e;
          dq_stop = heat_share * 0.5 * mu * vn * vn;
        }
        p.u[i] += dq_stop / p.m[i];
        p.clamped[i] += 1.0;
        stop_heat += dq_stop;
        pairs += wall ? 1.0 : 0.5;
      });
      if (p.clamped[i] > 0) {
        particles += 1.0;
        jumps_.push_back({static_cast<std::uint32_t>(i), dxi, dvi});
      }
    }
    // The jumps' work: from the pair potential (booked against E_pot, which pass 1 measured
    // before the jumps) and from gravity (E_grav is measured after them).
    double pair_work = 0.0;
    for (const Jump& jump : jumps_) {  // in local order, as clamped
      const std::uint32_t i = jump.i;
      const double w_pair = p.m[i] * p.a[i].dot(jump.dx);
      const double w = w_pair + p.m[i] * gravity_.dot(jump.dx);
      p.u[i] += w / p.m[i];
      pair_work += w_pair;
      jump_heat += w;
      p.x[i] += jump.dx;
      p.v[i] += jump.dv;
    }
    pair_work_ = pair_work;
    ctx.counters.sum["clamp_pairs"] = pairs;
    ctx.counters.sum["clamp_particles"] = particles;
    ctx.counters.sum["clamp_fraction"] = fluid_fraction(particles, ctx.fluid);
    ctx.counters.sum["clamp_heat"] = jump_heat + stop_heat;
    ctx.counters.max["clamp_max_pair_compression"] = max_compression;
  }
  /// The pair energy this step's jumps removed is counted as heat, but the potential phase
  /// measured it before the jumps: the budget subtracts it once here. (The stopped approach's
  /// kinetic energy is gone from the velocities themselves.)
  double potential_energy() const override { return -pair_work_; }

 private:
  std::shared_ptr<const HybridModel> owned_;
  const HybridModel& model_;
  Vec<D> gravity_;
  /// The clamped particles' jumps and stopped velocities, only theirs (not one per particle).
  struct Jump {
    std::uint32_t i;
    Vec<D> dx, dv;
  };
  std::vector<Jump> jumps_;
  double pair_work_ = 0.0;
};

/// (16) with (19): rho_i = sum_j m_j W((x_i + dr_i) - (x_j + dr_j)), the displacements from
/// the Newmark step dr = v dt + dt^2 ((3 - beta1)/6 a_n + beta1/6 a_{n+1}), a_n the previous
/// step's acceleration and a_{n+1} the (clamped) pressure acceleration of this step.
template <int D>
class DisplacementDensity : public Phase<D> {
 public:
  explicit DisplacementDensity(double beta1) : beta1_(beta1) {}
  std::string name() const override { return "density(newmark)"; }
  bool cached_w() const override { return false; }  // reads no cached kernel value
  bool cached_g() const override { return false; }
  FieldSet fields() const override {
    return {Field::Density, Field::Displacement, Field::AccelPrev, Field::Acceleration};
  }
  FieldSet refresh_after() const override { return {Field::Density}; }
  void run(StepContext<D>& ctx) override {
    auto& p = ctx.particles;
    for (std::size_t i = 0; i < p.n_local; ++i)
      p.dr[i] = p.kind[i] == Kind::Fluid
                    ? hybrid::newmark_displacement(p.v[i], p.a_prev[i], p.a[i], ctx.dt, beta1_)
                    : Vec<D>::Zero();
    ctx.refresh_ghosts({Field::Displacement});
    const auto& W = ctx.kernel;
    const auto& nl = ctx.neighbours;
    const double w0 = W.W(0.0);
    for (std::size_t i = 0; i < p.n_local; ++i) {
      const Vec<D> yi = p.x[i] + p.dr[i];
      double rho = p.m[i] * w0;
      nl.for_each(i, [&](std::uint32_t j, std::size_t) {
        rho += p.m[j] * W.W((yi - p.x[j] - p.dr[j]).norm());
      });
      p.rho[i] = rho;
    }
  }

 private:
  double beta1_;
};

}  // namespace hybridsph
