// DFSPH's parameters (method: {type: dfsph, ...}).
#pragma once

#include "methods/method.hpp"

namespace hybridsph {

struct DfsphParams : MethodParams {
  double density_error = 1e-4;     ///< target average (rho* - rho0) / rho0 (SPlisHSPlasH 0.01 %)
  double divergence_error = 1e-3;  ///< target average dt (D rho / Dt) / rho0 (0.1 %)
  int min_iterations = 2;          ///< both solvers
  int max_iterations = 100;
  double v_ref = 0.0;   ///< reference speed; 0: sqrt(2 g H) from gravity and fluid height
  double dt_max = 0.0;  ///< largest CFL step; 0: cfl h / v_ref
  std::vector<std::pair<std::string, ParamValue>> entries() const override {
    return {{"density_error", density_error},
            {"divergence_error", divergence_error},
            {"min_iterations", std::int64_t{min_iterations}},
            {"max_iterations", std::int64_t{max_iterations}},
            {"v_ref", v_ref},
            {"dt_max", dt_max}};
  }
};

}  // namespace hybridsph
