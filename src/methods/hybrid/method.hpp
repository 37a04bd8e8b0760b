// The hybrid method's parameters (method: {type: hybrid, ...}) and the calibration they ask for.
#pragma once

#include "methods/hybrid/potential.hpp"
#include "methods/method.hpp"
#include "methods/shared/newmark.hpp"

namespace hybridsph {

struct HybridParams : MethodParams {
  double eps = 0.6;                      ///< asymptotic factor (paper eq. 10)
  double zeta = 1.25;                    ///< depth factor
  double alpha = 1.0;                    ///< dispersion coefficient
  double eta = 0.01;                     ///< compressibility rate
  double beta1 = hybrid::kDefaultBeta1;  ///< Newmark interpolation parameter (eq. 19)
  double c0 = 0.0;                       ///< 0: c0 = v_ref / sqrt(eta)
  double v_ref = 0.0;                    ///< 0: sqrt(2 g H)
  bool clamp = true;                     ///< Algorithm 1 on/off
  std::vector<std::pair<std::string, ParamValue>> entries() const override {
    return {{"eps", eps},     {"zeta", zeta}, {"alpha", alpha}, {"eta", eta},
            {"beta1", beta1}, {"c0", c0},     {"v_ref", v_ref}, {"clamp", clamp}};
  }
};

namespace hybrid {

/// calibrate() from the user's hybrid parameters (eps, zeta, alpha, eta).
inline Calibration calibrate(int dim, double support_over_dx, const HybridParams& params,
                             Lattice lattice = kDefaultLattice) {
  return calibrate(dim, support_over_dx, params.eps, params.zeta, params.alpha, params.eta,
                   lattice);
}

}  // namespace hybrid

}  // namespace hybridsph
