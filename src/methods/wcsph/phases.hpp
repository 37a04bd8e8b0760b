// Weakly compressible SPH (Becker & Teschner 2007): summation density, the Tait equation of
// state and the symmetric pressure force. Boundary particles (Akinci et al. 2012) enter the
// density with their volume-weighted mass m_b = rho0 * Psi_b, and the pressure force with
// pressure mirroring (p_b = p_i, rho_b = rho_i; Band et al. 2018's refinement of Akinci).
#pragma once

#include "hybridsph/phase.hpp"
#include "methods/shared/density.hpp"

#include <algorithm>
#include <cmath>

namespace hybridsph {

struct TaitEos {
  double rho0, B, gamma;
  bool clamp_negative;
  double operator()(double rho) const {
    const double pr = B * (std::pow(rho / rho0, gamma) - 1.0);
    return clamp_negative ? std::max(pr, 0.0) : pr;
  }
};

/// Summation density and Tait pressure of the local fluid; refreshes both on ghosts.
template <int D>
class TaitPressure : public Phase<D> {
 public:
  explicit TaitPressure(TaitEos eos) : eos_(eos) {}
  std::string name() const override { return "density+tait"; }
  /// Wall densities are computed but never read (walls mirror the fluid's p and rho).
  bool wall_neighbours() const override { return false; }
  /// W is read by this phase alone, in the summation density: the neighbour list sums it as
  /// it selects the pairs (evaluated vectorised there; evaluating it in the density loop made
  /// the 3D dam break ~14 % slower), instead of caching 4 B per pair.
  bool cached_w() const override { return false; }
  bool cached_g() const override { return false; }
  bool summed_density() const override { return true; }
  FieldSet fields() const override { return {Field::Density, Field::Pressure}; }
  FieldSet refresh_after() const override { return {Field::Density, Field::Pressure}; }
  void run(StepContext<D>& ctx) override {
    auto& p = ctx.particles;
    check_summed_density(ctx.neighbours);  // p.rho: the summation density
    for (std::size_t i = 0; i < p.n_local; ++i)
      p.p[i] = p.kind[i] == Kind::Fluid ? eos_(p.rho[i]) : 0.0;
  }

 private:
  TaitEos eos_;
};

/// a_i -= sum_j m_j (p_i / rho_i^2 + p_j / rho_j^2) grad W_ij, walls mirrored.
template <int D>
class SymmetricPressureForce : public Phase<D> {
 public:
  std::string name() const override { return "pressure-force"; }
  bool wall_neighbours() const override { return false; }
  bool cached_w() const override { return false; }
  FieldSet reads() const override { return {Field::Density, Field::Pressure}; }
  FieldSet fields() const override {
    return {Field::Density, Field::Pressure, Field::Acceleration};
  }
  void run(StepContext<D>& ctx) override {
    auto& p = ctx.particles;
    for (std::size_t i = 0; i < p.n_local; ++i) {
      if (p.kind[i] != Kind::Fluid) continue;
      const double pi = p.p[i] / (p.rho[i] * p.rho[i]);
      Vec<D> acc = Vec<D>::Zero();
      const auto& nl = ctx.neighbours;
      nl.for_each(i, [&](std::uint32_t j, std::size_t k) {
        const double pj = p.kind[j] == Kind::Fluid ? p.p[j] / (p.rho[j] * p.rho[j]) : pi;
        acc -= (p.m[j] * (pi + pj) * nl.g(k)) * (p.x[i] - p.x[j]);
      });
      p.a[i] += acc;
    }
  }
};

}  // namespace hybridsph
