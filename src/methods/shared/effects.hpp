// The effects a case names besides its method (effects.viscosity, effects.gravity), as phases
// any liquid method appends to its own. An effect the case does not name is not constructed.
#pragma once

#include "hybridsph/case.hpp"
#include "hybridsph/phase.hpp"
#include "hybridsph/scene.hpp"
#include "methods/shared/gravity.hpp"
#include "methods/shared/viscosity.hpp"

#include <memory>

namespace hybridsph {

template <int D>
void add_effect_phases(const Case& c, const Resolved& r, PhaseList<D>& phases) {
  if (c.effects.viscosity) {
    using Model = Effects::Viscosity::Model;
    const double alpha = c.effects.viscosity->alpha;
    switch (c.effects.viscosity->model) {
      case Model::Artificial:
        phases.push_back(std::make_unique<ArtificialViscosity<D>>(alpha, r.smoothing, r.c0));
        break;
      case Model::Laminar:
        phases.push_back(std::make_unique<LaminarViscosity<D>>(c.material.viscosity, r.smoothing));
        break;
      case Model::Damped: {
        // The material viscosity plus the artificial one, alpha h c0 / (2 (D + 2)) (Monaghan
        // 2005's equivalence).
        const double nu = c.material.viscosity + alpha * r.smoothing * r.c0 / (2.0 * (D + 2));
        phases.push_back(std::make_unique<DampedViscosity<D>>(nu, r.smoothing, r.support));
        break;
      }
    }
  }
  if (c.effects.gravity)
    phases.push_back(std::make_unique<Gravity<D>>(from3<D>(*c.effects.gravity)));
}

}  // namespace hybridsph
