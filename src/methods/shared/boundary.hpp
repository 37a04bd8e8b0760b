// Pressure at boundary particles and the symmetric pressure acceleration with rho ~ rho0, as
// the predictor-correctors that solve for a pressure use them (PCISPH, the hybrid's projection
// reading).
#pragma once

#include "hybridsph/phase.hpp"

#include <algorithm>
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

/// a_i = -sum_j m_j (p_i + p_j) / rho0^2 grad W_ij for the local fluid (walls carry their
/// pressure from extrapolated_wall_pressure()); `out` holds one entry per local particle.
template <int D>
void symmetric_pressure_acceleration(const Particles<D>& p, const NeighbourList<D>& nl,
                                     const SmoothingKernel<D>& W, double rho0,
                                     std::vector<Vec<D>>& out) {
  const double inv_rho0_2 = 1.0 / (rho0 * rho0);
  for (std::size_t i = 0; i < p.n_local; ++i) {
    if (p.kind[i] != Kind::Fluid) continue;
    Vec<D> acc = Vec<D>::Zero();
    nl.for_each(i, [&](std::uint32_t j, std::size_t) {
      const Vec<D> xij = p.x[i] - p.x[j];
      const double r = xij.norm();
      if (r <= 0.0) return;
      acc -= (p.m[j] * (p.p[i] + p.p[j]) * inv_rho0_2) * W.gradW(xij, r);
    });
    out[i] = acc;
  }
}

}  // namespace hybridsph
