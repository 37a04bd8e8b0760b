// Walls (docs/method.md, "Walls"): the pressure at boundary particles and the symmetric pressure
// acceleration with rho ~ rho0, as the predictor-correctors that solve for a pressure use them
// (PCISPH, the hybrid's projection reading), and the short-range wall force of every liquid
// method.
#pragma once

#include "hybridsph/case.hpp"
#include "hybridsph/phase.hpp"
#include "hybridsph/scene.hpp"

#include <algorithm>
#include <memory>
#include <vector>

namespace hybridsph {

/// Adami, Hu & Adams (2012, JCP 231, 7057):
/// p_b = (sum_f p_f W_bf + rho0 g . sum_f (x_b - x_f) W_bf) / sum_f W_bf over the fluid
/// neighbours f of each local boundary particle (0 without any), the walls at rest; clamped at
/// 0 like the fluid pressure.
template <int D>
void extrapolated_wall_pressure(Particles<D>& p, const NeighbourList<D>& nl,
                                const SmoothingKernel<D>& W, double rho0, const Vec<D>& g) {
  for (std::size_t b = 0; b < p.n_local; ++b) {
    if (p.kind[b] == Kind::Fluid) continue;
    double num = 0.0, den = 0.0;
    nl.for_each(b, [&](std::uint32_t j, std::size_t) {
      if (p.kind[j] != Kind::Fluid) return;
      const Vec<D> xbj = p.x[b] - p.x[j];
      const double w = W.W(xbj.norm());
      num += (p.p[j] + rho0 * g.dot(xbj)) * w;
      den += w;
    });
    p.p[b] = den > 0.0 ? std::max(0.0, num / den) : 0.0;
  }
}

/// a_i = -sum_j m_j (p_i + p_j) / rho0^2 grad W_ij of local fluid particle i (walls carry their
/// pressure from extrapolated_wall_pressure()).
template <int D>
Vec<D> symmetric_pressure_acceleration(const Particles<D>& p, const NeighbourList<D>& nl,
                                       const SmoothingKernel<D>& W, double rho0, std::size_t i) {
  const double inv_rho0_2 = 1.0 / (rho0 * rho0);
  Vec<D> sum = Vec<D>::Zero();
  nl.for_each(i, [&](std::uint32_t j, std::size_t) {
    const Vec<D> xij = p.x[i] - p.x[j];
    const double r = xij.norm();
    if (r <= 0.0) return;
    sum -= (p.m[j] * (p.p[i] + p.p[j]) * inv_rho0_2) * W.gradW(xij, r);
  });
  // Summed in a local, copied once: summing into the returned object itself (the caller's
  // return slot, in memory) made GCC load and store it for every pair (+9 % instructions).
  const Vec<D> acc = sum;
  return acc;
}

/// The same for every local fluid particle; `out` holds one entry per local particle.
template <int D>
void symmetric_pressure_acceleration(const Particles<D>& p, const NeighbourList<D>& nl,
                                     const SmoothingKernel<D>& W, double rho0,
                                     std::vector<Vec<D>>& out) {
  for (std::size_t i = 0; i < p.n_local; ++i)
    if (p.kind[i] == Kind::Fluid) out[i] = symmetric_pressure_acceleration(p, nl, W, rho0, i);
}

/// One fluid-wall pair of WallRepulsion's force (below) at squared distance r2 < r0_2, r2 > 0:
/// the acceleration is scale (x_i - x_b), the energy per unit mass energy. The one formula of
/// WallRepulsion and of DFSPH's step limit, which evaluates the force where a step ends.
struct WallPair {
  double scale, energy;
};
inline WallPair wall_repulsion_pair(double r2, double r0_2, double strength) {
  const double q2 = r0_2 / r2, q4 = q2 * q2, q12 = q4 * q4 * q4;
  return {strength * (q12 - q4) / r2, strength * ((q12 - 1.0) / 12.0 - (q4 - 1.0) / 4.0)};
}

/// Monaghan (1994, "Simulating free surface flows with SPH", J. Comput. Phys. 110, 399, eq.
/// 4.1)'s short-range boundary force, a Lennard-Jones pair force per unit mass between a fluid
/// particle i and a boundary particle b closer than r0:
///     a_i += D [(r0 / r)^12 - (r0 / r)^4] (x_i - x_b) / r^2,     r < r0,
/// with r0 the rest spacing dx (Monaghan's "initial particle spacing": it never acts on the
/// rest lattice, whose first layer sits dx from the first wall layer) and D "of the order of
/// the square of the largest velocity", Monaghan's 5 g H, written 2.5 v_ref^2 (v_ref = sqrt(2 g
/// H) is the code's default reference speed; a case's initial speed raises it). It is
/// conservative: its energy per pair, m_i D [((r0/r)^12 - 1)/12 - ((r0/r)^4 - 1)/4], is booked
/// as potential energy, so the energy budget sees it; a particle approaching one wall particle
/// head-on at a normal speed below sqrt(2 U(0.75 r0) / m) = 3.2 v_ref turns before r = 0.75 dx,
/// i.e. a quarter spacing in front of the face (the bound tests/stability asserts). Why
/// (docs/method.md, "Walls"): the wall pressure of every method here (mirroring or Adami's
/// extrapolation) comes from the fluid's own pressure, which is zero in a splash whose summation
/// density lies below rho0, so a fast thin sheet met no wall force until it was past the face
/// (measured: 0.42 dx past it, WCSPH dam break). Counter `wall_repulsion_pairs`: the fluid-wall
/// pairs inside r0 in a step (summed over ranks).
template <int D>
class WallRepulsion : public Phase<D> {
 public:
  WallRepulsion(double r0, double strength) : r0_(r0), D_(strength) {}
  std::string name() const override { return "wall-repulsion"; }
  /// Sums over the fluid's lists only (which hold the walls): walls need no lists of their own.
  bool wall_neighbours() const override { return false; }
  bool cached_w() const override { return false; }
  bool cached_g() const override { return false; }
  FieldSet fields() const override { return {Field::Acceleration}; }
  void run(StepContext<D>& ctx) override {
    auto& p = ctx.particles;
    const double r0_2 = r0_ * r0_;
    energy_ = 0.0;
    double pairs = 0.0;
    for (std::size_t i = 0; i < p.n_local; ++i) {
      if (p.kind[i] != Kind::Fluid) continue;
      Vec<D> acc = Vec<D>::Zero();
      double u = 0.0;
      ctx.neighbours.for_each(i, [&](std::uint32_t b, std::size_t) {
        if (p.kind[b] == Kind::Fluid) return;
        const Vec<D> xib = p.x[i] - p.x[b];
        const double r2 = xib.squaredNorm();
        if (r2 >= r0_2 || r2 <= 0.0) return;
        const WallPair f = wall_repulsion_pair(r2, r0_2, D_);
        acc += f.scale * xib;
        u += f.energy;
        pairs += 1.0;
      });
      p.a[i] += acc;
      energy_ += p.m[i] * u;
    }
    ctx.counters.sum["wall_repulsion_pairs"] = pairs;
  }
  double potential_energy() const override { return energy_; }

 private:
  double r0_, D_;
  double energy_ = 0.0;
};

/// The wall force's defaults: range r0 = kWallRepulsionRange dx, strength D =
/// kWallRepulsionStrength v_ref^2 (case keys walls.repulsion_range, walls.repulsion_strength).
inline constexpr double kWallRepulsionRange = 1.0;
inline constexpr double kWallRepulsionStrength = 2.5;

/// Whether the case has the wall force (walls, and strength not 0), its range r0 and its
/// strength D.
inline bool wall_repulsion_on(const Case& c) {
  return c.walls.any() && c.walls.repulsion_strength != 0;
}
inline double wall_repulsion_range(const Case& c) {
  return (c.walls.repulsion_range > 0 ? c.walls.repulsion_range : kWallRepulsionRange) * c.dx;
}
inline double wall_repulsion_strength(const Case& c, const Resolved& r) {
  return (c.walls.repulsion_strength >= 0 ? c.walls.repulsion_strength : kWallRepulsionStrength) *
         r.v_ref * r.v_ref;
}

/// The wall force every liquid method adds (WallRepulsion), or none without walls or with
/// strength 0.
template <int D>
void add_wall_repulsion(const Case& c, const Resolved& r, PhaseList<D>& phases) {
  if (!wall_repulsion_on(c)) return;
  phases.push_back(
      std::make_unique<WallRepulsion<D>>(wall_repulsion_range(c), wall_repulsion_strength(c, r)));
}

}  // namespace hybridsph
