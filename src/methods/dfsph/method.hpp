// DFSPH's parameters (method: {type: dfsph, ...}).
#pragma once

#include "methods/method.hpp"

namespace hybridsph {

struct DfsphParams : MethodParams {
  double density_error = 1e-4;     ///< target average (rho* - rho0) / rho0 (SPlisHSPlasH 0.01 %)
  double divergence_error = 1e-3;  ///< target average dt (D rho / Dt) / rho0 (0.1 %)
  int min_iterations = 2;          ///< both solvers
  int max_iterations = 100;
  double v_ref = 0.0;          ///< reference speed; 0: sqrt(2 g H) from gravity and fluid height
  double dt_max = 0.0;         ///< largest CFL step; 0: cfl h / v_ref
  double relaxation = 0.8;     ///< Jacobi relaxation omega of both solvers
  double warm_start = 0.5;     ///< fraction of the last step's P each solver starts from
  bool wall_force = true;      ///< Monaghan's (1994) wall force (methods/shared/boundary.hpp)
  double wall_step = 0.1;      ///< with it: dt <= wall_step dx / u for u closing on a wall
  double wall_approach = 0.2;  ///< or wall_approach (r - 0.75 dx) / u where that is longer
  double cfl = 0.0;            ///< DFSPH's CFL number; 0: time.cfl
  std::vector<std::pair<std::string, ParamValue>> entries() const override {
    return {{"density_error", density_error},
            {"divergence_error", divergence_error},
            {"min_iterations", std::int64_t{min_iterations}},
            {"max_iterations", std::int64_t{max_iterations}},
            {"v_ref", v_ref},
            {"dt_max", dt_max},
            {"relaxation", relaxation},
            {"warm_start", warm_start},
            {"wall_force", wall_force},
            {"wall_step", wall_step},
            {"wall_approach", wall_approach},
            {"cfl", cfl}};
  }
};

}  // namespace hybridsph
