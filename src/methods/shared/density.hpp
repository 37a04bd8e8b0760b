// Summation density (the SPH density every liquid method starts from). Boundary particles
// (Akinci et al. 2012) enter it with their volume-weighted mass m_b = rho0 * Psi_b.
#pragma once

#include "hybridsph/phase.hpp"

#include <stdexcept>
#include <vector>

namespace hybridsph {

/// rho_i = sum_j m_j W_ij over fluid and walls (including i itself): the sum the neighbour
/// list's select() made in list order as it selected the pairs. The calling phase declares
/// Phase::summed_density().
template <int D>
void summation_density(const Particles<D>& p, const NeighbourList<D>& nl,
                       std::vector<double>& rho) {
  if (!nl.summed_density())
    throw std::logic_error("summation_density: the phase must declare summed_density()");
  for (std::size_t i = 0; i < p.n_local; ++i) rho[i] = nl.density(i);
}

}  // namespace hybridsph
