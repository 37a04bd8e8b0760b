// PCISPH's parameters (method: {type: pcisph, ...}).
#pragma once

#include "methods/method.hpp"

namespace hybridsph {

struct PcisphParams : MethodParams {
  double density_error = 0.01;  ///< target max |rho - rho0| / rho0
  int min_iterations = 3;
  int max_iterations = 50;
  double c0 = 0.0;     ///< signal speed of the CFL step; 0: 10 * v_ref
  double v_ref = 0.0;  ///< reference speed; 0: sqrt(2 g H) from gravity and fluid height
  std::vector<std::pair<std::string, ParamValue>> entries() const override {
    return {{"density_error", density_error},
            {"min_iterations", std::int64_t{min_iterations}},
            {"max_iterations", std::int64_t{max_iterations}},
            {"c0", c0},
            {"v_ref", v_ref}};
  }
};

}  // namespace hybridsph
