// Summation density (the SPH density every liquid method starts from). Boundary particles
// (Akinci et al. 2012) enter it with their volume-weighted mass m_b = rho0 * Psi_b.
#pragma once

#include "hybridsph/phase.hpp"

#include <vector>

namespace hybridsph {

/// rho_i = sum_j m_j W_ij over fluid and walls (including i itself): the sum the neighbour
/// list's select() made when a phase asked for it (Phase::summed_density), else from the
/// kernel values cached in the list. Both sum in list order over the same rounded W.
template <int D>
void summation_density(const Particles<D>& p, const NeighbourList<D>& nl,
                       const SmoothingKernel<D>& W, std::vector<double>& rho) {
  if (nl.summed_density()) {
    for (std::size_t i = 0; i < p.n_local; ++i) rho[i] = nl.density(i);
    return;
  }
  const double w0 = W.W(0.0);
  for (std::size_t i = 0; i < p.n_local; ++i) {
    double sum = p.m[i] * w0;
    nl.for_each(i, [&](std::uint32_t j, std::size_t k) { sum += p.m[j] * nl.w(k); });
    rho[i] = sum;
  }
}

}  // namespace hybridsph
