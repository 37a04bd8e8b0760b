// Summation density (the SPH density every liquid method starts from). Boundary particles
// (Akinci et al. 2012) enter it with their volume-weighted mass m_b = rho0 * Psi_b.
#pragma once

#include "hybridsph/phase.hpp"

#include <stdexcept>
#include <vector>

namespace hybridsph {

/// rho_i = sum_j m_j W_ij over fluid and walls (including i itself) is in the particles' rho:
/// the neighbour list's select() summed it in list order as it selected the pairs, straight
/// into p.rho (the list keeps no copy: 8 B per particle, issue 8). The calling phase declares
/// Phase::summed_density(); this checks that the list summed it.
template <int D>
void check_summed_density(const NeighbourList<D>& nl) {
  if (!nl.summed_density())
    throw std::logic_error("summation density: the phase must declare summed_density()");
}

}  // namespace hybridsph
